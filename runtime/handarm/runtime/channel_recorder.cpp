#include "handarm/runtime/channel_recorder.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <optional>
#include <type_traits>

#include "handarm/io/csv.hpp"

namespace handarm::runtime {
namespace {

// Every tick's message once: all types but the heartbeats, the run control and the MAC rejections.
template <class Message>
constexpr bool isTickTable() {
  return !std::is_same_v<Message, handarm::process_status_t> && !std::is_same_v<Message, handarm::run_control_t> &&
         !std::is_same_v<Message, handarm::mac_rejections_t>;
}

// The tick tables' rows in ChannelRecorder::taken_, by message type.
template <class Message>
constexpr size_t tickTableIndex() {
  if constexpr (std::is_same_v<Message, handarm::joint_state_t>) {
    return 0;
  } else if constexpr (std::is_same_v<Message, handarm::force_t>) {
    return 1;
  } else if constexpr (std::is_same_v<Message, handarm::setpoint_t>) {
    return 2;
  } else if constexpr (std::is_same_v<Message, handarm::joint_command_t>) {
    return 3;
  } else if constexpr (std::is_same_v<Message, handarm::ik_status_t>) {
    return 4;
  } else {
    static_assert(std::is_same_v<Message, handarm::gains_t>, "not a tick table");
    return 5;
  }
}

// Suffixes are capitals, digits and '_': every one makes a safe file name.
bool tableSuffix(const std::string& suffix) {
  return !suffix.empty() && std::all_of(suffix.begin(), suffix.end(), [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
  });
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
  if (!tableSuffix(suffix)) return std::nullopt;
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

void ChannelRecorder::followRun(const config::Scenario& scenario, const std::string& run_id) {
  shape_ = node::messageShape(scenario);
  window_ = node::TickWindow();
  real_time_ = scenario.run.clock == config::ClockMode::kRealTime;
  logger_.setLabels(node::TableLabels::of(*scenario.model, scenario.controller.period));
  const std::string path = (std::filesystem::path(folder_) / "figure.csv").string();
  figure_ = std::make_unique<node::FigureTable>(scenario, run_id, std::make_unique<io::FileLineSink>(path));
  files_.push_back(path);
}

template <class Message>
bool ChannelRecorder::admit(const std::string& suffix, const Message& message) {
  if (!run_id_.empty() && message.run_id != run_id_) {
    ++filtered_.other_run;
    return false;
  }
  // A message on another type's channel (its table has other columns), or of another size than the run's.
  if (suffix != transport::ChannelOf<Message>::suffix || (shape_ && !node::fitsShape(*shape_, message))) {
    ++filtered_.wrong_size;
    return false;
  }
  if (!node::allFinite(message)) {
    ++filtered_.not_finite;
    return false;
  }
  if constexpr (isTickTable<Message>()) {
    if (message.tick < 0 || (shape_ && message.tick > node::lastTickOf<Message>(*shape_))) {
      ++(message.tick < 0 ? filtered_.past_tick : filtered_.future_tick);
      return false;
    }
    const int64_t catch_ups = window_.catchUps();
    const node::TickWindow::Verdict verdict = window_.check(message.tick);
    // The window moved on to the run: the figure's rows before it can no longer complete.
    if (figure_ && window_.catchUps() != catch_ups) figure_->moveOn(window_.reached());
    if (verdict != node::TickWindow::Verdict::kInside) {
      ++(verdict == node::TickWindow::Verdict::kBehind ? filtered_.past_tick : filtered_.future_tick);
      return false;
    }
    const std::vector<bool>& taken = taken_[tickTableIndex<Message>()];
    if (static_cast<size_t>(message.tick) < taken.size() && taken[static_cast<size_t>(message.tick)]) {
      ++filtered_.past_tick;
      return false;
    }
  }
  return true;
}

template <class Message>
void ChannelRecorder::take(const Message& message) {
  if constexpr (isTickTable<Message>()) {
    std::vector<bool>& taken = taken_[tickTableIndex<Message>()];
    const auto tick = static_cast<size_t>(message.tick);
    if (tick >= taken.size()) taken.resize(std::max(2 * taken.size(), tick + 1), false);
    taken[tick] = true;
    window_.take(message.tick);
  }
}

void ChannelRecorder::takeDescription(const std::string& suffix, const handarm::run_description_t& description) {
  if (!run_id_.empty() && description.run_id != run_id_) {
    ++filtered_.other_run;
  } else if (suffix != transport::ChannelOf<handarm::run_description_t>::suffix) {
    ++filtered_.wrong_size;
  } else if (!description_) {
    description_ = description;
  }
}

std::vector<std::string> ChannelRecorder::gaps() const {
  std::vector<std::string> gaps;
  if (!shape_) return gaps;
  const auto check = [&](const std::string& suffix, const std::vector<bool>& rows, int64_t last_tick) {
    int64_t missing = 0, first = -1;
    for (int64_t tick = 0; tick <= last_tick; ++tick) {
      const bool taken = static_cast<size_t>(tick) < rows.size() && rows[static_cast<size_t>(tick)];
      if (taken) continue;
      if (missing++ == 0) first = tick;
    }
    if (missing > 0) {
      gaps.push_back(*csvFileName(suffix) + " misses " + std::to_string(missing) + " of " +
                     std::to_string(last_tick + 1) + " ticks, the first " + std::to_string(first));
    }
  };
  const auto check_type = [&](auto message) {
    using Message = decltype(message);
    check(transport::ChannelOf<Message>::suffix, taken_[tickTableIndex<Message>()], node::lastTickOf<Message>(*shape_));
  };
  check_type(handarm::joint_state_t{});
  check_type(handarm::force_t{});
  if (real_time_) return gaps;
  check_type(handarm::setpoint_t{});
  check_type(handarm::joint_command_t{});
  check_type(handarm::ik_status_t{});
  check_type(handarm::gains_t{});
  const int64_t figure_rows = shape_->last_tick + 1;
  if (figure_ && figure_->rowsWritten() < figure_rows) {
    gaps.push_back("figure.csv misses " + std::to_string(figure_rows - figure_->rowsWritten()) + " of " +
                   std::to_string(figure_rows) + " rows");
  }
  return gaps;
}

void ChannelRecorder::record(const transport::RawMessage& raw) {
  if (event_log_) event_log_->write(raw);
  const std::string suffix =
      raw.channel.compare(0, prefix_.size(), prefix_) == 0 ? raw.channel.substr(prefix_.size()) : "";
  if (!tableSuffix(suffix)) {
    logger_.recordUndecodable(raw.channel, raw.size);
  } else if (!transport::decodeRunMessage(raw.data, raw.size, [&](const auto& message) {
               using Message = std::decay_t<decltype(message)>;
               if constexpr (std::is_same_v<Message, handarm::run_description_t>) {
                 takeDescription(suffix, message);
               } else if (admit(suffix, message) && logger_.record(suffix, message)) {  // else it did not fit
                 take(message);
                 if (figure_) feedFigure(*figure_, message);
               }
             })) {
    logger_.recordUndecodable(suffix, raw.size);
  }
}

transport::Subscription ChannelRecorder::attach(transport::Bus& bus) {
  return bus.subscribeRun([this](const transport::RawMessage& raw) { record(raw); }, transport::kUnboundedQueue);
}

}  // namespace handarm::runtime
