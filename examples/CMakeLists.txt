# A program that uses the installed handarm library: configure it with
#   cmake -S examples -B build-example -DCMAKE_PREFIX_PATH=<handarm's install prefix>
cmake_minimum_required(VERSION 3.25)
project(handarm_example LANGUAGES CXX)

find_package(handarm CONFIG REQUIRED)

add_executable(solve_puma solve_puma.cpp)
target_compile_features(solve_puma PRIVATE cxx_std_17)
target_link_libraries(solve_puma PRIVATE handarm::ik)
