// The logger's wiring: every message of a run -> node::Logger -> one CSV file per channel
// (<folder>/<suffix in lower case>.csv, e.g. state.csv), each row written as it arrives, and
// optionally every message to an .lcmlog and the figure-shaped table of the run (figure.csv). The
// tables take each tick's message once, within the window of ticks the run is at (node::TickWindow),
// so that a run with stray, hostile or re-sent messages leaves the same tables as a clean run. Given
// the run's scenario, a table takes only messages of the run's sizes and ticks (its layout is the
// scenario's, not the first message's), and gaps() names the ticks the tables miss. Used by
// handarm-logger, by handarm-run --inproc and by handarm-run replay (which feeds it the events of a log).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "handarm/node/figure_table.hpp"
#include "handarm/node/logger.hpp"
#include "handarm/node/message_checks.hpp"
#include "handarm/node/tick_window.hpp"
#include "handarm/transport/bus.hpp"
#include "handarm/transport/event_log.hpp"

namespace handarm::runtime {

// "STATE" -> "state.csv". Suffixes are capitals, digits and '_', so every file name is safe; other
// channels of the run (a stray publisher's) get no file: nullopt.
std::optional<std::string> csvFileName(const std::string& suffix);

class ChannelRecorder {
 public:
  // `prefix`: the run's channel prefix, cut from channel names. `run_id`: the run whose messages the
  // tables take ("" for any run). `lcmlog`: "" for none.
  ChannelRecorder(std::string folder, std::string prefix, std::string run_id, const std::string& lcmlog);

  // The run is this scenario's run `run_id`: its messages' sizes and ticks are known, and
  // <folder>/figure.csv (node::FigureTable) is written too.
  void followRun(const config::Scenario& scenario, const std::string& run_id);

  // Names the tables' columns (node::Logger::setLabels); followRun names them from the scenario's robot.
  void setLabels(node::TableLabels labels) { logger_.setLabels(std::move(labels)); }

  // One message of the run (its channel starts with the prefix). io::IoError if writing fails.
  void record(const transport::RawMessage& message);

  // Subscribes to every channel of `bus`'s run; the subscription must not outlive the recorder.
  [[nodiscard]] transport::Subscription attach(transport::Bus& bus);

  const node::Logger& logger() const { return logger_; }
  // The run's description (no table: run.json has it), the first one of the run; nullopt until it came.
  const std::optional<handarm::run_description_t>& description() const { return description_; }
  // Messages kept out of the tables (the .lcmlog has them): another run, the wrong channel for their
  // type or another size than the run's, non-finite numbers, a tick outside the run, one the table holds
  // already (a re-sent message) or one outside the window of the run's ticks.
  const node::RejectionCounts& filtered() const { return filtered_; }
  int64_t lastTick() const { return window_.reached(); }
  // After followRun: what the tables miss of the ticks the run sends, one line per table ("state.csv
  // misses 120 of 6001 ticks, the first 2001"); empty when none. Every tick table in lockstep, in real
  // time the plant's (the IK and the supervisor skip ticks there by design).
  std::vector<std::string> gaps() const;
  std::vector<std::string> files() const { return files_; }  // written so far, in order of creation

 private:
  std::string folder_;
  std::string prefix_;
  std::string run_id_;
  std::vector<std::string> files_;
  std::unique_ptr<transport::EventLogWriter> event_log_;
  node::Logger logger_;
  std::unique_ptr<node::FigureTable> figure_;
  std::optional<node::MessageShape> shape_;
  bool real_time_ = false;
  node::TickWindow window_{false};          // catches up once followRun bounds the ticks
  std::array<std::vector<bool>, 6> taken_;  // per tick table (by message type), the ticks it holds
  node::RejectionCounts filtered_;
  std::optional<handarm::run_description_t> description_;

  void takeDescription(const std::string& suffix, const handarm::run_description_t& description);

  // Whether a message may go into its table; take() notes a row that went in.
  template <class Message>
  bool admit(const std::string& suffix, const Message& message);
  template <class Message>
  void take(const Message& message);
};

}  // namespace handarm::runtime
