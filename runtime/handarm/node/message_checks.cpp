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

MessageShape messageShape(const config::Scenario& scenario) {
  MessageShape shape;
  shape.joints = scenario.model->nq();
  shape.task_dimension = scenario.task.dimension();
  shape.force_dimension = scenario.force.enabled ? 3 : 0;
  for (const sim::SensorConfig& sensor : scenario.plant.sensors) shape.sensors.push_back(sensor.link);
  shape.last_tick = scenario.ticks();
  return shape;
}

bool fitsShape(const MessageShape& shape, const handarm::joint_state_t& m) {
  const auto n = static_cast<size_t>(shape.joints);
  return m.num_joints == shape.joints && m.position.size() == n && m.velocity.size() == n && m.effort.size() == n;
}

bool fitsShape(const MessageShape& shape, const handarm::joint_command_t& m) {
  const auto n = static_cast<size_t>(shape.joints);
  return m.num_joints == shape.joints && m.position.size() == n && m.velocity.size() == n;
}

bool fitsShape(const MessageShape& shape, const handarm::force_t& m) {
  if (m.num_sensors != static_cast<int32_t>(shape.sensors.size()) || m.sensors.size() != shape.sensors.size())
    return false;
  for (size_t s = 0; s < shape.sensors.size(); ++s) {
    if (m.sensors[s].name != shape.sensors[s]) return false;
  }
  return true;
}

bool fitsShape(const MessageShape& shape, const handarm::setpoint_t& m) {
  const auto dim = static_cast<size_t>(shape.task_dimension);
  return m.task_dim == shape.task_dimension && m.x_d.size() == dim && m.xdot_d.size() == dim &&
         m.force_dim == shape.force_dimension && m.f_d.size() == static_cast<size_t>(shape.force_dimension);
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
