# model: robot model from URDF, forward kinematics, Jacobians. No LCM, ODE or YAML here.
add_library(handarm_model
  handarm/model/model.cpp
  handarm/model/urdf_loader.cpp
  handarm/model/kinematics.cpp)
target_include_directories(handarm_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(handarm_model SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS} ${console_bridge_INCLUDE_DIRS})
target_link_libraries(handarm_model PUBLIC Eigen3::Eigen PRIVATE ${urdfdom_LIBRARIES} ${console_bridge_LIBRARIES})
target_compile_options(handarm_model PRIVATE ${HANDARM_WARNINGS})

# config: YAML -> validated structs (robot description with joint groups), errors with file:line:col.
add_library(handarm_config
  handarm/config/robot_config.cpp)
target_include_directories(handarm_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(handarm_config PUBLIC handarm_model PRIVATE yaml-cpp)
target_compile_options(handarm_config PRIVATE ${HANDARM_WARNINGS})
