# The example plant of docs/plant-contract.md: a robot outside the simulator, on LCM and the message types
# alone. Built with the project (test_run runs a run against it), not installed.
add_executable(example_plant example_plant.cpp)
target_link_libraries(example_plant PRIVATE handarm_lcmtypes ${LCM_LIBRARY})
target_compile_options(example_plant PRIVATE ${HANDARM_WARNINGS})
