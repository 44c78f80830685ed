#include "handarm/node/message_checks.hpp"

namespace handarm::node {

std::string describe(const RejectionCounts& counts) {
  std::string text = std::to_string(counts.total()) + " rejected";
  std::string parts;
  const auto add = [&parts](int64_t count, const char* what) {
    if (count == 0) return;
    parts += (parts.empty() ? "" : ", ") + std::to_string(count) + " " + what;
  };
  add(counts.other_run, "other run");
  add(counts.wrong_size, "wrong size");
  add(counts.not_finite, "not finite");
  add(counts.past_tick, "past tick");
  add(counts.future_tick, "future tick");
  return parts.empty() ? text : text + " (" + parts + ")";
}

bool allFinite(const handarm::joint_state_t& m) {
  return allFinite(m.position) && allFinite(m.velocity) && allFinite(m.effort);
}

bool allFinite(const handarm::joint_command_t& m) { return allFinite(m.position) && allFinite(m.velocity); }

bool allFinite(const handarm::force_t& m) {
  for (const handarm::force_sensor_t& sensor : m.sensors) {
    if (!allFinite(sensor.force_sensor) || !allFinite(sensor.torque_sensor) || !allFinite(sensor.force_base) ||
        !allFinite(sensor.torque_base)) {
      return false;
    }
  }
  return true;
}

bool allFinite(const handarm::setpoint_t& m) { return allFinite(m.x_d) && allFinite(m.xdot_d) && allFinite(m.f_d); }

bool allFinite(const handarm::gains_t& m) {
  return std::isfinite(m.alpha1) && std::isfinite(m.alpha2) && std::isfinite(m.alpha3);
}

bool allFinite(const handarm::ik_status_t& m) { return std::isfinite(m.tracking_error) && std::isfinite(m.solver_us); }

bool allFinite(const handarm::process_status_t& m) { return std::isfinite(m.cpu_usage); }

}  // namespace handarm::node
