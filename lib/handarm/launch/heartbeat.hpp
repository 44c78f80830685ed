// A process's own heartbeat (process_status_t, by default at 1 Hz like procman's): who it is, how it is, and
// what it costs (CPU share since the previous heartbeat, resident memory), read from /proc.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

#include "handarm/process_status_t.hpp"

namespace handarm::launch {

struct ProcessUsage {
  double cpu_seconds = 0.0;  // user + system time so far
  int64_t rss_bytes = 0;
};

// From /proc/<pid>/stat; nullopt if there is no such process (or no /proc).
std::optional<ProcessUsage> readProcessUsage(pid_t pid);

class Heartbeat {
 public:
  using Clock = std::chrono::steady_clock;

  Heartbeat(std::string name, std::string run_id, std::chrono::milliseconds period = std::chrono::seconds(1));

  // True for the first call and then once every period.
  bool due(Clock::time_point now) const { return !last_ || now - *last_ >= period_; }

  // This process's status now (utime from the wall clock); resets the period.
  handarm::process_status_t make(int64_t tick, const std::string& state, int exit_code = 0);

  // How long until the next heartbeat is due (0 if it is).
  std::chrono::milliseconds untilDue(Clock::time_point now) const;

 private:
  std::string name_;
  std::string run_id_;
  std::chrono::milliseconds period_;
  std::optional<Clock::time_point> last_;
  double last_cpu_seconds_ = 0.0;
};

}  // namespace handarm::launch
