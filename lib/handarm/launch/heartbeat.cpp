#include "handarm/launch/heartbeat.hpp"

#include <unistd.h>

#include <fstream>
#include <sstream>
#include <vector>

#include "handarm/io/wall_clock.hpp"

namespace handarm::launch {

std::optional<ProcessUsage> readProcessUsage(pid_t pid) {
  std::ifstream file("/proc/" + std::to_string(pid) + "/stat");
  std::string text;
  if (!std::getline(file, text)) return std::nullopt;
  // "pid (comm) state ppid ...": comm may hold spaces and parentheses, so split after the last ')'.
  const size_t comm_end = text.rfind(')');
  if (comm_end == std::string::npos) return std::nullopt;
  std::istringstream fields(text.substr(comm_end + 1));
  std::vector<std::string> values;  // values[0] is field 3 (state)
  for (std::string value; fields >> value;) values.push_back(value);
  constexpr size_t kUtime = 14 - 3, kStime = 15 - 3, kRss = 24 - 3;
  if (values.size() <= kRss) return std::nullopt;
  const double ticks_per_second = static_cast<double>(sysconf(_SC_CLK_TCK));
  ProcessUsage usage;
  usage.cpu_seconds = (std::stod(values[kUtime]) + std::stod(values[kStime])) / ticks_per_second;
  usage.rss_bytes = std::stoll(values[kRss]) * sysconf(_SC_PAGESIZE);
  return usage;
}

Heartbeat::Heartbeat(std::string name, std::string run_id, std::chrono::milliseconds period)
    : name_(std::move(name)), run_id_(std::move(run_id)), period_(period) {}

std::chrono::milliseconds Heartbeat::untilDue(Clock::time_point now) const {
  if (due(now)) return std::chrono::milliseconds(0);
  return std::chrono::ceil<std::chrono::milliseconds>(*last_ + period_ - now);
}

handarm::process_status_t Heartbeat::make(int64_t tick, const std::string& state, int exit_code) {
  const Clock::time_point now = Clock::now();
  const ProcessUsage usage = readProcessUsage(getpid()).value_or(ProcessUsage{});
  handarm::process_status_t status;
  status.utime = io::wallMicroseconds();
  status.run_id = run_id_;
  status.tick = tick;
  status.name = name_;
  status.pid = static_cast<int32_t>(getpid());
  status.state = state;
  status.exit_code = exit_code;
  status.restarts = 0;  // the launcher does not restart processes
  const double elapsed = last_ ? std::chrono::duration<double>(now - *last_).count() : 0.0;
  status.cpu_usage = elapsed > 0.0 ? (usage.cpu_seconds - last_cpu_seconds_) / elapsed : 0.0;
  status.rss_bytes = usage.rss_bytes;
  last_ = now;
  last_cpu_seconds_ = usage.cpu_seconds;
  return status;
}

}  // namespace handarm::launch
