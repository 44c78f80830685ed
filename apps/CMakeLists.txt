add_executable(handarm-kin handarm-kin/main.cpp handarm-kin/ik_command.cpp)
target_link_libraries(handarm-kin PRIVATE handarm_config handarm_ik handarm_io handarm_model CLI11::CLI11)
target_compile_options(handarm-kin PRIVATE ${HANDARM_WARNINGS})
target_include_directories(handarm-kin PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})  # common/command_line.hpp

add_executable(handarm-logger handarm-logger/main.cpp)
target_link_libraries(handarm-logger PRIVATE handarm_app_common)
target_compile_options(handarm-logger PRIVATE ${HANDARM_WARNINGS})

# The distributed runtime: the roles of the node classes on a bus, shared by the processes and by
# handarm-run (--inproc, replay).
add_library(handarm_app_common STATIC
  common/channel_recorder.cpp
  common/plant_role.cpp
  common/ik_role.cpp
  common/supervisor_role.cpp
  common/node_process.cpp
  common/robot_fingerprint.cpp
  common/run_monitor.cpp
  common/scheduling.cpp
  common/stop_signal.cpp)
target_include_directories(handarm_app_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(handarm_app_common PUBLIC handarm_node handarm_transport handarm_launch handarm_config CLI11::CLI11)
target_compile_options(handarm_app_common PRIVATE ${HANDARM_WARNINGS})

foreach(role plant ik supervisor)
  add_executable(handarm-${role} handarm-${role}/main.cpp)
  target_link_libraries(handarm-${role} PRIVATE handarm_app_common)
  target_compile_options(handarm-${role} PRIVATE ${HANDARM_WARNINGS})
endforeach()

add_executable(handarm-finger-figures handarm-finger-figures/main.cpp)
target_link_libraries(handarm-finger-figures PRIVATE handarm_config handarm_ik handarm_io CLI11::CLI11)
target_compile_options(handarm-finger-figures PRIVATE ${HANDARM_WARNINGS})
target_include_directories(handarm-finger-figures PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})  # common/command_line.hpp

add_executable(handarm-run
  handarm-run/main.cpp
  handarm-run/run_plan.cpp
  handarm-run/output_folder.cpp
  handarm-run/report.cpp
  handarm-run/inproc.cpp
  handarm-run/launcher.cpp
  handarm-run/isolation.cpp)
target_link_libraries(handarm-run PRIVATE handarm_app_common)
target_compile_options(handarm-run PRIVATE ${HANDARM_WARNINGS})
# handarm-run starts the other programs from its own directory.
add_dependencies(handarm-run handarm-logger handarm-plant handarm-ik handarm-supervisor)
