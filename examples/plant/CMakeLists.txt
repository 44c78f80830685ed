# The example plant of docs/plant-contract.md: a robot outside the simulator, on LCM and the message types
# alone. Built with the project (test_run runs a run against it), not installed.
add_executable(example_plant example_plant.cpp)
target_include_directories(example_plant SYSTEM PRIVATE ${SODIUM_INCLUDE_DIR})
target_link_libraries(example_plant PRIVATE handarm_lcmtypes ${LCM_LIBRARY} ${SODIUM_LIBRARY})
target_compile_options(example_plant PRIVATE ${HANDARM_WARNINGS})
# GCC 12's -fsanitize=undefined breaks a call through a member-function pointer held in an object
# ((s->handler->*s->method)(...), as in LCM's LCMMHSubscription::cb_func): the program crashes in the vptr
# check with "member access within null pointer". Ten lines of plain C++ reproduce it; clang does not.
if(HANDARM_SANITIZE)
  target_compile_options(example_plant PRIVATE -fno-sanitize=vptr)
endif()
