// The CSV columns of every run message: one function per type lists its fields as (name, value)
// pairs to a visitor, which either collects the header or writes a row. Names are snake_case with
// their unit (`t_s`, `q1_rad`, `s1_fx_n`); arrays get 1-based indices. Task-space components
// (x_d, ẋ_d, F_d) carry no unit in their names: each is in the SI unit of its task coordinate.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "handarm/force_t.hpp"
#include "handarm/gains_t.hpp"
#include "handarm/ik_status_t.hpp"
#include "handarm/joint_command_t.hpp"
#include "handarm/joint_state_t.hpp"
#include "handarm/process_status_t.hpp"
#include "handarm/run_control_t.hpp"
#include "handarm/setpoint_t.hpp"

namespace handarm::node {

// "<group><group_index>_<base><index>_<unit>", leaving out whatever is empty or 0:
// {"", 0, "q", 1, "rad"} is q1_rad, {"s", 2, "fx", 0, "n"} is s2_fx_n, {"", 0, "tick", 0, ""} is tick.
struct ColumnName {
  std::string_view group;
  int group_index = 0;
  std::string_view base;
  int index = 0;
  std::string_view unit;

  std::string text() const;
};

inline ColumnName column(std::string_view base, std::string_view unit = {}) { return {{}, 0, base, 0, unit}; }

// The run_control_t command as a word ("start", "stop", "rerequest"), or "" if it is none of them.
std::string_view runCommandName(int8_t command);

namespace detail {

template <class Visitor>
void stamp(int64_t utime, const std::string& run_id, int64_t tick, Visitor& v) {
  v.number(column("t_s"), static_cast<double>(utime) / 1e6);
  v.text(column("run_id"), run_id);
  v.integer(column("tick"), tick);
}

template <class Visitor, class Numbers>
void numbers(std::string_view base, std::string_view unit, const Numbers& values, Visitor& v) {
  int index = 1;
  for (const double value : values) v.number({{}, 0, base, index++, unit}, value);
}

constexpr const char* kForceAxes[3] = {"fx", "fy", "fz"};
constexpr const char* kTorqueAxes[3] = {"tx", "ty", "tz"};
constexpr const char* kBaseForceAxes[3] = {"base_fx", "base_fy", "base_fz"};
constexpr const char* kBaseTorqueAxes[3] = {"base_tx", "base_ty", "base_tz"};

template <class Visitor>
void vector3(int sensor_index, const char* const (&axes)[3], std::string_view unit, const double (&xyz)[3],
             Visitor& v) {
  for (int axis = 0; axis < 3; ++axis) v.number({"s", sensor_index, axes[axis], 0, unit}, xyz[axis]);
}

}  // namespace detail

template <class Visitor>
void messageColumns(const handarm::joint_state_t& m, Visitor& v) {
  detail::stamp(m.utime, m.run_id, m.tick, v);
  detail::numbers("q", "rad", m.position, v);
  detail::numbers("qd", "rad_s", m.velocity, v);
  detail::numbers("tau", "nm", m.effort, v);
}

template <class Visitor>
void messageColumns(const handarm::joint_command_t& m, Visitor& v) {
  detail::stamp(m.utime, m.run_id, m.tick, v);
  detail::numbers("q", "rad", m.position, v);
  detail::numbers("qd", "rad_s", m.velocity, v);
}

template <class Visitor>
void messageColumns(const handarm::force_t& m, Visitor& v) {
  detail::stamp(m.utime, m.run_id, m.tick, v);
  int index = 1;
  for (const handarm::force_sensor_t& sensor : m.sensors) {
    v.text({"s", index, "name", 0, {}}, sensor.name);
    detail::vector3(index, detail::kForceAxes, "n", sensor.force_sensor, v);
    detail::vector3(index, detail::kTorqueAxes, "nm", sensor.torque_sensor, v);
    detail::vector3(index, detail::kBaseForceAxes, "n", sensor.force_base, v);
    detail::vector3(index, detail::kBaseTorqueAxes, "nm", sensor.torque_base, v);
    v.integer({"s", index, "contact", 0, {}}, sensor.contact ? 1 : 0);
    ++index;
  }
}

template <class Visitor>
void messageColumns(const handarm::setpoint_t& m, Visitor& v) {
  detail::stamp(m.utime, m.run_id, m.tick, v);
  int index = 1;
  for (const double value : m.x_d) v.number({"x", index++, "d", 0, {}}, value);
  index = 1;
  for (const double value : m.xdot_d) v.number({"xdot", index++, "d", 0, {}}, value);
  index = 1;
  for (const double value : m.f_d) v.number({"f", index++, "d", 0, {}}, value);
}

template <class Visitor>
void messageColumns(const handarm::gains_t& m, Visitor& v) {
  detail::stamp(m.utime, m.run_id, m.tick, v);
  v.number(column("alpha1"), m.alpha1);
  v.number(column("alpha2"), m.alpha2);
  v.number(column("alpha3"), m.alpha3);
  v.text(column("behaviour"), m.behaviour);
}

template <class Visitor>
void messageColumns(const handarm::ik_status_t& m, Visitor& v) {
  detail::stamp(m.utime, m.run_id, m.tick, v);
  v.number(column("tracking_error"), m.tracking_error);
  v.integer(column("iterations"), m.iterations);
  v.number(column("solver", "us"), m.solver_us);
  v.text(column("status"), m.status);
  v.integer(column("dropped_messages"), m.dropped_messages);
}

template <class Visitor>
void messageColumns(const handarm::process_status_t& m, Visitor& v) {
  detail::stamp(m.utime, m.run_id, m.tick, v);
  v.text(column("name"), m.name);
  v.integer(column("pid"), m.pid);
  v.text(column("state"), m.state);
  v.integer(column("exit_code"), m.exit_code);
  v.integer(column("restarts"), m.restarts);
  v.number(column("cpu_usage"), m.cpu_usage);
  v.integer(column("rss", "bytes"), m.rss_bytes);
}

template <class Visitor>
void messageColumns(const handarm::run_control_t& m, Visitor& v) {
  detail::stamp(m.utime, m.run_id, m.tick, v);
  v.integer(column("command"), m.command);
  v.text(column("command_name"), runCommandName(m.command));
  v.text(column("reason"), m.reason);
}

}  // namespace handarm::node
