# `import handarm`: the pybind11 module _handarm and the package around it, laid out in build/python so that
# PYTHONPATH=build/python imports it (the README says so); the tests run it from there.
# Debian's Python, whose numpy and pytest tools/setup.sh installs, whatever python3 is first on the PATH.
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(_handarm handarm_module.cpp bind_controller.cpp bind_runs.cpp)
target_link_libraries(_handarm PRIVATE handarm_ik handarm_config handarm_runtime)
target_compile_options(_handarm PRIVATE ${HANDARM_WARNINGS})
# handarm.__version__, and the Python the module is for, which `import handarm` names in a Python that cannot run it.
target_compile_definitions(_handarm PRIVATE HANDARM_VERSION="${PROJECT_VERSION}" HANDARM_PYTHON="${Python3_EXECUTABLE}"
                                            HANDARM_PYTHON_VERSION="${Python3_VERSION}")
set(HANDARM_PYTHON_DIR ${CMAKE_BINARY_DIR}/python CACHE INTERNAL "")
set_target_properties(_handarm PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${HANDARM_PYTHON_DIR}/handarm)
foreach(file __init__.py runs.py authentication.py _handarm.pyi py.typed)
  configure_file(handarm/${file} ${HANDARM_PYTHON_DIR}/handarm/${file} COPYONLY)
endforeach()
