# runtime: the distributed runtime over the core (lib/) and the plant (sim/). The scenario (a run's
# YAML, validated), the node classes (the processes' roles as plain classes: messages in -> messages or
# rows out), their roles on a bus, the node process harness, the channel recorder, and handarm-run's
# plan, launcher, in-process run, report, replay and spy. The apps are its mains.
add_library(handarm_runtime STATIC
  handarm/config/scenario.cpp
  handarm/node/logger.cpp
  handarm/node/message_columns.cpp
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

# The command line every handarm program shares (header only: CLI11 and the exit codes), also for the
# tools that do not run the runtime (handarm-kin, handarm-finger-figures).
add_library(handarm_command_line INTERFACE)
target_include_directories(handarm_command_line INTERFACE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(handarm_command_line INTERFACE CLI11::CLI11)
