#include "handarm/runtime/replay.hpp"

#include <filesystem>
#include <iostream>
#include <memory>
#include <stdexcept>

#include "handarm/launch/exit_codes.hpp"
#include "handarm/node/run_description.hpp"
#include "handarm/runtime/channel_recorder.hpp"
#include "handarm/runtime/run_record.hpp"
#include "handarm/transport/event_log.hpp"
#include "handarm/transport/messages.hpp"

namespace handarm::runtime {
namespace {

namespace fs = std::filesystem;

// The prefix of a run's channel: the channel without the suffix of a message type; "" if none fits.
std::string prefixOfChannel(const std::string& channel) {
  for (const std::string& suffix : transport::channelSuffixes(transport::RunMessages{})) {
    if (channel.size() > suffix.size() && channel.compare(channel.size() - suffix.size(), suffix.size(), suffix) == 0) {
      return channel.substr(0, channel.size() - suffix.size());
    }
  }
  return "";
}

struct LoggedRun {
  std::string prefix;  // "" if the log holds no handarm run
  std::optional<handarm::run_description_t> description;
  int64_t events = 0;
};

// The log's run (the given prefix, else the first message's) and its description, read ahead of the
// tables: the supervisor sends it at the run's first state, after the state itself.
LoggedRun findRun(const std::string& log, const std::string& prefix) {
  LoggedRun run{prefix, std::nullopt, 0};
  transport::EventLogReader reader(log);
  while (reader.next([&](const transport::RawMessage& raw) {
    ++run.events;
    if (run.prefix.empty()) run.prefix = prefixOfChannel(raw.channel);
    if (run.description || run.prefix.empty() ||
        raw.channel != run.prefix + transport::ChannelOf<handarm::run_description_t>::suffix)
      return;
    handarm::run_description_t description;
    if (transport::decodeExactly(description, raw.data, raw.size)) run.description = description;
  })) {
  }
  return run;
}

std::string joined(const std::vector<std::string>& names) {
  std::string text;
  for (const std::string& name : names) text += (text.empty() ? "" : ", ") + name;
  return text;
}

// The tables' labels: the log's description, else the config's robot; a log that has neither is refused.
node::TableLabels labelsOf(const std::string& log, const LoggedRun& run, const std::optional<RunPlan>& replayed) {
  if (!run.description) {
    if (!replayed) {
      throw std::invalid_argument(log +
                                  ": no run description in the log (a log of an older handarm): give the run's "
                                  "config with --config to name its joints");
    }
    return node::TableLabels::of(*replayed->scenario.model, replayed->scenario.controller.period);
  }
  if (replayed) {
    std::vector<std::string> joints;
    for (int j = 0; j < replayed->scenario.model->nq(); ++j) joints.push_back(replayed->scenario.model->jointName(j));
    if (joints != run.description->joint_names) {
      throw std::invalid_argument(log + ": the log's run has the joints " + joined(run.description->joint_names) +
                                  ", the robot of --config " + joined(joints));
    }
  }
  return node::tableLabels(*run.description);
}

}  // namespace

void replayLog(const std::string& log, const std::string& output_option, std::string prefix,
               const std::optional<RunPlan>& replayed) {
  RunTimes times;
  times.start_wall_s = wallTimeNow();
  const LoggedRun run = findRun(log, prefix);
  if (run.prefix.empty())
    throw std::invalid_argument(log + ": no message of a handarm run in " + std::to_string(run.events) + " events");
  const node::TableLabels labels = labelsOf(log, run, replayed);
  const std::string output = output_option.empty() ? (fs::path(log).parent_path() / "replay").string() : output_option;
  std::error_code error;
  fs::create_directories(output, error);
  if (error) throw std::invalid_argument("--output '" + output + "': " + error.message());
  ChannelRecorder recorder(output, run.prefix, "", "");
  recorder.setLabels(labels);
  bool following = false;
  int64_t events = 0, skipped = 0;
  transport::EventLogReader reader(log);
  while (reader.next([&](const transport::RawMessage& raw) {
    ++events;
    if (raw.channel.compare(0, run.prefix.size(), run.prefix) != 0) {
      ++skipped;  // another run's channel in the same log
      return;
    }
    if (replayed && !following) {
      // The figure table filters by run id: the log's first message of the run names it.
      transport::decodeRunMessage(raw.data, raw.size, [&](const auto& message) {
        recorder.followRun(replayed->scenario, message.run_id);
        following = true;
      });
    }
    recorder.record(raw);
  })) {
  }
  times.end_wall_s = wallTimeNow();
  writeReplayRecord(output, log, run.description, replayed, recorder.files(), times);
  std::cout << "handarm-run replay: " << events << " events, " << recorder.logger().rowsWritten() << " rows written to "
            << output << " (prefix " << run.prefix << "), " << recorder.logger().rejectedCount() << " rejected, "
            << skipped << " of other channels\n";
  for (const std::string& file : recorder.files()) std::cout << "  " << file << '\n';
}

}  // namespace handarm::runtime
