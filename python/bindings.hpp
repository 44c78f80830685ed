// The parts of the module _handarm beyond the model and the solvers (handarm_module.cpp), each in its own file.
#pragma once

#include <string>
#include <vector>

#include <pybind11/pybind11.h>

#include "handarm/config/yaml_reader.hpp"

namespace handarm::python {

// A path argument, refused whole (escaped, in a ValueError naming the argument) when it holds a NUL byte: the
// C++ code that opens it as a C string would see only the part before it, another file.
const std::string& pathOf(const std::string& path, const char* name);

// A float as Python's repr writes it: the shortest text that reads back as the same number (4.1e-07, not 0.000000).
std::string floatRepr(double value);

// A Python `overrides` argument as handarm-run's --set: None, {'key.path': value} (the value written as JSON,
// which is YAML) or ['key.path=value', ...]; the errors name "--set key.path=value" as the CLI's do.
std::vector<config::Override> overridesOf(const pybind11::object& overrides);

// HandArmController and ControlStatus: a scenario's velocity-level controller one step at a time.
void bindController(pybind11::module_& module);

// run(), check() and the attributes of ConfigError: handarm-run --inproc and handarm-run check in this process.
void bindRuns(pybind11::module_& module);

}  // namespace handarm::python
