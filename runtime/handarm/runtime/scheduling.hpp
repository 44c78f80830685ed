// run.priority: the processes of a real-time run's loop under SCHED_FIFO so that a busy machine (the
// logger, other jobs) cannot delay them past a period: the plant and the IK, and the supervisor, whose
// set-points the IK needs two ticks ahead (beside a CPU hog a supervisor of normal priority left 3.1 % of the
// plant's steps without a command, 0.3-0.6 % under SCHED_FIFO: 20 s of planar_line at 1 kHz); run.cpus: each process on
// the CPUs its config gives. Both set before the bus is opened: LCM's receive thread inherits them.
#pragma once

#include <string>

#include "handarm/config/scenario.hpp"

namespace handarm::runtime {

// SCHED_FIFO at scenario.run.priority for the calling thread (and the threads it creates); nothing for
// priority 0. Throws std::runtime_error naming the config, the key and the value when the system
// refuses (root, CAP_SYS_NICE or an rtprio limit is needed). Returns a line for the log, or "".
std::string applyRunPriority(const config::Scenario& scenario);

// Whether applyRunPriority would succeed, tried in a child process so that the caller's own
// scheduling is untouched (the launcher, before it starts anything); throws as applyRunPriority.
void checkRunPriority(const config::Scenario& scenario);

// run.cpus: the calling thread (and the threads it creates) on the CPUs the scenario gives `process`
// ("plant", "ik", "supervisor", "logger"); nothing when it gives none. Returns a line for the log with the
// kernel's Cpus_allowed_list of this process afterwards, or "". Throws std::runtime_error naming the config,
// the key and the CPUs when the system refuses.
std::string applyRunCpus(const config::Scenario& scenario, const std::string& process);

}  // namespace handarm::runtime
