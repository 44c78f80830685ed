// The logger's tables and the launcher's summary under forged, malformed and lost messages: a clean
// run's message stream (handarm-run --inproc's .lcmlog) is fed to a fresh recorder and summary, once as
// it came and once with attacks put in or a stretch of it lost, and the results are compared.
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "handarm/config/robot_config.hpp"
#include "handarm/node/run_summary.hpp"
#include "handarm/runtime/channel_recorder.hpp"
#include "handarm/transport/event_log.hpp"
#include "handarm/transport/messages.hpp"
#include "run_command.hpp"
#include "test_files.hpp"

namespace handarm::test {
namespace {

namespace fs = std::filesystem;

const std::string kConfig = std::string(HANDARM_CONFIGS_DIR) + "/planar_line.yaml";  // 1200 ticks, 4 joints
const std::string kRunId = "target";
const std::string kPrefix = "TARGET_";
const std::vector<std::string> kTables = {"state.csv",     "command.csv", "setpoint.csv", "gains.csv",
                                          "ik_status.csv", "force.csv",   "figure.csv"};

struct Event {
  std::string channel;
  std::vector<uint8_t> bytes;
  int64_t tick = -1;  // of the message, -1 for none
};

template <class Message>
Event encoded(const Message& message) {
  Event event{kPrefix + transport::ChannelOf<Message>::suffix,
              std::vector<uint8_t>(static_cast<size_t>(message.getEncodedSize())), message.tick};
  message.encode(event.bytes.data(), 0, static_cast<int>(event.bytes.size()));
  return event;
}

// The events of a clean run of kConfig, once per test program.
const std::vector<Event>& cleanRun() {
  static const std::vector<Event> events = [] {
    const std::string folder = temporaryDirectory("recorder-clean");
    const CommandResult run = runCommand({std::string(HANDARM_BIN_DIR) + "/handarm-run", kConfig, "--inproc",
                                          "--run-id", kRunId, "--lcmlog", "--output", folder});
    if (run.exit_code != 0) throw std::runtime_error("the clean run failed: " + run.out + run.err);
    std::vector<Event> read;
    transport::EventLogReader log(folder + "/run.lcmlog");
    while (log.next([&](const transport::RawMessage& raw) {
      Event event{raw.channel, std::vector<uint8_t>(static_cast<const uint8_t*>(raw.data),
                                                    static_cast<const uint8_t*>(raw.data) + raw.size)};
      transport::decodeRunMessage(raw.data, raw.size, [&](const auto& message) { event.tick = message.tick; });
      read.push_back(std::move(event));
    })) {
    }
    return read;
  }();
  return events;
}

class Recorder : public ::testing::Test {
 protected:
  Recorder() : scenario_(config::loadScenario(kConfig)) {}

  // The tables of `events` recorded into <folder_>/<name>; the recorder's gaps.
  std::vector<std::string> record(const std::vector<Event>& events, const std::string& name) {
    const std::string folder = folder_ + "/" + name;
    fs::create_directories(folder);
    runtime::ChannelRecorder recorder(folder, kPrefix, kRunId, "");
    recorder.followRun(scenario_, kRunId);
    for (const Event& event : events) {
      recorder.record({event.channel, event.bytes.data(), static_cast<int>(event.bytes.size()), 0});
    }
    filtered_ = recorder.filtered();
    return recorder.gaps();
  }

  node::RunSummary summarize(const std::vector<Event>& events) const {
    node::RunSummary summary(kRunId, node::messageShape(scenario_), "");
    for (const Event& event : events) {
      transport::decodeRunMessage(event.bytes.data(), static_cast<int>(event.bytes.size()), [&](const auto& message) {
        using Message = std::decay_t<decltype(message)>;
        if constexpr (std::is_same_v<Message, handarm::ik_status_t>) summary.onIkStatus(message);
        if constexpr (std::is_same_v<Message, handarm::gains_t>) summary.onGains(message);
        if constexpr (std::is_same_v<Message, handarm::setpoint_t>) summary.onSetpoint(message);
        if constexpr (std::is_same_v<Message, handarm::force_t>) summary.onForce(message);
        if constexpr (std::is_same_v<Message, handarm::joint_state_t>) summary.onStateReceived(message, 0.0);
        if constexpr (std::is_same_v<Message, handarm::joint_command_t>) summary.onCommandReceived(message, 0.0);
      });
    }
    return summary;
  }

  // A real message of `Message` from the clean run, as a template for forged ones.
  template <class Message>
  Message real() const {
    Message found;
    for (const Event& event : cleanRun()) {
      if (event.channel == kPrefix + transport::ChannelOf<Message>::suffix) {
        found.decode(event.bytes.data(), 0, static_cast<int>(event.bytes.size()));
        return found;
      }
    }
    throw std::runtime_error("no message on " + std::string(transport::ChannelOf<Message>::suffix));
  }

  // One forged message of every tick table at `tick`, each of the run's sizes and values.
  std::vector<Event> forgedAt(int64_t tick) const {
    std::vector<Event> forged;
    const auto add = [&](auto message) {
      message.tick = tick;
      forged.push_back(encoded(message));
    };
    auto state = real<handarm::joint_state_t>();
    state.position.assign(state.position.size(), 0.5);
    add(state);
    auto command = real<handarm::joint_command_t>();
    command.position.assign(command.position.size(), -0.5);
    add(command);
    auto setpoint = real<handarm::setpoint_t>();
    setpoint.x_d.assign(setpoint.x_d.size(), 9.0);
    add(setpoint);
    auto gains = real<handarm::gains_t>();
    gains.alpha1 = 1.0 - gains.alpha1;
    add(gains);
    auto status = real<handarm::ik_status_t>();
    status.tracking_error = 7.0;
    add(status);
    add(real<handarm::force_t>());
    return forged;
  }

  // The malformed messages of the issue: wrong sizes, NaN and inf, ticks outside the run.
  std::vector<Event> malformed() const {
    std::vector<Event> events;
    auto setpoint = real<handarm::setpoint_t>();
    setpoint.task_dim = 9;
    setpoint.x_d.assign(9, 0.25);
    setpoint.xdot_d.assign(9, 0.0);
    events.push_back(encoded(setpoint));  // a 9-valued set-point for tick 0
    auto state = real<handarm::joint_state_t>();
    state.num_joints = 1;
    state.position = state.velocity = state.effort = {0.1};
    events.push_back(encoded(state));  // a 1-joint state for tick 0
    auto status = real<handarm::ik_status_t>();
    status.tick = scenario_.ticks();
    status.tracking_error = std::nan("");
    events.push_back(encoded(status));  // NaN for the last tick
    status.tracking_error = std::numeric_limits<double>::infinity();
    status.tick = 3;
    events.push_back(encoded(status));
    for (const int64_t tick : std::vector<int64_t>{std::numeric_limits<int64_t>::max(), int64_t{1} << 60,
                                                   int64_t{scenario_.ticks()} + 2, -5}) {
      for (Event& event : forgedAt(tick)) events.push_back(std::move(event));
    }
    auto gains = real<handarm::gains_t>();
    gains.alpha1 = std::numeric_limits<double>::infinity();
    gains.tick = 1;
    events.push_back(encoded(gains));
    return events;
  }

  void expectSameTables(const std::string& a, const std::string& b) const {
    for (const std::string& table : kTables) {
      ASSERT_TRUE(fs::exists(folder_ + "/" + a + "/" + table)) << table;
      EXPECT_EQ(readFile(folder_ + "/" + a + "/" + table), readFile(folder_ + "/" + b + "/" + table)) << table;
    }
  }

  const std::string folder_ = temporaryDirectory("recorder");
  const config::Scenario scenario_;
  node::RejectionCounts filtered_;
};

// Forged and malformed messages before the run, with its last tick and all the way through it: the
// tables are the clean run's, byte for byte.
TEST_F(Recorder, ForgedAndMalformedMessagesLeaveTheTablesOfACleanRun) {
  EXPECT_TRUE(record(cleanRun(), "clean").empty());
  std::vector<Event> attacked = malformed();
  for (const Event& event : cleanRun()) {
    attacked.push_back(event);
    if (event.tick < 10 || event.channel != kPrefix + "STATE") continue;
    // Far ahead (a fixed tick while it is, and ticks moving with the run) and stale, every tick table.
    std::vector<int64_t> ticks = {event.tick + 40, event.tick + 300, event.tick - 300, event.tick - 20};
    if (event.tick + 40 < 1100) ticks.push_back(1100);
    for (const int64_t tick : ticks) {
      for (Event& forged : forgedAt(tick)) attacked.push_back(std::move(forged));
    }
    for (Event& bad : malformed()) attacked.push_back(std::move(bad));
  }
  for (Event& bad : malformed()) attacked.push_back(std::move(bad));
  EXPECT_TRUE(record(attacked, "attacked").empty());
  expectSameTables("attacked", "clean");
  EXPECT_GT(filtered_.wrong_size, 1000);
  EXPECT_GT(filtered_.future_tick, 1000);
  EXPECT_GT(filtered_.past_tick, 1000);
  EXPECT_GT(filtered_.not_finite, 1000);
}

// A recorder that lost a stretch of the run (a paused logger whose socket buffer overflowed) finds the
// run again after it and keeps its rows to the end; its gaps say which ticks it misses.
TEST_F(Recorder, ARecorderThatLostMessagesCatchesUpAndNamesTheGap) {
  record(cleanRun(), "clean");
  std::vector<Event> lossy;
  for (const Event& event : cleanRun()) {
    if (event.tick < 300 || event.tick >= 800) lossy.push_back(event);
  }
  const std::vector<std::string> gaps = record(lossy, "lossy");
  ASSERT_FALSE(gaps.empty());
  std::map<std::string, std::string> gap_of;
  for (const std::string& gap : gaps) gap_of[gap.substr(0, gap.find(' '))] = gap;
  for (const std::string& table : kTables) {
    ASSERT_EQ(gap_of.count(table), 1u) << table;
    const std::vector<std::string> clean_rows = [&] {
      std::vector<std::string> rows;
      std::istringstream in(readFile(folder_ + "/clean/" + table));
      for (std::string row; std::getline(in, row);) rows.push_back(row);
      return rows;
    }();
    std::istringstream in(readFile(folder_ + "/lossy/" + table));
    std::vector<std::string> rows;
    for (std::string row; std::getline(in, row);) rows.push_back(row);
    // Every row is the clean run's, the last one included; the catch-up costs a few ticks only.
    EXPECT_EQ(rows.back(), clean_rows.back()) << table;
    size_t c = 0;
    for (const std::string& row : rows) {
      while (c < clean_rows.size() && clean_rows[c] != row) ++c;
      ASSERT_LT(c, clean_rows.size()) << table << ": a row of no clean tick: " << row;
    }
    EXPECT_GE(rows.size() + 520, clean_rows.size()) << table;
  }
  EXPECT_EQ(gap_of["state.csv"].rfind("state.csv misses ", 0), 0u) << gap_of["state.csv"];
  EXPECT_NE(gap_of["state.csv"].find(" of 1201 ticks, the first 300"), std::string::npos) << gap_of["state.csv"];
  EXPECT_NE(gap_of["setpoint.csv"].find(" of 1202 ticks, the first 300"), std::string::npos) << gap_of["setpoint.csv"];
  EXPECT_NE(gap_of["figure.csv"].find(" of 1201 rows"), std::string::npos) << gap_of["figure.csv"];
}

// The launcher's summary of the same attacked stream is the clean one's: every tick counted once, no
// inf, no tick beyond the run, no false switch.
TEST_F(Recorder, SummaryOfForgedAndMalformedMessagesIsTheCleanRunsSummary) {
  const node::RunSummary clean = summarize(cleanRun());
  ASSERT_EQ(clean.ticks(), scenario_.ticks() + 1);
  std::vector<Event> attacked = malformed();
  for (const Event& event : cleanRun()) {
    attacked.push_back(event);
    if (event.tick < 10 || event.channel != kPrefix + "STATE") continue;
    for (Event& forged : forgedAt(event.tick + 300)) attacked.push_back(std::move(forged));
    for (Event& bad : malformed()) attacked.push_back(std::move(bad));
  }
  const node::RunSummary summary = summarize(attacked);
  EXPECT_EQ(summary.ticks(), clean.ticks());
  EXPECT_EQ(summary.lastTickSeen(), scenario_.ticks());
  EXPECT_EQ(summary.maxTrackingError(), clean.maxTrackingError());
  EXPECT_EQ(summary.rmsTrackingError(), clean.rmsTrackingError());
  ASSERT_EQ(summary.switches().size(), clean.switches().size());
  ASSERT_EQ(clean.switches().size(), 1u);
  EXPECT_EQ(summary.switches()[0].time, clean.switches()[0].time);
}

}  // namespace
}  // namespace handarm::test
