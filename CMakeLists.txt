cmake_minimum_required(VERSION 3.25)
project(handarm VERSION 0.1.0 LANGUAGES CXX)

option(HANDARM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(HANDARM_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

include(cmake/Dependencies.cmake)

# Our own code builds without warnings; third-party headers are included as SYSTEM.
set(HANDARM_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)

add_subdirectory(lcmtypes)
add_subdirectory(lib)
add_subdirectory(sim)
add_subdirectory(apps)
if(HANDARM_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

if(HANDARM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
