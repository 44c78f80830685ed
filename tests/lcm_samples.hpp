// One filled-in sample of every run message type, every field set and every array non-empty, for the
// round-trip and CSV tests; and their encoded bytes, to compare messages whole.
#pragma once

#include <cstdint>
#include <vector>

#include "handarm/transport/messages.hpp"

namespace handarm::test {

inline handarm::joint_state_t sampleJointState(int64_t tick) {
  handarm::joint_state_t m;
  m.utime = 1000 * tick;
  m.run_id = "run-a";
  m.tick = tick;
  m.num_joints = 3;
  m.position = {0.1, -0.2, 1.0 / 3.0};
  m.velocity = {1e-300, -0.0, 2.5};
  m.effort = {3.0, 4.0, -5.25};
  return m;
}

// The command that holds the joints where `state` measured them: what a stand-in IK answers.
inline handarm::joint_command_t holdingCommandFor(const handarm::joint_state_t& state) {
  handarm::joint_command_t command;
  command.utime = state.utime;
  command.run_id = state.run_id;
  command.tick = state.tick;
  command.num_joints = state.num_joints;
  command.position = state.position;
  command.velocity.assign(state.position.size(), 0.0);
  return command;
}

inline handarm::joint_command_t sampleJointCommand(int64_t tick) {
  handarm::joint_command_t m;
  m.utime = 1000 * tick;
  m.run_id = "run-a";
  m.tick = tick;
  m.num_joints = 2;
  m.position = {0.5, 0.25};
  m.velocity = {-0.125, 0.0625};
  return m;
}

inline handarm::force_t sampleForce(int64_t tick) {
  handarm::force_t m;
  m.utime = 1000 * tick;
  m.run_id = "run-a";
  m.tick = tick;
  m.num_sensors = 2;
  m.sensors.resize(2);
  for (int s = 0; s < 2; ++s) {
    handarm::force_sensor_t& sensor = m.sensors[static_cast<size_t>(s)];
    sensor.name = s == 0 ? "f1_tip" : "thumb_tip";
    for (int i = 0; i < 3; ++i) {
      sensor.force_sensor[i] = s + 0.1 * (i + 1);
      sensor.torque_sensor[i] = s + 0.01 * (i + 1);
      sensor.force_base[i] = -(s + 0.1 * (i + 1));
      sensor.torque_base[i] = -(s + 0.01 * (i + 1));
    }
    sensor.contact = s == 0;
  }
  return m;
}

inline handarm::setpoint_t sampleSetpoint(int64_t tick) {
  handarm::setpoint_t m;
  m.utime = 1000 * tick;
  m.run_id = "run-a";
  m.tick = tick;
  m.task_dim = 3;
  m.x_d = {0.4, 0.1, 0.9};
  m.xdot_d = {0.01, 0.0, -0.02};
  m.force_dim = 1;
  m.f_d = {2.0};
  return m;
}

inline handarm::gains_t sampleGains(int64_t tick) {
  handarm::gains_t m;
  m.utime = 1000 * tick;
  m.run_id = "run-a";
  m.tick = tick;
  m.alpha1 = 0.0;
  m.alpha2 = 1.0;
  m.alpha3 = 0.5;
  m.behaviour = "arm_only";
  return m;
}

inline handarm::ik_status_t sampleIkStatus(int64_t tick) {
  handarm::ik_status_t m;
  m.utime = 1000 * tick;
  m.run_id = "run-a";
  m.tick = tick;
  m.tracking_error = 1.25e-4;
  m.iterations = 7;
  m.solver_us = 12.5;
  m.status = "converged";
  m.dropped_messages = 2;
  return m;
}

inline handarm::process_status_t sampleProcessStatus(int64_t tick) {
  handarm::process_status_t m;
  m.utime = 1765584000000000 + tick;
  m.run_id = "run-a";
  m.tick = tick;
  m.name = "ik";
  m.pid = 4242;
  m.state = "running";
  m.exit_code = 0;
  m.restarts = 1;
  m.cpu_usage = 0.75;
  m.rss_bytes = 10485760;
  return m;
}

inline handarm::run_control_t sampleRunControl(int64_t tick) {
  handarm::run_control_t m;
  m.utime = 1765584000000000 + tick;
  m.run_id = "run-a";
  m.tick = tick;
  m.command = handarm::run_control_t::STOP;
  m.reason = "scenario complete, \"all\" done";
  return m;
}

inline handarm::run_description_t sampleRunDescription(int64_t tick) {
  handarm::run_description_t m;
  m.utime = 1765584000000000 + tick;
  m.run_id = "run-a";
  m.tick = tick;
  m.scenario = "planar";
  m.config_sha256 = std::string(64, 'a');
  m.tick_period = 0.005;
  m.last_tick = 800;
  m.num_joints = 2;
  m.joint_names = {"shoulder", "slide"};
  m.joint_types = {"revolute", "prismatic"};
  m.lower_limits = {-1.5, 0.0};
  m.upper_limits = {1.5, 0.25};
  m.num_groups = 1;
  m.group_names = {"arm"};
  m.group_joints = {"shoulder,slide"};
  return m;
}

template <class Message>
std::vector<uint8_t> encoded(const Message& message) {
  std::vector<uint8_t> bytes(static_cast<size_t>(message.getEncodedSize()));
  message.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

}  // namespace handarm::test
