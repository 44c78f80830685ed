#include "handarm/runtime/scheduling.hpp"

#include <sched.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <vector>

namespace handarm::runtime {
namespace {

int setFifo(int priority) {
  sched_param parameters{};
  parameters.sched_priority = priority;
  return sched_setscheduler(0, SCHED_FIFO, &parameters) == 0 ? 0 : errno;
}

[[noreturn]] void refused(const config::Scenario& scenario, int error) {
  throw std::runtime_error(scenario.source + ": run.priority: " + std::to_string(scenario.run.priority) +
                           ": SCHED_FIFO refused (" + std::strerror(error) +
                           "); it needs root, CAP_SYS_NICE or an rtprio limit (ulimit -r)");
}

std::string joined(const std::vector<int>& cpus) {
  std::string text;
  for (const int cpu : cpus) text += (text.empty() ? "" : ",") + std::to_string(cpu);
  return text;
}

// The kernel's view of this process's affinity (/proc/self/status), "?" where it cannot be read.
std::string cpusAllowedList() {
  std::ifstream status("/proc/self/status");
  const std::string key = "Cpus_allowed_list:";
  for (std::string line; std::getline(status, line);) {
    if (line.compare(0, key.size(), key) == 0) return line.substr(line.find_first_not_of(" \t", key.size()));
  }
  return "?";
}

}  // namespace

std::string applyRunCpus(const config::Scenario& scenario, const std::string& process) {
  const auto found = scenario.run.cpus.find(process);
  if (found == scenario.run.cpus.end()) return "";
  cpu_set_t set;
  CPU_ZERO(&set);
  for (const int cpu : found->second) CPU_SET(cpu, &set);
  if (sched_setaffinity(0, sizeof set, &set) != 0) {
    throw std::runtime_error(scenario.source + ": run.cpus." + process + ": [" + joined(found->second) +
                             "]: sched_setaffinity refused (" + std::strerror(errno) + ")");
  }
  return "scheduling: CPUs " + joined(found->second) + " (Cpus_allowed_list " + cpusAllowedList() + ")";
}

std::string applyRunPriority(const config::Scenario& scenario) {
  if (scenario.run.priority == 0) return "";
  if (const int error = setFifo(scenario.run.priority)) refused(scenario, error);
  sched_param parameters{};
  sched_getparam(0, &parameters);
  return "scheduling: SCHED_FIFO priority " + std::to_string(parameters.sched_priority);
}

void checkRunPriority(const config::Scenario& scenario) {
  if (scenario.run.priority == 0) return;
  const pid_t child = fork();
  if (child < 0) throw std::runtime_error(std::string("run.priority: fork: ") + std::strerror(errno));
  if (child == 0) _exit(setFifo(scenario.run.priority) & 0xff);
  int status = 0;
  while (waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  const int error = WIFEXITED(status) ? WEXITSTATUS(status) : EINVAL;
  if (error != 0) refused(scenario, error);
}

}  // namespace handarm::runtime
