# runtime: the distributed runtime over the core (lib/) and the plant (sim/). The scenario (a run's
# YAML, validated), the node classes (the processes' roles as plain classes: messages in -> messages or
# rows out), their roles on a bus, the node process harness, the channel recorder, and handarm-run's
# plan, launcher, in-process run, report, replay and spy. The apps are its mains.
add_library(handarm_runtime STATIC
  handarm/config/scenario.cpp
  handarm/node/logger.cpp
  handarm/node/message_columns.cpp
  handarm/node/run_description.cpp
  handarm/node/message_checks.cpp
  handarm/node/scenario_task.cpp
  handarm/node/plant_node.cpp
  handarm/node/ik_node.cpp
  handarm/node/supervisor_node.cpp
  handarm/node/run_summary.cpp
  handarm/node/figure_table.cpp
  handarm/node/tick_window.cpp
  handarm/runtime/channel_recorder.cpp
  handarm/runtime/plant_role.cpp
  handarm/runtime/ik_role.cpp
  handarm/runtime/supervisor_role.cpp
  handarm/runtime/node_process.cpp
  handarm/runtime/robot_fingerprint.cpp
  handarm/runtime/run_monitor.cpp
  handarm/runtime/scheduling.cpp
  handarm/runtime/stop_signal.cpp
  handarm/runtime/run_plan.cpp
  handarm/runtime/output_folder.cpp
  handarm/runtime/report.cpp
  handarm/runtime/run_record.cpp
  handarm/runtime/inproc.cpp
  handarm/runtime/launcher.cpp
  handarm/runtime/run.cpp
  handarm/runtime/sweep.cpp
  handarm/runtime/plot_tool.cpp
  handarm/runtime/isolation.cpp
  handarm/runtime/replay.cpp
  handarm/runtime/spy.cpp)
target_include_directories(handarm_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(handarm_runtime
  PUBLIC handarm_config handarm_ik handarm_model handarm_io handarm_sim handarm_transport handarm_launch handarm_lcmtypes
         handarm_command_line
  PRIVATE yaml-cpp)
target_compile_options(handarm_runtime PRIVATE ${HANDARM_WARNINGS})
set_target_properties(handarm_runtime PROPERTIES POSITION_INDEPENDENT_CODE ON)  # linked into the Python module

# The command line every handarm program shares (header only: CLI11 and the exit codes), also for the
# tools that do not run the runtime (handarm-kin, handarm-finger-figures).
# --version says the project's version and, known at configure time, the git commit.
find_package(Git QUIET)
set(HANDARM_VERSION_TEXT ${PROJECT_VERSION})
if(GIT_EXECUTABLE)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --tags --dirty WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  OUTPUT_VARIABLE git_description OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE git_result
                  ERROR_QUIET)
  if(git_result EQUAL 0 AND git_description)
    set(HANDARM_VERSION_TEXT "${PROJECT_VERSION} (git ${git_description})")
  endif()
endif()
configure_file(handarm/runtime/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/handarm/runtime/version.hpp @ONLY)
add_library(handarm_command_line INTERFACE)
target_include_directories(handarm_command_line INTERFACE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/lib
                                                          ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(handarm_command_line INTERFACE CLI11::CLI11)

# The versions a run records in run.json: the project's, git describe of the source tree when it was
# configured (empty outside a git checkout), and ODE's from pkg-config (LCM's and Eigen's come from their headers).
find_package(Git QUIET)
set(HANDARM_GIT_DESCRIBE "")
if(GIT_EXECUTABLE)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty --tags WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  OUTPUT_VARIABLE HANDARM_GIT_DESCRIBE OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
configure_file(handarm/runtime/build_versions.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/handarm/runtime/build_versions.hpp
               @ONLY)
target_include_directories(handarm_runtime PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(handarm_runtime PRIVATE nlohmann_json::nlohmann_json)
