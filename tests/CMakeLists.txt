include(GoogleTest)

add_library(handarm_test_support STATIC alloc_counter.cpp run_command.cpp)
target_include_directories(handarm_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(handarm_test_support PUBLIC handarm_model GTest::gtest GTest::gtest_main)
target_compile_definitions(handarm_test_support PUBLIC
  HANDARM_ROBOTS_DIR="${PROJECT_SOURCE_DIR}/configs/robots"
  HANDARM_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
target_compile_options(handarm_test_support PRIVATE ${HANDARM_WARNINGS})

# handarm_add_test(NAME SOURCES... [NETNS] [LIBS libs...])
# NETNS: the test uses LCM over UDP multicast; ctest runs it in a private network namespace
# (tools/in-netns.sh), so that its traffic never leaves this host.
function(handarm_add_test name)
  cmake_parse_arguments(ARG "NETNS" "" "LIBS" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE handarm_test_support ${ARG_LIBS})
  # -O1: a test's own code is assertions and set-up (the code under test is the libraries', at -O2); a test file
  # compiles a sixth faster than at -O2 (docs/build.md). At -O1 GCC 12 warns that a copied options struct's Eigen
  # vector "may be used uninitialized" inside Eigen's DenseStorage copy, a false positive.
  target_compile_options(${name} PRIVATE ${HANDARM_WARNINGS} "$<$<CONFIG:Release>:-O1;-Wno-maybe-uninitialized>")
  set(launcher ${HANDARM_TEST_LAUNCHER})  # the sanitizers' options (top-level CMakeLists.txt), if any
  if(ARG_NETNS)
    list(PREPEND launcher ${PROJECT_SOURCE_DIR}/tools/in-netns.sh)
  endif()
  if(launcher)
    set_target_properties(${name} PROPERTIES CROSSCOMPILING_EMULATOR "${launcher}")
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

handarm_add_test(test_kinematics test_kinematics.cpp LIBS ${orocos_kdl_LIBRARIES})
target_include_directories(test_kinematics SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
handarm_add_test(test_model_errors test_model_errors.cpp LIBS handarm_config handarm_sim)
handarm_add_test(test_package_paths test_package_paths.cpp LIBS handarm_config)
handarm_add_test(test_kin_cli test_kin_cli.cpp LIBS nlohmann_json::nlohmann_json)
add_dependencies(test_kin_cli handarm-kin)
handarm_add_test(test_structure test_structure.cpp LIBS handarm_model)
handarm_add_test(test_kin_describe test_kin_describe.cpp LIBS nlohmann_json::nlohmann_json)
add_dependencies(test_kin_describe handarm-kin)
handarm_add_test(test_solvers test_solvers.cpp LIBS handarm_ik)
handarm_add_test(test_mimic test_mimic.cpp LIBS handarm_ik handarm_sim)
handarm_add_test(test_compose test_compose.cpp LIBS handarm_config)
target_compile_definitions(test_compose PRIVATE HANDARM_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
handarm_add_test(test_version test_version.cpp)
target_compile_definitions(test_version PRIVATE HANDARM_VERSION="${PROJECT_VERSION}")
add_dependencies(test_version handarm-run handarm-kin handarm-finger-figures)  # handarm-run needs the other four
# The layers (apps -> runtime -> sim -> lib): no include against the arrows, and handarm-kin without ODE and LCM.
# The installed library: cmake --install into a prefix under the build tree, then examples/ configured with
# find_package(handarm), built and run against it (the Puma's IK, solved); in the sanitizer build with the
# sanitizers too, as the installed static libraries need their runtime.
add_test(NAME install.find_package_consumer
         COMMAND ${CMAKE_COMMAND} -E env HANDARM_EXPECT_JAR=${HANDARM_LCMTYPES_JAR}
                 ${PROJECT_SOURCE_DIR}/tools/check_install.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}
                 ${CMAKE_GENERATOR} ${CMAKE_CXX_COMPILER} "${HANDARM_SANITIZER_FLAGS}")
set_tests_properties(install.find_package_consumer PROPERTIES TIMEOUT 300)
# No test hooks in production code: no HANDARM_TEST_ variable is read outside the tests.
add_test(NAME production.no_test_hooks COMMAND sh -c "! grep -rn HANDARM_TEST_ lib sim runtime apps"
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
add_test(NAME layers.one_way COMMAND ${PROJECT_SOURCE_DIR}/tools/check_layers.sh ${PROJECT_SOURCE_DIR} $<TARGET_FILE:handarm-kin>)
handarm_add_test(test_scenario test_scenario.cpp LIBS handarm_runtime)
target_compile_definitions(test_scenario PRIVATE HANDARM_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
# A run's files read and written safely (lib/handarm/io/files.hpp), through the library and handarm-run (view, a
# full disk under --view: in process, no network).
handarm_add_test(test_run_files test_run_files.cpp LIBS handarm_io nlohmann_json::nlohmann_json)
target_compile_definitions(test_run_files PRIVATE HANDARM_CONFIGS_DIR="${PROJECT_SOURCE_DIR}/configs")
add_dependencies(test_run_files handarm-run)

# The robot files: each passes urdfdom's check_urdf, and they are what tools/gen_robots.py generates
# (whose own checks compare them with docs/models.md's tables).
find_program(CHECK_URDF check_urdf)
if(NOT CHECK_URDF)
  handarm_missing("check_urdf" "liburdfdom-tools")
endif()
foreach(robot planar4 puma560 salisbury_hand puma560_salisbury puma560_finger shadow_index shadow_index_unlimited)
  add_test(NAME check_urdf.${robot} COMMAND ${CHECK_URDF} ${PROJECT_SOURCE_DIR}/configs/robots/${robot}.urdf)
endforeach()
find_program(DEBIAN_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
add_test(NAME robots.generated_files_up_to_date
         COMMAND ${DEBIAN_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/gen_robots.py --check)
# Every C++ file as .clang-format says (clang-format-14).
add_test(NAME format.clang_format COMMAND ${PROJECT_SOURCE_DIR}/tests/check_format.sh ${PROJECT_SOURCE_DIR})
handarm_add_test(test_transport test_transport.cpp LIBS handarm_transport)
target_compile_definitions(test_transport PRIVATE
  HANDARM_LCMTYPES_JAR="${HANDARM_LCMTYPES_JAR}" HANDARM_JAR_TOOL="${HANDARM_JAR_TOOL}")
if(TARGET handarm_lcmtypes_java)
  add_dependencies(test_transport handarm_lcmtypes_java)
endif()
handarm_add_test(test_transport_udpm test_transport_udpm.cpp NETNS LIBS handarm_transport)
handarm_add_test(test_message_authentication test_message_authentication.cpp NETNS LIBS handarm_transport ${LCM_LIBRARY})
find_program(HANDARM_JAVA java)
target_compile_definitions(test_message_authentication PRIVATE HANDARM_LCMTYPES_JAR="${HANDARM_LCMTYPES_JAR}"
                           HANDARM_LCM_JAR="${LCM_JAR}" HANDARM_JAVA="${HANDARM_JAVA}")
if(TARGET handarm_lcmtypes_java)
  add_dependencies(test_message_authentication handarm_lcmtypes_java)
endif()
handarm_add_test(test_csv_logger test_csv_logger.cpp LIBS handarm_runtime)
handarm_add_test(test_process_manager test_process_manager.cpp LIBS handarm_launch)
handarm_add_test(test_logger_process test_logger_process.cpp NETNS
  LIBS handarm_runtime ${LCM_LIBRARY})
target_include_directories(test_logger_process SYSTEM PRIVATE ${LCM_INCLUDE_DIR})
add_dependencies(test_logger_process handarm-logger)
handarm_add_test(test_heartbeat test_heartbeat.cpp LIBS handarm_launch)
handarm_add_test(test_hand_arm test_hand_arm.cpp LIBS handarm_ik handarm_config)
handarm_add_test(test_plant test_plant.cpp LIBS handarm_sim)
handarm_add_test(test_plant_contact test_plant_contact.cpp LIBS handarm_sim)
handarm_add_test(test_plant_errors test_plant_errors.cpp LIBS handarm_sim)
handarm_add_test(test_kinematic_plant test_kinematic_plant.cpp LIBS handarm_sim)
handarm_add_test(test_plant_meshes test_plant_meshes.cpp LIBS handarm_sim)
target_compile_definitions(test_plant_meshes PRIVATE
  HANDARM_TEST_MESHES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data/meshes/handarm_test_meshes")
add_dependencies(test_plant_meshes handarm-run)
handarm_add_test(test_plant_grasp test_plant_grasp.cpp LIBS handarm_sim handarm_ik handarm_config)
handarm_add_test(test_hand_arm_simulation test_hand_arm_simulation.cpp LIBS handarm_ik handarm_config)
handarm_add_test(test_gain_schedule test_gain_schedule.cpp LIBS handarm_ik handarm_config)
handarm_add_test(test_task_stack test_task_stack.cpp LIBS handarm_ik handarm_config)
handarm_add_test(test_whole_hand test_whole_hand.cpp LIBS handarm_ik handarm_config)
handarm_add_test(test_force_loop test_force_loop.cpp LIBS handarm_ik handarm_config)

# The finger paper's figures (issue 6): tools/finger_figures.sh writes the CSVs once (the median of three solves
# per timed point: only signs of ρ with a large margin are asserted), then the paper's claims are checked on
# them and they are plotted.
add_test(NAME reproduce.finger_csv
         COMMAND ${PROJECT_SOURCE_DIR}/tools/finger_figures.sh ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${CMAKE_BINARY_DIR}/figures --repeats 3)
add_test(NAME reproduce.finger_claims
         COMMAND ${DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/reproduce/check_finger_figures.py ${CMAKE_BINARY_DIR}/figures
                 ${PROJECT_SOURCE_DIR}/configs)
add_test(NAME reproduce.finger_claims_can_fail
         COMMAND ${DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/reproduce/check_finger_claims_fail.py
                 ${CMAKE_CURRENT_SOURCE_DIR}/reproduce/check_finger_figures.py ${CMAKE_BINARY_DIR}/figures
                 ${PROJECT_SOURCE_DIR}/configs)
file(GLOB HANDARM_FINGER_FIGURE_SPECS ${PROJECT_SOURCE_DIR}/configs/figures/finger_*.json)
add_test(NAME reproduce.finger_plots
         COMMAND ${DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/reproduce/check_plots.py ${PROJECT_SOURCE_DIR}/tools/plot.py
                 ${CMAKE_BINARY_DIR}/figures ${HANDARM_FINGER_FIGURE_SPECS})
set_tests_properties(reproduce.finger_csv PROPERTIES FIXTURES_SETUP finger_csv LABELS reproduce)
set_tests_properties(reproduce.finger_claims reproduce.finger_claims_can_fail reproduce.finger_plots PROPERTIES FIXTURES_REQUIRED finger_csv LABELS reproduce)

# The memo's figures (issue 6): tools/memo_figures.sh runs their handarm-run configs in process, then the
# memo's claims are asserted on the figure CSVs and they are plotted.
add_test(NAME reproduce.memo_csv
         COMMAND ${PROJECT_SOURCE_DIR}/tools/memo_figures.sh ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${CMAKE_BINARY_DIR}/figures)
add_test(NAME reproduce.memo_claims
         COMMAND ${DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/reproduce/check_memo_figures.py ${CMAKE_BINARY_DIR}/figures
                 ${PROJECT_SOURCE_DIR}/configs)
add_test(NAME reproduce.whole_hand_claims
         COMMAND ${DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/reproduce/check_whole_hand.py ${CMAKE_BINARY_DIR}/figures)
add_test(NAME reproduce.memo_claims_can_fail
         COMMAND ${DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/reproduce/check_memo_claims_fail.py
                 ${CMAKE_CURRENT_SOURCE_DIR}/reproduce/check_memo_figures.py
                 ${CMAKE_CURRENT_SOURCE_DIR}/reproduce/check_whole_hand.py ${CMAKE_BINARY_DIR}/figures
                 ${PROJECT_SOURCE_DIR}/configs)
file(GLOB HANDARM_MEMO_FIGURE_SPECS ${PROJECT_SOURCE_DIR}/configs/figures/memo_*.json)
add_test(NAME reproduce.memo_plots
         COMMAND ${DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/reproduce/check_plots.py ${PROJECT_SOURCE_DIR}/tools/plot.py
                 ${CMAKE_BINARY_DIR}/figures ${HANDARM_MEMO_FIGURE_SPECS})
set_tests_properties(reproduce.memo_csv PROPERTIES FIXTURES_SETUP memo_csv LABELS reproduce)
set_tests_properties(reproduce.memo_claims reproduce.whole_hand_claims reproduce.memo_claims_can_fail reproduce.memo_plots
                     PROPERTIES FIXTURES_REQUIRED memo_csv LABELS reproduce)

# The memo's figures on the kinematic plant beside the ODE plant's (issue 17, memo §4.5): tools/plant_comparison.sh
# runs them after memo_csv, then what the ideal system shows is asserted and the comparison plotted.
add_test(NAME reproduce.plants_csv
         COMMAND ${PROJECT_SOURCE_DIR}/tools/plant_comparison.sh ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${CMAKE_BINARY_DIR}/figures)
add_test(NAME reproduce.plants_claims
         COMMAND ${DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/reproduce/check_plant_comparison.py ${CMAKE_BINARY_DIR}/figures
                 ${PROJECT_SOURCE_DIR}/configs)
add_test(NAME reproduce.plants_plots
         COMMAND ${DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/reproduce/check_plots.py ${PROJECT_SOURCE_DIR}/tools/plot.py
                 ${CMAKE_BINARY_DIR}/figures ${PROJECT_SOURCE_DIR}/configs/figures/plants_memo.json)
set_tests_properties(reproduce.plants_csv PROPERTIES FIXTURES_REQUIRED memo_csv FIXTURES_SETUP plants_csv LABELS reproduce)
set_tests_properties(reproduce.plants_claims reproduce.plants_plots PROPERTIES FIXTURES_REQUIRED plants_csv LABELS reproduce)
# The real robots' figures (configs/real/, docs/figures.md): tools/real_figures.sh's runs on both plants, plotted.
add_test(NAME reproduce.real_csv
         COMMAND ${PROJECT_SOURCE_DIR}/tools/real_figures.sh ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${CMAKE_BINARY_DIR}/figures)
add_test(NAME reproduce.real_plots
         COMMAND ${DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/reproduce/check_plots.py ${PROJECT_SOURCE_DIR}/tools/plot.py
                 ${CMAKE_BINARY_DIR}/figures ${PROJECT_SOURCE_DIR}/configs/figures/real_lines.json
                 ${PROJECT_SOURCE_DIR}/configs/figures/real_presses.json)
set_tests_properties(reproduce.real_csv PROPERTIES FIXTURES_SETUP real_csv LABELS "reproduce;real_robots")
set_tests_properties(reproduce.real_plots PROPERTIES FIXTURES_REQUIRED real_csv LABELS "reproduce;real_robots")
# Memo section 7's proposals beside the memo's scheme on the same tasks (docs/beyond.md): tools/beyond_figures.sh's
# runs, the claims asserted (and shown to fail just past each limit), plotted.
add_test(NAME reproduce.beyond_csv
         COMMAND ${PROJECT_SOURCE_DIR}/tools/beyond_figures.sh ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${CMAKE_BINARY_DIR}/figures)
add_test(NAME reproduce.beyond_claims
         COMMAND ${DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/reproduce/check_beyond.py ${CMAKE_BINARY_DIR}/figures)
add_test(NAME reproduce.beyond_claims_can_fail
         COMMAND ${DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/reproduce/check_beyond_fail.py
                 ${CMAKE_CURRENT_SOURCE_DIR}/reproduce/check_beyond.py ${CMAKE_BINARY_DIR}/figures)
add_test(NAME reproduce.beyond_plots
         COMMAND ${DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/reproduce/check_plots.py ${PROJECT_SOURCE_DIR}/tools/plot.py
                 ${CMAKE_BINARY_DIR}/figures ${PROJECT_SOURCE_DIR}/configs/figures/beyond.json)
set_tests_properties(reproduce.beyond_csv PROPERTIES FIXTURES_SETUP beyond_csv LABELS "reproduce;real_robots")
set_tests_properties(reproduce.beyond_claims reproduce.beyond_claims_can_fail reproduce.beyond_plots
                     PROPERTIES FIXTURES_REQUIRED beyond_csv LABELS "reproduce;real_robots")

# handarm-run end to end: real processes on UDP multicast in the test's own network namespace.
handarm_add_test(test_run test_run.cpp NETNS LIBS handarm_runtime nlohmann_json::nlohmann_json)
target_compile_definitions(test_run PRIVATE HANDARM_CONFIGS_DIR="${PROJECT_SOURCE_DIR}/configs"
                                            HANDARM_BAD_CONFIGS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data/bad_configs")
add_dependencies(test_run handarm-run example_plant)
handarm_add_test(test_figure_table test_figure_table.cpp LIBS handarm_runtime)
target_compile_definitions(test_figure_table PRIVATE HANDARM_CONFIGS_DIR="${PROJECT_SOURCE_DIR}/configs")
handarm_add_test(test_recorder test_recorder.cpp LIBS handarm_runtime)
target_compile_definitions(test_recorder PRIVATE HANDARM_CONFIGS_DIR="${PROJECT_SOURCE_DIR}/configs")
add_dependencies(test_recorder handarm-run)
handarm_add_test(test_nodes test_nodes.cpp LIBS handarm_runtime)
target_compile_definitions(test_nodes PRIVATE HANDARM_CONFIGS_DIR="${PROJECT_SOURCE_DIR}/configs")
handarm_add_test(test_text_monitor test_text_monitor.cpp LIBS handarm_runtime)
handarm_add_test(test_roles test_roles.cpp LIBS handarm_runtime)
target_compile_definitions(test_roles PRIVATE HANDARM_CONFIGS_DIR="${PROJECT_SOURCE_DIR}/configs")

# The Python bindings (python/): pytest on the module in build/python, against handarm-kin and handarm-run on the
# same library; the examples (examples/*.py), each checking what it shows.
if(TARGET _handarm)
  set(python_env PYTHONPATH=${HANDARM_PYTHON_DIR})
  if(HANDARM_SANITIZE)
    # An instrumented module in Debian's uninstrumented python3: ASan's runtime must come first in the
    # process, and libstdc++ with it (else ASan's __cxa_throw interceptor finds no real one and aborts at the
    # first C++ exception). Python's own allocations are not ours to check for leaks; every ASan or UBSan
    # report still fails the test.
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
                    OUTPUT_VARIABLE asan_runtime OUTPUT_STRIP_TRAILING_WHITESPACE)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libstdc++.so
                    OUTPUT_VARIABLE cxx_runtime OUTPUT_STRIP_TRAILING_WHITESPACE)
    list(APPEND python_env "LD_PRELOAD=${asan_runtime} ${cxx_runtime}"
         ASAN_OPTIONS=detect_leaks=0:strict_string_checks=1 UBSAN_OPTIONS=print_stacktrace=1)
  endif()
  add_test(NAME python.bindings
           COMMAND ${CMAKE_COMMAND} -E env ${python_env} HANDARM_KIN=$<TARGET_FILE:handarm-kin>
                   HANDARM_RUN=$<TARGET_FILE:handarm-run>
                   HANDARM_CONFIGS=${PROJECT_SOURCE_DIR}/configs
                   /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python.bindings PROPERTIES TIMEOUT 600)
  add_test(NAME python.example.ik_puma
           COMMAND ${CMAKE_COMMAND} -E env ${python_env} /usr/bin/python3 ${PROJECT_SOURCE_DIR}/examples/ik_puma.py)
  add_test(NAME python.example.finger_fig3
           COMMAND ${CMAKE_COMMAND} -E env ${python_env} /usr/bin/python3 ${PROJECT_SOURCE_DIR}/examples/finger_fig3.py)
  add_test(NAME python.example.planar_run
           COMMAND ${CMAKE_COMMAND} -E env ${python_env} /usr/bin/python3 ${PROJECT_SOURCE_DIR}/examples/planar_run.py
                   ${CMAKE_CURRENT_BINARY_DIR}/python_examples)
endif()
# Not instrumented, so not in the sanitizer build: pip builds its own module, and the benchmark's worker
# interpreter does not preload ASan.
if(TARGET _handarm AND NOT HANDARM_SANITIZE)
  # `pip install .` into a throwaway venv (offline: --no-build-isolation), then handarm imported from it solves.
  add_test(NAME python.pip_install
           COMMAND ${PROJECT_SOURCE_DIR}/tools/check_pip_install.sh ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/pip_venv)
  set_tests_properties(python.pip_install PROPERTIES TIMEOUT 1200)
  # bench/python_peers.py (a benchmark, tools/bench.sh) on 20 targets with handarm alone, so that it never rots.
  add_test(NAME bench.python_peers_self_check
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/bench/python_peers.py --self-check --targets 20
                   --python-dir ${HANDARM_PYTHON_DIR})
endif()

# ctest -L real_robots: the arms and hands of example-robot-data (real_robots/robots.txt), one test per robot
# (real_robots.<id>): it loads as given, FK of every link = Pinocchio's, the default ik call solves >= 99.5 %
# of each tip's reachable targets. handarm under Debian's python3 as above; Pinocchio and the URDFs in the venv
# tools/setup.sh makes (build/venv). The solves' 20 ms budget is wall time: the tests run alone (RUN_SERIAL),
# and the sanitizer build, slower, checks the loading and FK only.
if(TARGET _handarm)
  set(HANDARM_REAL_ROBOTS_VENV ${PROJECT_SOURCE_DIR}/build/venv CACHE PATH
      "The venv of pin and example-robot-data for ctest -L real_robots (tools/setup.sh makes it)")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/real_robots/robots.txt)
  file(STRINGS real_robots/robots.txt real_robot_lines REGEX "^[a-z]")
  set(real_robots_test ${CMAKE_CURRENT_SOURCE_DIR}/real_robots/test_example_robot_data.py)
  foreach(line IN LISTS real_robot_lines)
    string(REGEX MATCH "^[^ ]+" id "${line}")
    set(nodes "${real_robots_test}::test_loads_as_given[${id}]"
              "${real_robots_test}::test_fk_of_every_link_equals_pinocchio[${id}]")
    if(NOT HANDARM_SANITIZE)
      list(APPEND nodes "${real_robots_test}::test_default_ik_solves_reachable_targets_of_every_tip[${id}]")
    endif()
    add_test(NAME real_robots.${id}
             COMMAND ${CMAKE_COMMAND} -E env ${python_env} HANDARM_REAL_ROBOTS_VENV=${HANDARM_REAL_ROBOTS_VENV}
                     /usr/bin/python3 -m pytest -q -s -p no:cacheprovider ${nodes})
    set_tests_properties(real_robots.${id} PROPERTIES LABELS real_robots TIMEOUT 600 RUN_SERIAL ON)
  endforeach()
  # bench/real_robots.py (a benchmark, tools/bench.sh) on 5 targets per tip of two robots, handarm and Pinocchio
  # (TRAC-IK's venv is the benchmark's own), so that it never rots: handarm solves every one; no times asserted.
  if(NOT HANDARM_SANITIZE)
    add_test(NAME bench.real_robots_self_check
             COMMAND ${CMAKE_COMMAND} -E env HANDARM_REAL_ROBOTS_VENV=${HANDARM_REAL_ROBOTS_VENV}
                     /usr/bin/python3 ${PROJECT_SOURCE_DIR}/bench/real_robots.py --self-check
                     --python-dir ${HANDARM_PYTHON_DIR})
    set_tests_properties(bench.real_robots_self_check PROPERTIES LABELS real_robots TIMEOUT 600 RUN_SERIAL ON)
  endif()
endif()
# The configs of configs/real/ (their URDFs from build/robot-packages, the venv's share folder) run in process
# on both plants and show what their headers claim (the switch, the held joints, the press).
add_test(NAME real_robots.configs
         COMMAND ${DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/real_robots/check_real_configs.py
                 $<TARGET_FILE:handarm-run> ${PROJECT_SOURCE_DIR}/configs/real ${CMAKE_CURRENT_BINARY_DIR}/real_configs)
set_tests_properties(real_robots.configs PROPERTIES LABELS real_robots TIMEOUT 900)

# --set overrides, sweeps and the quick plot through handarm-run (in process: no network).
handarm_add_test(test_experiments test_experiments.cpp)
target_compile_definitions(test_experiments PRIVATE HANDARM_CONFIGS_DIR="${PROJECT_SOURCE_DIR}/configs")
add_dependencies(test_experiments handarm-run)
add_test(NAME plot.units_and_quick_plot
         COMMAND ${DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_plot.py ${PROJECT_SOURCE_DIR}/tools/plot.py)

# handarm-run view in headless chromium (tools/setup.sh installs it): the page's frames against handarm-kin
# fk, its screenshot, bad input; and the live server, in a private network namespace (what listens there).
add_test(NAME view.page COMMAND ${DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_view.py $<TARGET_FILE:handarm-run>
                                $<TARGET_FILE:handarm-kin> ${PROJECT_SOURCE_DIR}/configs)
add_test(NAME view.live COMMAND ${PROJECT_SOURCE_DIR}/tools/in-netns.sh ${DEBIAN_PYTHON3}
                                ${CMAKE_CURRENT_SOURCE_DIR}/test_view.py $<TARGET_FILE:handarm-run>
                                $<TARGET_FILE:handarm-kin> ${PROJECT_SOURCE_DIR}/configs live)
set_tests_properties(view.page view.live PROPERTIES TIMEOUT 300)
