cmake_minimum_required(VERSION 3.25)
project(handarm VERSION 0.1.0 LANGUAGES CXX)

option(HANDARM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(HANDARM_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(HANDARM_SANITIZE "Build everything with AddressSanitizer + UndefinedBehaviorSanitizer (tools/sanitize.sh)" OFF)
option(HANDARM_FUZZ "Build the libFuzzer harnesses in fuzz/ (needs clang; tools/fuzz.sh)" OFF)
option(HANDARM_PYTHON_ONLY "Only the libraries and the Python module: what `pip install .` builds (setup.py)" OFF)
if(HANDARM_PYTHON_ONLY)
  set(HANDARM_BUILD_TESTS OFF)
  set(HANDARM_BUILD_BENCHMARKS OFF)
endif()

# Release is -O2 here, the optimisation every benchmark in bench/ measured, without -g: debug information was
# 16-30 % of the compile time (docs/build.md). -DCMAKE_BUILD_TYPE=RelWithDebInfo for a debugger.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")
# ccache when present, keyed on paths relative to the source tree, so that a second clone or build-pip/ (setup.py)
# reuses what one build compiled.
find_program(HANDARM_CCACHE ccache)
if(HANDARM_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  # Only with a cache folder this user can write: ccache fails every compile otherwise.
  execute_process(COMMAND ${HANDARM_CCACHE} --get-config cache_dir OUTPUT_VARIABLE ccache_dir
                  OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE ccache_config_failed)
  if(NOT ccache_config_failed)
    execute_process(COMMAND ${CMAKE_COMMAND} -E make_directory ${ccache_dir} RESULT_VARIABLE ccache_dir_failed)
    execute_process(COMMAND ${CMAKE_COMMAND} -E touch ${ccache_dir}/.handarm-probe RESULT_VARIABLE ccache_dir_failed)
  endif()
  if(ccache_config_failed OR ccache_dir_failed)
    message(STATUS "ccache: not used (its cache folder '${ccache_dir}' cannot be written)")
  else()
    set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${PROJECT_SOURCE_DIR} ${HANDARM_CCACHE})
  endif()
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

include(cmake/Dependencies.cmake)

# Set before any target so that every library, app and test is instrumented; a UB report aborts (no
# recovery), so ctest sees it as a failure.
if(HANDARM_SANITIZE OR HANDARM_FUZZ)
  set(HANDARM_SANITIZER_FLAGS -fsanitize=address,undefined)  # also for the install test's consumer
  add_compile_options(${HANDARM_SANITIZER_FLAGS} -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(${HANDARM_SANITIZER_FLAGS})
  # Every test runs (and is listed by gtest_discover_tests) through this, and the processes it starts
  # inherit the options: leaks fail the test, except the documented ones in Debian's libraries.
  set(HANDARM_TEST_LAUNCHER /usr/bin/env
      "ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1"
      "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tools/sanitizers/lsan.supp:print_suppressions=0"
      "UBSAN_OPTIONS=print_stacktrace=1")
endif()
# The fuzzers need libFuzzer, i.e. clang; every library they reach gets its coverage instrumentation.
if(HANDARM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "handarm: HANDARM_FUZZ needs clang (apt-get install clang libclang-rt-14-dev; "
                        "cmake -DCMAKE_CXX_COMPILER=clang++), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# Our own code builds without warnings; third-party headers are included as SYSTEM.
set(HANDARM_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)

# The layers, each using only those above it: lib (the core: model, ik, io, robot description,
# transport, launch) -> sim (the ODE plant) -> runtime (scenario, nodes, roles, handarm-run) -> apps (mains).
add_subdirectory(lcmtypes)
add_subdirectory(lib)
if(HANDARM_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12's vptr check miscompiles the pointer-to-member call in LCM's callback template
  # (lcm-cpp-impl.hpp, LCMMHUntypedSubscription::cb_func): the handler ran on a null object and every
  # memq test crashed. bus.cpp is the one file that instantiates it.
  set_source_files_properties(lib/handarm/transport/bus.cpp DIRECTORY lib PROPERTIES COMPILE_OPTIONS -fno-sanitize=vptr)
endif()
add_subdirectory(sim)
add_subdirectory(runtime)
if(NOT HANDARM_PYTHON_ONLY)
  add_subdirectory(apps)
endif()
if(NOT HANDARM_FUZZ)  # under HANDARM_SANITIZE the interpreter of the module's tests preloads libasan
  add_subdirectory(python)
endif()
if(NOT HANDARM_PYTHON_ONLY)
  add_subdirectory(examples/plant)  # the plant contract's second implementation
  include(cmake/Install.cmake)
endif()
if(HANDARM_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

if(HANDARM_BUILD_TESTS OR HANDARM_FUZZ)
  enable_testing()
endif()
if(HANDARM_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(HANDARM_FUZZ)
  add_subdirectory(fuzz)
endif()
