#include "common/channel_recorder.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <optional>
#include <type_traits>

#include "handarm/io/csv.hpp"

namespace handarm::apps {
namespace {

// How far a message's tick may run ahead of the newest tick taken: the set-points run two ticks ahead
// of the state, and in real time the IK may skip a few.
constexpr int64_t kFutureTicks = 16;

// Every tick's message once: all types but the heartbeats and the run control.
template <class Message>
constexpr bool isTickTable() {
  return !std::is_same_v<Message, handarm::process_status_t> && !std::is_same_v<Message, handarm::run_control_t>;
}

template <class Message>
void feedFigure(node::FigureTable& figure, const Message& message) {
  if constexpr (std::is_same_v<Message, handarm::joint_state_t>) figure.onState(message);
  if constexpr (std::is_same_v<Message, handarm::setpoint_t>) figure.onSetpoint(message);
  if constexpr (std::is_same_v<Message, handarm::gains_t>) figure.onGains(message);
  if constexpr (std::is_same_v<Message, handarm::force_t>) figure.onForce(message);
}

}  // namespace

std::optional<std::string> csvFileName(const std::string& suffix) {
  const bool safe = !suffix.empty() && std::all_of(suffix.begin(), suffix.end(), [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
  });
  if (!safe) return std::nullopt;
  std::string name = suffix;
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
  return name + ".csv";
}

ChannelRecorder::ChannelRecorder(std::string folder, std::string prefix, std::string run_id, const std::string& lcmlog)
    : folder_(std::move(folder)),
      prefix_(std::move(prefix)),
      run_id_(std::move(run_id)),
      event_log_(lcmlog.empty() ? nullptr : std::make_unique<transport::EventLogWriter>(lcmlog)),
      logger_([this](const std::string& suffix) {
        const std::string path = (std::filesystem::path(folder_) / *csvFileName(suffix)).string();
        files_.push_back(path);
        return std::make_unique<io::FileLineSink>(path);
      }) {}

void ChannelRecorder::addFigureTable(const config::Scenario& scenario, const model::Model& model,
                                     const std::string& run_id) {
  const std::string path = (std::filesystem::path(folder_) / "figure.csv").string();
  figure_ = std::make_unique<node::FigureTable>(scenario, model, run_id, std::make_unique<io::FileLineSink>(path));
  files_.push_back(path);
}

template <class Message>
bool ChannelRecorder::admit(const std::string& suffix, const Message& message) {
  if (!run_id_.empty() && message.run_id != run_id_) {
    ++filtered_.other_run;
    return false;
  }
  if (suffix != transport::ChannelOf<Message>::suffix) {
    ++filtered_.wrong_size;  // a message on another type's channel: its table has other columns
    return false;
  }
  if (!node::allFinite(message)) {
    ++filtered_.not_finite;
    return false;
  }
  if (!isTickTable<Message>()) return true;
  if (message.tick < 0 || message.tick > last_tick_ + kFutureTicks) {
    ++filtered_.future_tick;
    return false;
  }
  const std::vector<bool>& taken = taken_[suffix];
  if (static_cast<size_t>(message.tick) < taken.size() && taken[static_cast<size_t>(message.tick)]) {
    ++filtered_.past_tick;
    return false;
  }
  return true;
}

template <class Message>
void ChannelRecorder::take(const std::string& suffix, const Message& message) {
  if (!isTickTable<Message>()) return;
  std::vector<bool>& taken = taken_[suffix];
  const auto tick = static_cast<size_t>(message.tick);
  if (tick >= taken.size()) taken.resize(std::max(2 * taken.size(), tick + 1), false);
  taken[tick] = true;
  last_tick_ = std::max(last_tick_, static_cast<int64_t>(message.tick));
}

void ChannelRecorder::record(const transport::RawMessage& raw) {
  if (event_log_) event_log_->write(raw);
  const std::string suffix = raw.channel.compare(0, prefix_.size(), prefix_) == 0 ? raw.channel.substr(prefix_.size()) : "";
  if (!csvFileName(suffix)) {
    logger_.recordUndecodable(raw.channel, raw.size);
  } else if (!transport::decodeRunMessage(raw.data, raw.size, [&](const auto& message) {
               if (!admit(suffix, message)) return;
               if (!logger_.record(suffix, message)) return;  // it did not fit its table
               take(suffix, message);
               if (figure_) feedFigure(*figure_, message);
             })) {
    logger_.recordUndecodable(suffix, raw.size);
  }
}

transport::Subscription ChannelRecorder::attach(transport::Bus& bus) {
  return bus.subscribeRun([this](const transport::RawMessage& raw) { record(raw); }, transport::kUnboundedQueue);
}

}  // namespace handarm::apps
