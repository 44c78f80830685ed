// handarm-logger as a real process on real UDP multicast, started by the ProcessManager and gated
// on its first heartbeat, inside the private network namespace ctest gives this test
// (tools/in-netns.sh). Its CSV files must equal the Logger's output for the same messages, byte for
// byte, and survive a SIGKILL.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/stat.h>
#include <lcm/lcm-cpp.hpp>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "handarm/launch/process_manager.hpp"
#include "handarm/node/logger.hpp"
#include "handarm/transport/bus.hpp"
#include "handarm/transport/channels.hpp"
#include "lcm_samples.hpp"
#include "run_command.hpp"
#include "string_sink.hpp"
#include "test_files.hpp"

namespace handarm::test {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

const std::string kLogger = std::string(HANDARM_BIN_DIR) + "/handarm-logger";

size_t lineCount(const std::string& path) {
  const std::string text = readFile(path);
  return static_cast<size_t>(std::count(text.begin(), text.end(), '\n'));
}

// What the Logger class writes for the same messages: the reference for the process's files.
class ExpectedTables {
 public:
  ExpectedTables()
      : logger_([this](const std::string& channel) { return std::make_unique<StringSink>(texts_[channel]); }) {}
  template <class Message>
  void add(const std::string& channel, const Message& message) {
    logger_.record(channel, message);
  }
  const std::string& text(const std::string& channel) { return texts_[channel]; }

 private:
  std::map<std::string, std::string> texts_;
  node::Logger logger_;
};

// The run's key in `directory`/run.key.
transport::RunKey newKeyIn(const std::string& directory) {
  transport::writeNewRunKeyFile(directory + "/run.key");
  return transport::readRunKeyFile(directory + "/run.key");
}

// A logger process of run prefix RUN1_ on `port`, started and gated by a process manager that hears the
// run's heartbeats on its own bus; the run's messages signed with its key.
class LoggerProcess {
 public:
  explicit LoggerProcess(int port)
      : directory(temporaryDirectory("logger")),
        url(transport::defaultUrl(port)),
        key(newKeyIn(directory)),
        bus(url, "RUN1_", transport::Listen::kOwnPorts, key),
        processes([](std::string_view) {}) {
    heartbeats_ = bus.subscribe<handarm::process_status_t>(
        [this](const handarm::process_status_t& status) { processes.onHeartbeat(status.name); }, 0);
    processes.watch(bus.fileDescriptor(), [this] { bus.handlePending(); });
  }

  std::optional<launch::ProcessEvent> start() {
    launch::ProcessSpec spec;
    spec.name = "logger";
    spec.argv = {kLogger,
                 "--output",
                 directory,
                 "--lcm-url",
                 url,
                 "--prefix",
                 "RUN1_",
                 "--run-id",
                 "run-a",
                 "--lcmlog",
                 directory + "/run.lcmlog",
                 "--key-file",
                 directory + "/run.key"};
    spec.argv.insert(spec.argv.end(), extra_arguments.begin(), extra_arguments.end());
    spec.log_path = directory + "/logger.log";
    spec.ready_timeout = 5000ms;
    return processes.startInOrder({spec});
  }

  // Polls (keeping the logger's output and heartbeats flowing) until `file` has `lines` lines.
  bool waitForLines(const std::string& file, size_t lines) {
    const auto deadline = Clock::now() + 5s;
    while (lineCount(directory + "/" + file) < lines && Clock::now() < deadline) processes.poll(20ms);
    return lineCount(directory + "/" + file) == lines;
  }

  std::string directory;
  std::string url;
  transport::RunKey key;
  std::vector<std::string> extra_arguments;
  transport::Bus bus;
  launch::ProcessManager processes;

 private:
  transport::Subscription heartbeats_;
};

std::map<std::string, int> lcmlogEventsPerChannel(const std::string& path) {
  lcm::LogFile log(path, "r");
  std::map<std::string, int> counts;
  if (!log.good()) return counts;
  for (const lcm::LogEvent* event = log.readNextEvent(); event != nullptr; event = log.readNextEvent()) {
    ++counts[event->channel];
  }
  return counts;
}

TEST(LoggerProcess, WritesEveryMessageOfItsRunExactlyAsTheLoggerClassDoes) {
  LoggerProcess logger(7831);
  ASSERT_FALSE(logger.start());  // ready: its first heartbeat came over LCM
  transport::Bus other_run(logger.url, "RUN2_", transport::Listen::kOwnPorts, logger.key);
  ExpectedTables expected;
  for (int tick = 0; tick < 100; ++tick) {
    logger.bus.publish(sampleJointState(tick));
    expected.add("STATE", sampleJointState(tick));
    logger.bus.publish(sampleIkStatus(tick));
    expected.add("IK_STATUS", sampleIkStatus(tick));
    other_run.publish(sampleJointState(1000 + tick));
  }
  logger.bus.publish(sampleForce(5));
  expected.add("FORCE", sampleForce(5));
  const uint8_t junk[7] = {1, 2, 3, 4, 5, 6, 7};
  logger.bus.publishRaw("RUN1_JUNK", junk, sizeof junk);

  ASSERT_TRUE(logger.waitForLines("state.csv", 101));
  ASSERT_TRUE(logger.waitForLines("ik_status.csv", 101));
  ASSERT_TRUE(logger.waitForLines("force.csv", 2));
  logger.processes.stopAll();
  EXPECT_EQ(logger.processes.status("logger").exit_code, 0);  // SIGTERM is its normal stop

  EXPECT_EQ(readFile(logger.directory + "/state.csv"), expected.text("STATE"));
  EXPECT_EQ(readFile(logger.directory + "/ik_status.csv"), expected.text("IK_STATUS"));
  EXPECT_EQ(readFile(logger.directory + "/force.csv"), expected.text("FORCE"));
  struct stat info {};
  EXPECT_NE(stat((logger.directory + "/junk.csv").c_str(), &info), 0);
  const std::string output = readFile(logger.directory + "/logger.log");
  EXPECT_NE(output.find("handarm-logger: rejected JUNK: 7 bytes that are no handarm message"), std::string::npos)
      << output;
  const std::string heartbeats = readFile(logger.directory + "/heartbeat.csv");
  EXPECT_EQ(heartbeats.rfind("t_s,wall_time_s,run_id,tick,process_name,pid,state_name,exit_code,restarts_count,cpu_"
                             "usage_ratio,rss_bytes\n",
                             0),
            0u);
  EXPECT_NE(heartbeats.find(",run-a,"), std::string::npos);
  EXPECT_NE(heartbeats.find(",logger,"), std::string::npos);

  const auto events = lcmlogEventsPerChannel(logger.directory + "/run.lcmlog");
  EXPECT_EQ(events.count("RUN2_STATE"), 0u);
  EXPECT_EQ(events.at("RUN1_STATE"), 100);
  EXPECT_EQ(events.at("RUN1_IK_STATUS"), 100);
  EXPECT_EQ(events.at("RUN1_JUNK"), 1);
}

TEST(LoggerProcess, AKilledLoggerLeavesEveryRowItReceived) {
  LoggerProcess logger(7832);
  ASSERT_FALSE(logger.start());
  ExpectedTables expected;
  for (int tick = 0; tick < 50; ++tick) {
    logger.bus.publish(sampleJointState(tick));
    expected.add("STATE", sampleJointState(tick));
  }
  ASSERT_TRUE(logger.waitForLines("state.csv", 51));
  ASSERT_EQ(kill(logger.processes.status("logger").pid, SIGKILL), 0);
  const auto deadline = Clock::now() + 2s;
  while (logger.processes.anyRunning() && Clock::now() < deadline) logger.processes.poll(20ms);
  EXPECT_EQ(logger.processes.status("logger").exit_signal, SIGKILL);
  EXPECT_EQ(readFile(logger.directory + "/state.csv"), expected.text("STATE"));
  EXPECT_EQ(lcmlogEventsPerChannel(logger.directory + "/run.lcmlog").at("RUN1_STATE"), 50);
}

// The last line of a file.
std::string lastLine(const std::string& path) {
  std::istringstream in(readFile(path));
  std::string last;
  for (std::string line; std::getline(in, line);) last = line;
  return last;
}

// A state of the planar robot (4 joints) of run-a.
handarm::joint_state_t planarState(int64_t tick) {
  handarm::joint_state_t state = sampleJointState(tick);
  state.num_joints = 4;
  state.position = state.velocity = state.effort = {0.1, 0.2, 0.3, 0.4};
  return state;
}

// A logger stopped (SIGSTOP) while its run goes on loses what overflows its socket buffer; once it runs
// again it finds the run far ahead and must keep logging it, not reject it to the end as "future". At
// its end it names the ticks it lost and exits with 3.
TEST(LoggerProcess, ALoggerThatWasStoppedCatchesUpWithTheRunAndNamesItsGap) {
  LoggerProcess logger(7833);
  logger.url += "&recv_buf_size=100000";  // small, so that the pause surely overflows it
  // The run's scenario: the planar robot for 60 s, 12000 ticks.
  std::string config = readFile(std::string(HANDARM_ROBOTS_DIR) + "/../planar_line.yaml");
  config.replace(config.find("robot: robots/"), 14, "robot: " + std::string(HANDARM_ROBOTS_DIR) + "/");
  config.replace(config.find("duration: 6.0"), 13, "duration: 60.0");
  std::ofstream(logger.directory + "/planar.yaml") << config;
  logger.extra_arguments = {"--config", logger.directory + "/planar.yaml"};
  ASSERT_FALSE(logger.start());
  for (int tick = 0; tick < 100; ++tick) logger.bus.publish(planarState(tick));
  ASSERT_TRUE(logger.waitForLines("state.csv", 101));
  const pid_t pid = logger.processes.status("logger").pid;
  ASSERT_EQ(kill(pid, SIGSTOP), 0);
  int64_t tick = 100;
  for (; tick < 5000; ++tick) logger.bus.publish(planarState(tick));  // ~800 kB: far more than its buffer
  ASSERT_EQ(kill(pid, SIGCONT), 0);
  // The run goes on until the logger has found it again.
  const auto deadline = Clock::now() + 20s;
  const auto lastTick = [&] {
    const std::string line = lastLine(logger.directory + "/state.csv");
    const size_t second = line.find(',', line.find(',') + 1);
    return std::stoll(line.substr(second + 1, line.find(',', second + 1) - second - 1));
  };
  while (lastTick() < 5000 && Clock::now() < deadline) {
    logger.bus.publish(planarState(tick++));
    logger.processes.poll(2ms);
  }
  ASSERT_GE(lastTick(), 5000) << "the logger did not catch up; its last row: "
                              << lastLine(logger.directory + "/state.csv");
  const size_t rows = lineCount(logger.directory + "/state.csv");
  const int64_t first_after = tick;
  for (int k = 0; k < 50; ++k) logger.bus.publish(planarState(tick++));
  ASSERT_TRUE(logger.waitForLines("state.csv", rows + 50));
  EXPECT_EQ(lastTick(), first_after + 49);
  logger.processes.stopAll();
  EXPECT_EQ(logger.processes.status("logger").exit_code, 3);
  const std::string output = readFile(logger.directory + "/logger.log");
  EXPECT_TRUE(std::regex_search(
      output, std::regex("handarm-logger: gap: state.csv misses \\d+ of 12001 ticks, the first \\d+\n")))
      << output;
}

void expectBadInput(const std::vector<std::string>& arguments, const std::string& expected_error) {
  std::vector<std::string> argv = {kLogger};
  argv.insert(argv.end(), arguments.begin(), arguments.end());
  const CommandResult result = runCommand(argv);
  EXPECT_EQ(result.exit_code, 2) << expected_error;
  EXPECT_NE(result.err.find(expected_error), std::string::npos) << result.err;
}

TEST(LoggerProcess, BadInputExitsWithTwoAndSaysWhat) {
  unsetenv("LCM_DEFAULT_URL");
  const std::string directory = temporaryDirectory("logger");
  const std::string url = transport::defaultUrl(7833);
  expectBadInput({"--lcm-url", url}, "--output is required");
  expectBadInput({"--output", directory, "--lcm-url", "bogus://x"}, "cannot open LCM URL 'bogus://x'");
  expectBadInput({"--output", directory, "--lcm-url", url, "--prefix", "run-1"},
                 "channel prefix 'run-1' may only hold capitals, digits and '_'");
  expectBadInput({"--output", directory}, "no LCM URL");
  expectBadInput({"--output", "/proc/handarm", "--lcm-url", url}, "--output '/proc/handarm'");
  expectBadInput({"--output", directory, "--lcm-url", url, "--lcmlog", "/nonexistent-dir/run.lcmlog"},
                 "cannot create LCM log '/nonexistent-dir/run.lcmlog'");
  expectBadInput({"--output", directory, "--lcm-url", url, "--colour", "red"}, "--colour");
  const std::string planar = std::string(HANDARM_ROBOTS_DIR) + "/../planar_line.yaml";
  expectBadInput(
      {"--output", directory, "--lcm-url", url, "--prefix", "RUN_", "--run-id", "a", "--config", planar},
      "handarm-logger: the run signs its messages (run.authenticate): give --key-file (handarm-run gives its "
      "processes the run's)\n");
  expectBadInput({"--output", directory, "--lcm-url", url, "--key-file", directory + "/none.key"},
                 "handarm-logger: " + directory + "/none.key: cannot open the key file (No such file or directory)\n");
  const CommandResult without_run_id =
      runCommand({kLogger, "--output", directory + "/figure", "--lcm-url", url, "--prefix", "RUN_", "--config",
                  std::string(HANDARM_ROBOTS_DIR) + "/../planar_line.yaml"});
  EXPECT_EQ(without_run_id.exit_code, 2);
  EXPECT_EQ(without_run_id.err,
            "handarm-logger: --config needs --run-id: figure.csv and the check for missing ticks take the messages of "
            "one run, the one with that id\n");
  EXPECT_FALSE(std::filesystem::exists(directory + "/figure"));
}

}  // namespace
}  // namespace handarm::test
