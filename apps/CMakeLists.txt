add_executable(handarm-kin handarm-kin/main.cpp handarm-kin/ik_command.cpp)
target_link_libraries(handarm-kin PRIVATE handarm_config handarm_ik handarm_model CLI11::CLI11)
target_compile_options(handarm-kin PRIVATE ${HANDARM_WARNINGS})

add_executable(handarm-logger handarm-logger/main.cpp)
target_link_libraries(handarm-logger PRIVATE handarm_node handarm_transport handarm_launch handarm_io CLI11::CLI11)
target_compile_options(handarm-logger PRIVATE ${HANDARM_WARNINGS})
