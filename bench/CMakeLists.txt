# Benchmarks (Google Benchmark): speed claims live here, never in timed unit tests.
# tools/bench.sh runs them all and writes bench/RESULTS.md.
function(handarm_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE benchmark::benchmark ${ARG_LIBS})
  target_include_directories(${name} SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
  target_compile_definitions(${name} PRIVATE HANDARM_ROBOTS_DIR="${PROJECT_SOURCE_DIR}/configs/robots")
  target_compile_options(${name} PRIVATE ${HANDARM_WARNINGS})
endfunction()

handarm_add_benchmark(bench_kinematics bench_kinematics.cpp LIBS handarm_model ${orocos_kdl_LIBRARIES})
handarm_add_benchmark(bench_ik bench_ik.cpp LIBS handarm_ik ${orocos_kdl_LIBRARIES})
# The control step counts its heap allocations with the tests' malloc counter.
handarm_add_benchmark(bench_control bench_control.cpp ${PROJECT_SOURCE_DIR}/tests/alloc_counter.cpp
                      LIBS handarm_ik handarm_config)
target_include_directories(bench_control PRIVATE ${PROJECT_SOURCE_DIR}/tests)
handarm_add_benchmark(bench_plant bench_plant.cpp LIBS handarm_sim handarm_config)
