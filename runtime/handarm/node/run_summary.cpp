#include "handarm/node/run_summary.hpp"

#include <algorithm>
#include <cmath>

#include "handarm/node/message_checks.hpp"

namespace handarm::node {

RunSummary::RunSummary(std::string run_id, MessageShape shape, std::string force_sensor)
    : run_id_(std::move(run_id)),
      shape_(std::move(shape)),
      last_tick_(shape_.last_tick),
      force_sensor_(std::move(force_sensor)),
      status_seen_(static_cast<size_t>(std::max<int64_t>(last_tick_ + 1, 0)), false) {
  latencies_us_.reserve(static_cast<size_t>(std::max<int64_t>(last_tick_ + 1, 0)));
}

template <class Message>
bool RunSummary::admit(const Message& message) {
  if (message.run_id != run_id_ || !fitsShape(shape_, message) || !allFinite(message) || message.tick < 0 ||
      message.tick > lastTickOf<Message>(shape_) || window_.check(message.tick) != TickWindow::Verdict::kInside) {
    return false;
  }
  window_.take(message.tick);
  return true;
}

void RunSummary::onIkStatus(const handarm::ik_status_t& status) {
  if (!admit(status)) return;
  const auto tick = static_cast<size_t>(status.tick);
  if (status_seen_[tick]) return;  // a repeat
  status_seen_[tick] = true;
  last_tick_seen_ = std::max(last_tick_seen_, static_cast<int64_t>(status.tick));
  ++ticks_;
  max_error_ = std::max(max_error_, status.tracking_error);
  sum_squared_error_ += status.tracking_error * status.tracking_error;
  ik_dropped_ = status.dropped_messages;
}

double RunSummary::rmsTrackingError() const {
  return ticks_ == 0 ? 0.0 : std::sqrt(sum_squared_error_ / static_cast<double>(ticks_));
}

void RunSummary::onGains(const handarm::gains_t& gains) {
  // Another run's, a repeat, or a stray publisher's tick would fake a switch.
  if (gains.tick <= last_gains_tick_ || !admit(gains)) return;
  last_gains_tick_ = gains.tick;
  const std::string phase = gains.alpha1 >= 0.5 ? "hand" : "arm";
  if (phase_ && *phase_ != phase) switches_.push_back({static_cast<double>(gains.utime) / 1e6, phase});
  phase_ = phase;
}

void RunSummary::onSetpoint(const handarm::setpoint_t& setpoint) {
  if (admit(setpoint) && setpoint.tick == last_tick_ && setpoint.force_dim == 3) final_desired_force_ = setpoint.f_d;
}

void RunSummary::onForce(const handarm::force_t& force) {
  if (!admit(force) || force.tick != last_tick_ || force_sensor_.empty()) return;
  for (const handarm::force_sensor_t& sensor : force.sensors) {
    if (sensor.name == force_sensor_) final_force_ = std::vector<double>(sensor.force_base, sensor.force_base + 3);
  }
}

std::optional<double> RunSummary::finalForceError() const {
  if (!final_desired_force_ || !final_force_) return std::nullopt;
  double squared = 0.0;
  for (size_t i = 0; i < 3; ++i) {
    const double difference = (*final_desired_force_)[i] - (*final_force_)[i];
    squared += difference * difference;
  }
  return std::sqrt(squared);
}

void RunSummary::onStateReceived(const handarm::joint_state_t& state, double wall_seconds) {
  if (state.tick <= latest_state_tick_ || !admit(state)) return;  // a repeat, or none of ours
  if (!latest_state_answered_) ++unanswered_;
  latest_state_tick_ = state.tick;
  latest_state_time_ = wall_seconds;
  // The last tick's state needs no answer to step the plant.
  latest_state_answered_ = state.tick == last_tick_;
}

void RunSummary::onCommandReceived(const handarm::joint_command_t& command, double wall_seconds) {
  if (command.tick != latest_state_tick_ || latest_state_answered_ || !admit(command)) return;
  latest_state_answered_ = true;
  if (latencies_us_.size() < latencies_us_.capacity())
    latencies_us_.push_back((wall_seconds - latest_state_time_) * 1e6);
}

RunSummary::LoopLatency RunSummary::loopLatency() const {
  LoopLatency latency;
  latency.samples = static_cast<int64_t>(latencies_us_.size());
  latency.unanswered = unanswered_ + (latest_state_answered_ ? 0 : 1);
  if (latencies_us_.empty()) return latency;
  std::vector<double> sorted = latencies_us_;
  std::sort(sorted.begin(), sorted.end());
  const auto at = [&](double fraction) {
    return sorted[std::min(sorted.size() - 1, static_cast<size_t>(fraction * static_cast<double>(sorted.size())))];
  };
  latency.p50_us = at(0.5);
  latency.p99_us = at(0.99);
  latency.max_us = sorted.back();
  return latency;
}

}  // namespace handarm::node
