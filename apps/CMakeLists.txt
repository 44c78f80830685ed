# The programs: mains only, over the runtime (runtime/) or, for the tools that never run a scenario,
# the core alone (handarm-kin links no ODE and no LCM).
add_executable(handarm-kin handarm-kin/main.cpp handarm-kin/ik_command.cpp handarm-kin/describe.cpp)
target_link_libraries(handarm-kin PRIVATE handarm_config handarm_ik handarm_io handarm_model handarm_command_line
                      nlohmann_json::nlohmann_json)
target_compile_options(handarm-kin PRIVATE ${HANDARM_WARNINGS})

add_executable(handarm-finger-figures handarm-finger-figures/main.cpp)
target_link_libraries(handarm-finger-figures PRIVATE handarm_config handarm_ik handarm_io handarm_command_line)
target_compile_options(handarm-finger-figures PRIVATE ${HANDARM_WARNINGS})

foreach(program logger plant ik supervisor run)
  add_executable(handarm-${program} handarm-${program}/main.cpp)
  target_link_libraries(handarm-${program} PRIVATE handarm_runtime)
  target_compile_options(handarm-${program} PRIVATE ${HANDARM_WARNINGS})
endforeach()
# handarm-run starts the other programs from its own directory.
add_dependencies(handarm-run handarm-logger handarm-plant handarm-ik handarm-supervisor)
# handarm-run plot and sweep --plot run tools/plot.py from share/handarm/ beside bin/ (as installed).
configure_file(${PROJECT_SOURCE_DIR}/tools/plot.py ${CMAKE_BINARY_DIR}/share/handarm/plot.py COPYONLY)
