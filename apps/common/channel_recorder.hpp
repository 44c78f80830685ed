// The logger's wiring: every message of a run -> node::Logger -> one CSV file per channel
// (<folder>/<suffix in lower case>.csv, e.g. state.csv), each row written as it arrives, and
// optionally every message to an .lcmlog and the figure-shaped table of the run (figure.csv). The
// tables take each tick's message once, so that a run with stray, hostile or re-sent messages leaves
// the same tables as a clean run. Used by handarm-logger, by handarm-run --inproc and by
// handarm-run replay (which feeds it the events of a log).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "handarm/node/figure_table.hpp"
#include "handarm/node/logger.hpp"
#include "handarm/node/message_checks.hpp"
#include "handarm/transport/bus.hpp"
#include "handarm/transport/event_log.hpp"

namespace handarm::apps {

// "STATE" -> "state.csv". Suffixes are capitals, digits and '_', so every file name is safe; other
// channels of the run (a stray publisher's) get no file: nullopt.
std::optional<std::string> csvFileName(const std::string& suffix);

class ChannelRecorder {
 public:
  // `prefix`: the run's channel prefix, cut from channel names. `run_id`: the run whose messages the
  // tables take ("" for any run). `lcmlog`: "" for none.
  ChannelRecorder(std::string folder, std::string prefix, std::string run_id, const std::string& lcmlog);

  // Also writes <folder>/figure.csv (node::FigureTable) for this scenario's run `run_id`; `model`
  // must outlive the recorder.
  void addFigureTable(const config::Scenario& scenario, const model::Model& model, const std::string& run_id);

  // One message of the run (its channel starts with the prefix). io::IoError if writing fails.
  void record(const transport::RawMessage& message);

  // Subscribes to every channel of `bus`'s run; the subscription must not outlive the recorder.
  [[nodiscard]] transport::Subscription attach(transport::Bus& bus);

  const node::Logger& logger() const { return logger_; }
  // Messages kept out of the tables (the .lcmlog has them): another run, the wrong channel for their
  // type, non-finite numbers, a tick the table holds already (a re-sent message) or too far ahead of
  // the newest.
  const node::RejectionCounts& filtered() const { return filtered_; }
  int64_t lastTick() const { return last_tick_; }
  std::vector<std::string> files() const { return files_; }  // written so far, in order of creation

 private:
  std::string folder_;
  std::string prefix_;
  std::string run_id_;
  std::vector<std::string> files_;
  std::unique_ptr<transport::EventLogWriter> event_log_;
  node::Logger logger_;
  std::unique_ptr<node::FigureTable> figure_;
  int64_t last_tick_ = -1;
  std::map<std::string, std::vector<bool>> taken_;  // per tick table, the ticks it holds
  node::RejectionCounts filtered_;

  // Whether a message may go into its table; take() notes a row that went in.
  template <class Message>
  bool admit(const std::string& suffix, const Message& message);
  template <class Message>
  void take(const std::string& suffix, const Message& message);
};

}  // namespace handarm::apps
