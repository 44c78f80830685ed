add_executable(handarm-kin handarm-kin/main.cpp handarm-kin/ik_command.cpp)
target_link_libraries(handarm-kin PRIVATE handarm_config handarm_ik handarm_model CLI11::CLI11)
target_compile_options(handarm-kin PRIVATE ${HANDARM_WARNINGS})
