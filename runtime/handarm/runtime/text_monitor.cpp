#include "handarm/runtime/text_monitor.hpp"

#include <cstdio>
#include <type_traits>

#include "handarm/transport/message_authentication.hpp"
#include "handarm/transport/messages.hpp"

namespace handarm::runtime {
namespace {

std::string formatted(const char* format, double value) {
  char text[64];
  std::snprintf(text, sizeof text, format, value);
  return text;
}

}  // namespace

TextMonitor::TextMonitor(std::string prefix, bool verified, int64_t start_utime)
    : prefix_(std::move(prefix)), verified_(verified), last_rate_utime_(start_utime) {}

void TextMonitor::take(const std::string& channel, const void* data, int size) {
  if (channel.compare(0, prefix_.size(), prefix_) != 0) return;
  Channel& counts = channels_[channel];
  ++counts.messages;
  const auto read = [&](const auto& message) {
    using Message = std::decay_t<decltype(message)>;
    const std::string suffix = transport::ChannelOf<Message>::suffix;
    counts.last_tick = message.tick;
    if (channel.size() <= suffix.size() ||
        channel.compare(channel.size() - suffix.size(), suffix.size(), suffix) != 0) {
      return;  // not on its type's channel: no run's
    }
    counts.run_prefix = channel.substr(0, channel.size() - suffix.size());
    counts.suffix = suffix;
    const bool new_run_ticks = std::is_same_v<Message, handarm::joint_state_t> && counts.run_prefix != run_.prefix;
    if (run_.prefix.empty() || new_run_ticks) {
      run_ = RunView();
      run_.prefix = counts.run_prefix;
    }
    if (counts.run_prefix != run_.prefix) return;
    run_.run_id = message.run_id;
    if constexpr (std::is_same_v<Message, handarm::joint_state_t>) {
      run_.tick = message.tick;
      run_.time_s = static_cast<double>(message.utime) * 1e-6;
    } else if constexpr (std::is_same_v<Message, handarm::ik_status_t>) {
      run_.tracking_error_m = message.tracking_error;
      run_.ik_status = message.status;
    } else if constexpr (std::is_same_v<Message, handarm::gains_t>) {
      run_.behaviour = message.behaviour;
      run_.alpha[0] = message.alpha1;
      run_.alpha[1] = message.alpha2;
      run_.alpha[2] = message.alpha3;
    } else if constexpr (std::is_same_v<Message, handarm::process_status_t>) {
      run_.process_states[message.name] =
          message.state == "exited" ? "exited " + std::to_string(message.exit_code) : message.state;
    } else if constexpr (std::is_same_v<Message, handarm::run_control_t>) {
      if (message.command == handarm::run_control_t::START) run_.control = "started";
      if (message.command == handarm::run_control_t::STOP) run_.control = "stopped: " + message.reason;
    } else if constexpr (std::is_same_v<Message, handarm::run_description_t>) {
      run_.scenario = message.scenario;
      run_.last_tick = message.last_tick;
    }
  };
  // Signed by a key this monitor does not have: LCM's own decoders skip the trailer just so.
  if (!transport::decodeRunMessage(data, size, read) && size > transport::kTrailerBytes) {
    transport::decodeRunMessage(data, size - transport::kTrailerBytes, read);
  }
}

void TextMonitor::updateRates(int64_t now_utime) {
  const double seconds = static_cast<double>(now_utime - last_rate_utime_) * 1e-6;
  for (auto& [name, counts] : channels_) {
    counts.rate = seconds > 0.0 ? static_cast<double>(counts.messages - counts.messages_at_last_rate) / seconds : 0.0;
    counts.messages_at_last_rate = counts.messages;
  }
  last_rate_utime_ = now_utime;
}

std::string TextMonitor::shortName(const std::string& channel, const Channel& counts) const {
  return !counts.suffix.empty() && counts.run_prefix == run_.prefix ? counts.suffix : channel;
}

std::string TextMonitor::runLine() const {
  if (run_.prefix.empty()) return "waiting for a run's messages";
  std::string text = "run " + run_.run_id;
  if (!run_.scenario.empty()) text += " (" + run_.scenario + ")";
  text += "  t " + formatted("%.3f", run_.time_s) + " s  tick " + std::to_string(run_.tick);
  if (run_.last_tick >= 0) text += " of " + std::to_string(run_.last_tick);
  if (run_.tracking_error_m >= 0.0) text += "  error " + formatted("%.3f", run_.tracking_error_m * 1e3) + " mm";
  if (!run_.ik_status.empty()) text += "  phase " + run_.ik_status;
  if (!run_.behaviour.empty()) {
    text += "  " + run_.behaviour + " α " + formatted("%.2f", run_.alpha[0]) + " " + formatted("%.2f", run_.alpha[1]) +
            " " + formatted("%.2f", run_.alpha[2]);
  }
  if (!run_.control.empty()) text += "  " + run_.control;
  return text;
}

std::vector<std::string> TextMonitor::screen(int64_t now_utime) {
  updateRates(now_utime);
  std::vector<std::string> lines = {runLine()};
  std::string processes;
  for (const auto& [name, state] : run_.process_states)
    processes += (processes.empty() ? "" : ", ") + name + " " + state;
  lines.push_back("processes: " + (processes.empty() ? std::string("no heartbeat yet") : processes) +
                  (verified_ ? "  (verified with the run's key; refused: " + rejections_ + ")"
                             : std::string("  (unverified: give --key-file to check the messages' MAC)")));
  char row[160];
  std::snprintf(row, sizeof row, "%-28s %10s %10s %10s", "channel", "rate/s", "messages", "last tick");
  lines.emplace_back(row);
  for (const auto& [name, counts] : channels_) {
    std::snprintf(row, sizeof row, "%-28s %10.1f %10lld %10lld", shortName(name, counts).c_str(), counts.rate,
                  static_cast<long long>(counts.messages), static_cast<long long>(counts.last_tick));
    lines.emplace_back(row);
  }
  return lines;
}

std::string TextMonitor::line(int64_t now_utime) {
  updateRates(now_utime);
  std::string text = runLine();
  for (const auto& [name, counts] : channels_) {
    text += "  " + shortName(name, counts) + " " + formatted("%.0f", counts.rate) + "/s";
  }
  if (verified_) text += "  refused: " + rejections_;
  return text;
}

}  // namespace handarm::runtime
