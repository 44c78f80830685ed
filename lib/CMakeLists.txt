# model: robot model from URDF, forward kinematics, Jacobians. No LCM, ODE or YAML here.
add_library(handarm_model
  handarm/model/model.cpp
  handarm/model/urdf_loader.cpp
  handarm/model/package_resolver.cpp
  handarm/model/compose.cpp
  handarm/model/kinematics.cpp
  handarm/model/joint_inertia.cpp
  handarm/model/structure.cpp)
target_include_directories(handarm_model PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<INSTALL_INTERFACE:include>)
target_include_directories(handarm_model SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS} ${console_bridge_INCLUDE_DIRS})
target_link_libraries(handarm_model PUBLIC Eigen3::Eigen PRIVATE handarm_io ${urdfdom_LIBRARIES} ${console_bridge_LIBRARIES})
target_compile_options(handarm_model PRIVATE ${HANDARM_WARNINGS})

# ik: tasks, the solvers of both papers (one per file), the hand-arm redundancy layer. No LCM, ODE or YAML.
add_library(handarm_ik
  handarm/ik/task.cpp
  handarm/ik/solver.cpp
  handarm/ik/jacobian_transpose.cpp
  handarm/ik/pseudoinverse.cpp
  handarm/ik/damped_least_squares.cpp
  handarm/ik/sdls.cpp
  handarm/ik/msdls.cpp
  handarm/ik/jt_msdls.cpp
  handarm/ik/switched.cpp
  handarm/ik/solver_factory.cpp
  handarm/ik/minimum_norm.cpp
  handarm/ik/hand_arm.cpp
  handarm/ik/gain_schedule.cpp
  handarm/ik/force_loop.cpp
  handarm/ik/whole_hand_task.cpp
  handarm/ik/weighted_task.cpp
  handarm/ik/velocity_controller.cpp
  handarm/ik/hand_arm_controller.cpp
  handarm/ik/orientation_task.cpp
  handarm/ik/task_stack.cpp
  handarm/ik/control_step.cpp
  handarm/ik/kinematic_loop.cpp)
target_link_libraries(handarm_ik PUBLIC handarm_model)
target_compile_options(handarm_ik PRIVATE ${HANDARM_WARNINGS})

# config: the robot description (YAML: a URDF and its joint groups) -> model, errors with file:line:col.
add_library(handarm_config
  handarm/config/robot_config.cpp
  handarm/config/yaml_reader.cpp)
target_include_directories(handarm_config PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<INSTALL_INTERFACE:include>)
target_link_libraries(handarm_config PUBLIC handarm_model PRIVATE handarm_io yaml-cpp)
target_compile_options(handarm_config PRIVATE ${HANDARM_WARNINGS})

# transport: the LCM adapter (typed publish/subscribe on a run's channels). The only
# library that links LCM.
add_library(handarm_transport
  handarm/transport/bus.cpp
  handarm/transport/channels.cpp
  handarm/transport/event_log.cpp
  handarm/transport/message_authentication.cpp
  handarm/transport/messages.cpp
  handarm/transport/run_url.cpp
  handarm/transport/udpm_receiver.cpp)
target_include_directories(handarm_transport PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(handarm_transport SYSTEM PRIVATE ${SODIUM_INCLUDE_DIR})
target_link_libraries(handarm_transport PUBLIC handarm_lcmtypes PRIVATE ${LCM_LIBRARY} ${SODIUM_LIBRARY})
target_compile_options(handarm_transport PRIVATE ${HANDARM_WARNINGS})

# io: file formats written by the processes (CSV), input files read whole, a run's files read and written
# safely, values quoted for messages and the shell.
add_library(handarm_io
  handarm/io/csv.cpp
  handarm/io/files.cpp
  handarm/io/quoting.cpp
  handarm/io/sha256.cpp)
target_include_directories(handarm_io PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<INSTALL_INTERFACE:include>)
target_include_directories(handarm_io SYSTEM PRIVATE ${SODIUM_INCLUDE_DIR})
target_link_libraries(handarm_io PRIVATE ${SODIUM_LIBRARY})
target_compile_options(handarm_io PRIVATE ${HANDARM_WARNINGS})

# launch: process supervision for the launcher (fork/exec, process groups, output, readiness, stop)
# and every process's own heartbeat.
add_library(handarm_launch
  handarm/launch/heartbeat.cpp
  handarm/launch/process_manager.cpp)
target_include_directories(handarm_launch PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(handarm_launch PUBLIC handarm_lcmtypes PRIVATE handarm_io)
target_compile_options(handarm_launch PRIVATE ${HANDARM_WARNINGS})

# The installed package's names: handarm::model, handarm::ik, handarm::io, handarm::config (cmake/Install.cmake).
# Position-independent, so that the Python module (python/) links them.
foreach(part model ik io config)
  set_target_properties(handarm_${part} PROPERTIES EXPORT_NAME ${part} POSITION_INDEPENDENT_CODE ON)
endforeach()
# The runtime's (handarm.run, handarm.HandArmController) too.
set_target_properties(handarm_transport handarm_launch PROPERTIES POSITION_INDEPENDENT_CODE ON)
