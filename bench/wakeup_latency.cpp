// What this machine allows a 1 kHz loop: one thread under SCHED_FIFO sleeps to each period's deadline
// (clock_nanosleep, absolute) and measures how late it wakes, with nothing else to do. A real-time run's
// plant cannot step on time more often than this thread wakes on time, so tools/bench_runtime.sh reports
// it beside the run's missed steps.
//   usage: wakeup_latency SECONDS PRIORITY    prints one TSV line (see kHeader); exit 2 on bad arguments
//   or where SCHED_FIFO is refused
#include <sched.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace {

constexpr long kPeriodNs = 1000000;
constexpr const char* kHeader = "seconds\tpriority\twakeups\tlate_500us\tlate_1ms\tp99_us\tmax_us";

long parsePositive(const char* text, const char* what) {
  char* end = nullptr;
  errno = 0;
  const long value = std::strtol(text, &end, 10);
  if (errno != 0 || end == text || *end != '\0' || value <= 0) {
    std::fprintf(stderr, "wakeup_latency: %s must be a positive integer, not '%s'\n", what, text);
    std::exit(2);
  }
  return value;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: wakeup_latency SECONDS PRIORITY\n");
    return 2;
  }
  const long seconds = parsePositive(argv[1], "SECONDS");
  const long priority = parsePositive(argv[2], "PRIORITY");
  sched_param parameters{};
  parameters.sched_priority = static_cast<int>(priority);
  if (sched_setscheduler(0, SCHED_FIFO, &parameters) != 0) {
    std::fprintf(stderr, "wakeup_latency: SCHED_FIFO priority %ld refused (%s)\n", priority, std::strerror(errno));
    return 2;
  }
  const long wakeups = seconds * (1000000000 / kPeriodNs);
  std::vector<long> late_us(static_cast<size_t>(wakeups));
  timespec deadline;
  clock_gettime(CLOCK_MONOTONIC, &deadline);
  for (long& late : late_us) {
    deadline.tv_nsec += kPeriodNs;
    if (deadline.tv_nsec >= 1000000000) {
      deadline.tv_nsec -= 1000000000;
      ++deadline.tv_sec;
    }
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr) == EINTR) {
    }
    timespec now;
    clock_gettime(CLOCK_MONOTONIC, &now);
    late = ((now.tv_sec - deadline.tv_sec) * 1000000000 + (now.tv_nsec - deadline.tv_nsec)) / 1000;
  }
  const auto count_over = [&](long us) {
    return std::count_if(late_us.begin(), late_us.end(), [us](long l) { return l > us; });
  };
  const long late_500us = count_over(500), late_1ms = count_over(1000);
  std::vector<long> sorted = late_us;
  std::sort(sorted.begin(), sorted.end());
  std::printf("%s\n%ld\t%ld\t%ld\t%ld\t%ld\t%ld\t%ld\n", kHeader, seconds, priority, wakeups, late_500us, late_1ms,
              sorted[static_cast<size_t>(wakeups * 99 / 100)], sorted.back());
  return 0;
}
