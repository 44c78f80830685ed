# sim: the ODE plant (world from the model, joint servos, force sensors, environment) and the kinematic
# plant beside it. The only library that knows ODE; its public headers hold no ODE type.
add_library(handarm_sim
  handarm/sim/body_layout.cpp
  handarm/sim/kinematic_plant.cpp
  handarm/sim/mesh_file.cpp
  handarm/sim/plant.cpp
  handarm/sim/plant_checks.cpp
  handarm/sim/plant_contacts.cpp
  handarm/sim/sensor_noise.cpp
  handarm/sim/plant_dynamics.cpp
  handarm/sim/plant_world.cpp
  handarm/sim/servo.cpp)
target_include_directories(handarm_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(handarm_sim PUBLIC handarm_model PRIVATE PkgConfig::ODE PkgConfig::ASSIMP handarm_io)
target_compile_options(handarm_sim PRIVATE ${HANDARM_WARNINGS})
set_target_properties(handarm_sim PROPERTIES POSITION_INDEPENDENT_CODE ON)  # linked into the Python module
