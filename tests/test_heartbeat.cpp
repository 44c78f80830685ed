// A process's own heartbeat: /proc usage, the 1 Hz period, CPU share between heartbeats.
#include <gtest/gtest.h>

#include <time.h>
#include <unistd.h>

#include <chrono>
#include <cmath>

#include "handarm/launch/heartbeat.hpp"

namespace handarm::test {
namespace {

using launch::Heartbeat;
using namespace std::chrono_literals;

double processCpuSeconds() {
  timespec now{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

// Spends `seconds` of CPU time, however busy the machine is.
void burn(double seconds) {
  volatile double sink = 0.0;
  const double end = processCpuSeconds() + seconds;
  while (processCpuSeconds() < end) sink = sink + std::sqrt(sink + 1.0);
}

TEST(Heartbeat, ProcessUsageComesFromProc) {
  const auto before = launch::readProcessUsage(getpid());
  ASSERT_TRUE(before);
  EXPECT_GT(before->rss_bytes, 1 << 20);
  burn(0.2);
  const auto after = launch::readProcessUsage(getpid());
  ASSERT_TRUE(after);
  EXPECT_NEAR(after->cpu_seconds - before->cpu_seconds, 0.2, 0.03);  // /proc counts in 10 ms ticks
  EXPECT_FALSE(launch::readProcessUsage(0x3ffffff0));                // above pid_max: no such process
}

TEST(Heartbeat, IsDueOncePerPeriodAndSaysWhoAndHowBusy) {
  Heartbeat heartbeat("ik", "run-7", 200ms);
  EXPECT_TRUE(heartbeat.due(Heartbeat::Clock::now()));
  const handarm::process_status_t first = heartbeat.make(-1, "running");
  EXPECT_EQ(first.name, "ik");
  EXPECT_EQ(first.run_id, "run-7");
  EXPECT_EQ(first.pid, getpid());
  EXPECT_EQ(first.state, "running");
  EXPECT_EQ(first.tick, -1);
  EXPECT_EQ(first.cpu_usage, 0.0);  // no previous heartbeat to measure from
  EXPECT_GT(first.rss_bytes, 0);
  const auto wall_now_us =
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count();
  EXPECT_LT(std::abs(first.utime - wall_now_us), 1000000);
  EXPECT_FALSE(heartbeat.due(Heartbeat::Clock::now()));
  EXPECT_GT(heartbeat.untilDue(Heartbeat::Clock::now()).count(), 100);
  const double cpu_start = processCpuSeconds();
  const auto wall_start = Heartbeat::Clock::now();
  burn(0.25);
  EXPECT_TRUE(heartbeat.due(Heartbeat::Clock::now()));
  EXPECT_EQ(heartbeat.untilDue(Heartbeat::Clock::now()).count(), 0);
  const handarm::process_status_t second = heartbeat.make(41, "exited", 3);
  const double wall = std::chrono::duration<double>(Heartbeat::Clock::now() - wall_start).count();
  // The share of a core the burn took, whatever else runs; /proc's 10 ms ticks blur it a little.
  EXPECT_NEAR(second.cpu_usage, (processCpuSeconds() - cpu_start) / wall, 0.1);
  EXPECT_GT(second.cpu_usage, 0.0);
  EXPECT_EQ(second.exit_code, 3);
  EXPECT_EQ(second.tick, 41);
}

}  // namespace
}  // namespace handarm::test
