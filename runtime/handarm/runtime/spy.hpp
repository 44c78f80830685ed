// handarm-run spy: lcm-spy on the URL of a (running) run, with the run's message types on its classpath.
#pragma once

#include <string>

#include "handarm/runtime/run_plan.hpp"

namespace handarm::runtime {

// Starts lcm-spy in place of this process on `lcm_url`, or when that is "" on the URL the run wrote to
// <output>/run.env. `print_only`: prints instead the one command that starts it so, for a shell
// (env CLASSPATH=... LCM_DEFAULT_URL=... lcm-spy). Throws
// std::invalid_argument when no run or no types jar is found, std::runtime_error when lcm-spy cannot start.
void spyOnRun(const RunPlan& plan, const std::string& lcm_url, bool print_only);

}  // namespace handarm::runtime
