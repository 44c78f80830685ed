// The parts of the module _handarm beyond the model and the solvers (handarm_module.cpp), each in its own file.
#pragma once

#include <string>
#include <vector>

#include <pybind11/pybind11.h>

#include "handarm/config/yaml_reader.hpp"

namespace handarm::python {

// A Python `overrides` argument as handarm-run's --set: None, {'key.path': value} (the value written as JSON,
// which is YAML) or ['key.path=value', ...]; the errors name "--set key.path=value" as the CLI's do.
std::vector<config::Override> overridesOf(const pybind11::object& overrides);

// HandArmController and ControlStatus: a scenario's velocity-level controller one step at a time.
void bindController(pybind11::module_& module);

// run(), check() and the attributes of ConfigError: handarm-run --inproc and handarm-run check in this process.
void bindRuns(pybind11::module_& module);

}  // namespace handarm::python
