#include "handarm/node/run_summary.hpp"

#include <algorithm>
#include <cmath>

namespace handarm::node {

RunSummary::RunSummary(std::string run_id, int64_t last_tick, std::string force_sensor)
    : run_id_(std::move(run_id)), last_tick_(last_tick), force_sensor_(std::move(force_sensor)) {}

void RunSummary::onIkStatus(const handarm::ik_status_t& status) {
  if (status.run_id != run_id_ || status.tick <= last_tick_seen_) return;  // another run, or a repeat
  last_tick_seen_ = status.tick;
  ++ticks_;
  max_error_ = std::max(max_error_, status.tracking_error);
  sum_squared_error_ += status.tracking_error * status.tracking_error;
  ik_dropped_ = status.dropped_messages;
}

double RunSummary::rmsTrackingError() const {
  return ticks_ == 0 ? 0.0 : std::sqrt(sum_squared_error_ / static_cast<double>(ticks_));
}

void RunSummary::onGains(const handarm::gains_t& gains) {
  if (gains.run_id != run_id_) return;
  const std::string phase = gains.alpha1 >= 0.5 ? "hand" : "arm";
  if (phase_ && *phase_ != phase) switches_.push_back({static_cast<double>(gains.utime) / 1e6, phase});
  phase_ = phase;
}

void RunSummary::onSetpoint(const handarm::setpoint_t& setpoint) {
  if (setpoint.run_id == run_id_ && setpoint.tick == last_tick_ && setpoint.force_dim == 3) {
    final_desired_force_ = setpoint.f_d;
  }
}

void RunSummary::onForce(const handarm::force_t& force) {
  if (force.run_id != run_id_ || force.tick != last_tick_ || force_sensor_.empty()) return;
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

}  // namespace handarm::node
