// handarm-run spy: lcm-spy on the URL of a (running) run, with the run's message types on its classpath, or a
// text monitor of its traffic.
#pragma once

#include <optional>
#include <string>

#include "handarm/runtime/run_plan.hpp"
#include "handarm/transport/message_authentication.hpp"

namespace handarm::runtime {

// Starts lcm-spy in place of this process on `lcm_url`, or when that is "" on the URL the run wrote to
// <output>/run.env. `print_only`: prints instead the one command that starts it so, for a shell
// (env CLASSPATH=... LCM_DEFAULT_URL=... lcm-spy). Throws
// std::invalid_argument when no run or no types jar is found, std::runtime_error when lcm-spy cannot start.
void spyOnRun(const RunPlan& plan, const std::string& lcm_url, bool print_only);

// handarm-run spy --text: the run's traffic in the terminal (text_monitor.hpp) until Ctrl-C, refreshed in place
// each second on a terminal, else a line a second. On `lcm_url` it shows any run's channels, else the run's of
// <output>/run.env. With `key` (a --key-file) only messages signed with it count, the others are refused and
// counted; without, the messages are read unverified, as lcm-spy reads them.
void monitorRun(const RunPlan& plan, const std::string& lcm_url, const std::optional<transport::RunKey>& key);

}  // namespace handarm::runtime
