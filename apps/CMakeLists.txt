add_executable(handarm-kin handarm-kin/main.cpp)
target_link_libraries(handarm-kin PRIVATE handarm_config handarm_model CLI11::CLI11)
target_compile_options(handarm-kin PRIVATE ${HANDARM_WARNINGS})
