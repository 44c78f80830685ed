#include "handarm/runtime/replay.hpp"

#include <filesystem>
#include <iostream>
#include <memory>
#include <stdexcept>

#include "handarm/runtime/channel_recorder.hpp"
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

}  // namespace

void replayLog(const std::string& log, const std::string& output_option, std::string prefix,
               const std::optional<RunPlan>& replayed) {
  transport::EventLogReader reader(log);
  const std::string output = output_option.empty() ? (fs::path(log).parent_path() / "replay").string() : output_option;
  std::error_code error;
  fs::create_directories(output, error);
  if (error) throw std::invalid_argument("--output '" + output + "': " + error.message());
  std::unique_ptr<ChannelRecorder> recorder;
  int64_t events = 0, skipped = 0;
  while (reader.next([&](const transport::RawMessage& raw) {
    ++events;
    if (!recorder) {
      if (prefix.empty()) prefix = prefixOfChannel(raw.channel);
      if (prefix.empty()) {
        ++skipped;
        return;
      }
      recorder = std::make_unique<ChannelRecorder>(output, prefix, "", "");
      if (replayed) {
        // The figure table filters by run id: the log's first message of the run names it.
        transport::decodeRunMessage(
            raw.data, raw.size, [&](const auto& message) { recorder->followRun(replayed->scenario, message.run_id); });
      }
    }
    if (raw.channel.compare(0, prefix.size(), prefix) != 0) {
      ++skipped;  // another run's channel in the same log
      return;
    }
    recorder->record(raw);
  })) {
  }
  if (!recorder)
    throw std::invalid_argument(log + ": no message of a handarm run in " + std::to_string(events) + " events");
  std::cout << "handarm-run replay: " << events << " events, " << recorder->logger().rowsWritten()
            << " rows written to " << output << " (prefix " << prefix << "), " << recorder->logger().rejectedCount()
            << " rejected, " << skipped << " of other channels\n";
  for (const std::string& file : recorder->files()) std::cout << "  " << file << '\n';
}

}  // namespace handarm::runtime
