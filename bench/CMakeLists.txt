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
handarm_add_benchmark(bench_logging bench_logging.cpp LIBS handarm_io)
handarm_add_benchmark(bench_transport bench_transport.cpp LIBS handarm_transport)
# Not a Google Benchmark: the wake-up lateness of a lone SCHED_FIFO thread at 1 kHz, the floor of a real-time
# run's missed steps on this machine (tools/bench_runtime.sh).
add_executable(wakeup_latency wakeup_latency.cpp)
target_compile_options(wakeup_latency PRIVATE ${HANDARM_WARNINGS})
# How cost grows with the joints: the synthetic 30- and 60-joint chains are generated at build time.
set(HANDARM_SCALING_CHAINS_DIR ${CMAKE_CURRENT_BINARY_DIR}/chains)
set(HANDARM_SCALING_CHAINS)
foreach(joints 30 60)
  set(chain ${HANDARM_SCALING_CHAINS_DIR}/chain${joints}.urdf)
  add_custom_command(OUTPUT ${chain} COMMAND ${CMAKE_COMMAND} -E make_directory ${HANDARM_SCALING_CHAINS_DIR}
                     COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/gen_robots.py --chain ${joints} --out ${chain}
                     DEPENDS ${PROJECT_SOURCE_DIR}/tools/gen_robots.py VERBATIM)
  list(APPEND HANDARM_SCALING_CHAINS ${chain})
endforeach()
add_custom_target(bench_scaling_chains DEPENDS ${HANDARM_SCALING_CHAINS})
handarm_add_benchmark(bench_scaling bench_scaling.cpp LIBS handarm_ik)
target_compile_definitions(bench_scaling PRIVATE HANDARM_SCALING_CHAINS_DIR="${HANDARM_SCALING_CHAINS_DIR}")
add_dependencies(bench_scaling bench_scaling_chains)
# Pinocchio, the second peer of the kinematics benchmark: header-only use of the headers of the `pin` wheel,
# found only where HANDARM_PINOCCHIO_PREFIX points to its cmeel prefix (tools/bench.sh installs it into a
# bench-only virtual environment); never a dependency of the library or the tests.
set(HANDARM_PINOCCHIO_PREFIX "" CACHE PATH "cmeel.prefix of an installed pin wheel (kinematics benchmark peer)")
if(HANDARM_PINOCCHIO_PREFIX)
  if(NOT EXISTS "${HANDARM_PINOCCHIO_PREFIX}/include/pinocchio/multibody.hpp")
    message(FATAL_ERROR "HANDARM_PINOCCHIO_PREFIX=${HANDARM_PINOCCHIO_PREFIX} holds no include/pinocchio/multibody.hpp")
  endif()
  target_include_directories(bench_kinematics SYSTEM BEFORE PRIVATE "${HANDARM_PINOCCHIO_PREFIX}/include")
  # The definitions of Pinocchio's header-only target (pinocchio::pinocchio_headers): its joint variant has more
  # alternatives than Boost.MPL's default list size.
  target_compile_definitions(bench_kinematics PRIVATE HANDARM_WITH_PINOCCHIO BOOST_MPL_LIMIT_LIST_SIZE=30
                                                      BOOST_MPL_LIMIT_VECTOR_SIZE=30 BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS
                                                      BOOST_FUSION_INVOKE_MAX_ARITY=12)
  message(STATUS "bench_kinematics: Pinocchio from ${HANDARM_PINOCCHIO_PREFIX}")
else()
  message(STATUS "bench_kinematics: Pinocchio skipped (no HANDARM_PINOCCHIO_PREFIX)")
endif()
