#include "handarm/transport/messages.hpp"

#include <initializer_list>
#include <utility>

namespace handarm::transport {

namespace {

std::string firstMismatch(const char* size_name, int32_t size,
                          std::initializer_list<std::pair<const char*, size_t>> arrays) {
  if (size < 0) return std::string(size_name) + " " + std::to_string(size) + " is negative";
  for (const auto& [array_name, length] : arrays) {
    if (length != static_cast<size_t>(size)) {
      return std::string(size_name) + " " + std::to_string(size) + " but " + array_name + " holds " +
             std::to_string(length);
    }
  }
  return {};
}

}  // namespace

std::string sizeMismatch(const handarm::joint_state_t& m) {
  return firstMismatch("num_joints", m.num_joints,
                       {{"position", m.position.size()}, {"velocity", m.velocity.size()}, {"effort", m.effort.size()}});
}

std::string sizeMismatch(const handarm::joint_command_t& m) {
  return firstMismatch("num_joints", m.num_joints, {{"position", m.position.size()}, {"velocity", m.velocity.size()}});
}

std::string sizeMismatch(const handarm::force_t& m) {
  return firstMismatch("num_sensors", m.num_sensors, {{"sensors", m.sensors.size()}});
}

std::string sizeMismatch(const handarm::setpoint_t& m) {
  const std::string task = firstMismatch("task_dim", m.task_dim, {{"x_d", m.x_d.size()}, {"xdot_d", m.xdot_d.size()}});
  return task.empty() ? firstMismatch("force_dim", m.force_dim, {{"f_d", m.f_d.size()}}) : task;
}

}  // namespace handarm::transport
