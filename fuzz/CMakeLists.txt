# libFuzzer harnesses (clang only; tools/fuzz.sh builds them in build-fuzz/ and runs each for a fixed
# time). Each fuzzer's ctest is a short run from its seed corpus fuzz/corpus/<name>/; what it finds new
# goes to the build tree's corpus, never into the sources.
set(HANDARM_FUZZ_RUNS 2000 CACHE STRING "Inputs each fuzzer's ctest run tries")

add_custom_target(fuzzers)

# handarm_add_fuzzer(NAME SOURCE LIBS libs...): the executable fuzz_NAME, seeds in corpus/NAME.
function(handarm_add_fuzzer name source)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(fuzz_${name} ${source})
  target_link_libraries(fuzz_${name} PRIVATE ${ARG_LIBS})
  target_compile_options(fuzz_${name} PRIVATE ${HANDARM_WARNINGS})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzzers fuzz_${name})
  set(found_dir ${CMAKE_CURRENT_BINARY_DIR}/corpus/${name})
  file(MAKE_DIRECTORY ${found_dir})
  add_test(NAME fuzz.${name}
           COMMAND ${HANDARM_TEST_LAUNCHER} $<TARGET_FILE:fuzz_${name}> -runs=${HANDARM_FUZZ_RUNS} ${found_dir}
                   ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
endfunction()

handarm_add_fuzzer(scenario fuzz_scenario.cpp LIBS handarm_runtime)
target_compile_definitions(fuzz_scenario PRIVATE HANDARM_ROBOTS_DIR="${PROJECT_SOURCE_DIR}/configs/robots")
handarm_add_fuzzer(urdf fuzz_urdf.cpp LIBS handarm_model)
handarm_add_fuzzer(lcm_messages fuzz_lcm_messages.cpp LIBS handarm_runtime)

# Writes one encoded sample of every message type (tests/lcm_samples.hpp) into a folder: how
# corpus/lcm_messages/ was made (`build-fuzz/bin/write_lcm_seeds fuzz/corpus/lcm_messages`).
add_executable(write_lcm_seeds write_lcm_seeds.cpp)
target_include_directories(write_lcm_seeds PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(write_lcm_seeds PRIVATE handarm_transport)
target_compile_options(write_lcm_seeds PRIVATE ${HANDARM_WARNINGS})
add_dependencies(fuzzers write_lcm_seeds)
