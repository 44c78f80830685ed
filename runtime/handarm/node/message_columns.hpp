// The CSV columns of every run message: one function per type lists its fields as (name, value)
// pairs to a visitor, which either collects the header or writes a row. Names follow the run folder's
// vocabulary (docs/data.md): snake_case `<what it holds>_<unit>` (`q_joint1_rad`, `f1_tip_fx_n`,
// `xd_x_m`), joints by their URDF names, force sensors by their frames; `t_s` is the simulated time of
// the row's tick in every table and `wall_time_s` the wall clock (UNIX epoch) where a message has it.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "handarm/force_t.hpp"
#include "handarm/gains_t.hpp"
#include "handarm/ik_status_t.hpp"
#include "handarm/joint_command_t.hpp"
#include "handarm/joint_state_t.hpp"
#include "handarm/mac_rejections_t.hpp"
#include "handarm/model/model.hpp"
#include "handarm/process_status_t.hpp"
#include "handarm/run_control_t.hpp"
#include "handarm/setpoint_t.hpp"

namespace handarm::node {

// "<prefix>_<base>_<unit>", leaving out whatever is empty: {"q", "joint1", "rad"} is q_joint1_rad,
// {"f1_tip", "fx", "n"} is f1_tip_fx_n, {"", "tick", ""} is tick.
struct ColumnName {
  std::string_view prefix;
  std::string_view base;
  std::string_view unit;

  std::string text() const;
};

inline ColumnName column(std::string_view base, std::string_view unit = {}) { return {{}, base, unit}; }

// What the messages do not say but their columns need: the robot's joints (in the messages' order)
// and the control period, which gives the ticks of the heartbeats and run commands their simulated time.
struct TableLabels {
  struct Joint {
    std::string name;
    bool prismatic = false;  // its q in m, q̇ in m/s, effort in N (else rad, rad/s, N·m)
  };
  std::vector<Joint> joints;  // beyond these (none known): j1, j2, ... (revolute)
  // The joints the messages do not carry but a reader wants beside them: mimic joints (multiplier · the
  // leader's value + offset) and held joints (leader -1, at `offset`). Their positions and rates follow the
  // joints' columns.
  struct Dependent {
    Joint joint;
    int leader = -1;
    double multiplier = 0.0;
    double offset = 0.0;
  };
  std::vector<Dependent> dependents;
  double period = 0.0;  // s; 0 (unknown): t_s of those tables is nan

  // The model's joints, mimic and held joints, and the controller's period.
  static TableLabels of(const model::Model& model, double period);
};

// The task coordinate `index` of x_d (ik's task vector: position, rotation vector, fingertip
// distances; e.g. {"x", "m"}, {"rx", "rad"}, {"d12", "m"}), for the set-point and figure tables; empty
// beyond the 9 of the whole hand.
struct TaskCoordinate {
  std::string_view name;
  std::string_view unit;
  std::string_view rate_unit;  // of its velocity
};
TaskCoordinate taskCoordinate(int index);

// The run_control_t command as a word ("start", "stop", "rerequest"), or "" if it is none of them.
std::string_view runCommandName(int8_t command);

namespace detail {

inline double seconds(int64_t utime) { return static_cast<double>(utime) / 1e6; }

template <class Visitor>
void stamp(int64_t utime, const std::string& run_id, int64_t tick, Visitor& v) {
  v.number(column("t", "s"), seconds(utime));
  v.text(column("run_id"), run_id);
  v.integer(column("tick"), tick);
}

// The stamp of a message whose utime is the wall clock: t_s from its tick.
template <class Visitor>
void wallStamp(int64_t utime, const std::string& run_id, int64_t tick, const TableLabels& labels, Visitor& v) {
  const bool known = labels.period > 0 && tick >= 0;
  v.number(column("t", "s"), known ? static_cast<double>(tick) * labels.period : std::nan(""));
  v.number(column("wall_time", "s"), seconds(utime));
  v.text(column("run_id"), run_id);
  v.integer(column("tick"), tick);
}

// What the dependent joints' columns (TableLabels::dependents) hold beside a message's joint values.
enum class Dependents { kNone, kPositions, kRates };

// One column per joint, "<base>_<joint>_<unit>" with the unit of its kind, then the dependent joints'.
template <class Visitor, class Numbers>
void joints(std::string_view base, std::string_view revolute_unit, std::string_view prismatic_unit,
            const Numbers& values, const TableLabels& labels, Visitor& v, Dependents dependents = Dependents::kNone) {
  std::string unknown;
  for (size_t j = 0; j < values.size(); ++j) {
    const bool known = j < labels.joints.size();
    if (!known) unknown = "j" + std::to_string(j + 1);
    const bool prismatic = known && labels.joints[j].prismatic;
    v.number({base, known ? std::string_view(labels.joints[j].name) : std::string_view(unknown),
              prismatic ? prismatic_unit : revolute_unit},
             values[j]);
  }
  if (dependents == Dependents::kNone) return;
  for (const TableLabels::Dependent& d : labels.dependents) {
    const bool carried = d.leader >= 0 && static_cast<size_t>(d.leader) < values.size();
    const double leader = carried ? static_cast<double>(values[static_cast<size_t>(d.leader)]) : 0.0;
    double value = dependents == Dependents::kPositions ? d.multiplier * leader + d.offset : d.multiplier * leader;
    if (d.leader >= 0 && !carried) value = std::nan("");  // a stray message without the leader
    v.number({base, d.joint.name, d.joint.prismatic ? prismatic_unit : revolute_unit}, value);
  }
}

// A stray message (no run's shape) longer than any task names its extra components c10, c11, ... without a unit.
template <class Visitor, class Numbers>
void taskVector(std::string_view base, bool rates, const Numbers& values, Visitor& v) {
  std::string extra;
  for (size_t i = 0; i < values.size(); ++i) {
    const TaskCoordinate coordinate = taskCoordinate(static_cast<int>(i));
    if (coordinate.name.empty()) extra = "c" + std::to_string(i + 1);
    v.number({base, coordinate.name.empty() ? std::string_view(extra) : coordinate.name,
              rates ? coordinate.rate_unit : coordinate.unit},
             values[i]);
  }
}

constexpr const char* kAxes[3] = {"x", "y", "z"};
constexpr const char* kForceAxes[3] = {"fx", "fy", "fz"};
constexpr const char* kTorqueAxes[3] = {"tx", "ty", "tz"};
constexpr const char* kBaseForceAxes[3] = {"base_fx", "base_fy", "base_fz"};
constexpr const char* kBaseTorqueAxes[3] = {"base_tx", "base_ty", "base_tz"};

template <class Visitor>
void vector3(std::string_view sensor, const char* const (&axes)[3], std::string_view unit, const double (&xyz)[3],
             Visitor& v) {
  for (int axis = 0; axis < 3; ++axis) v.number({sensor, axes[axis], unit}, xyz[axis]);
}

}  // namespace detail

template <class Visitor>
void messageColumns(const handarm::joint_state_t& m, const TableLabels& labels, Visitor& v) {
  detail::stamp(m.utime, m.run_id, m.tick, v);
  detail::joints("q", "rad", "m", m.position, labels, v, detail::Dependents::kPositions);
  detail::joints("qd", "rad_s", "m_s", m.velocity, labels, v, detail::Dependents::kRates);
  detail::joints("tau", "nm", "n", m.effort, labels, v);
}

template <class Visitor>
void messageColumns(const handarm::joint_command_t& m, const TableLabels& labels, Visitor& v) {
  detail::stamp(m.utime, m.run_id, m.tick, v);
  detail::joints("q", "rad", "m", m.position, labels, v, detail::Dependents::kPositions);
  detail::joints("qd", "rad_s", "m_s", m.velocity, labels, v, detail::Dependents::kRates);
}

// Each sensor's columns are named by its frame (the message's sensor name; s1, s2, ... for a nameless one).
template <class Visitor>
void messageColumns(const handarm::force_t& m, const TableLabels&, Visitor& v) {
  detail::stamp(m.utime, m.run_id, m.tick, v);
  std::string nameless;
  for (size_t s = 0; s < m.sensors.size(); ++s) {
    const handarm::force_sensor_t& sensor = m.sensors[s];
    if (sensor.name.empty()) nameless = "s" + std::to_string(s + 1);
    const std::string_view name = sensor.name.empty() ? std::string_view(nameless) : std::string_view(sensor.name);
    detail::vector3(name, detail::kForceAxes, "n", sensor.force_sensor, v);
    detail::vector3(name, detail::kTorqueAxes, "nm", sensor.torque_sensor, v);
    detail::vector3(name, detail::kBaseForceAxes, "n", sensor.force_base, v);
    detail::vector3(name, detail::kBaseTorqueAxes, "nm", sensor.torque_base, v);
    v.integer({name, "contact", "count"}, sensor.contact ? 1 : 0);
  }
}

template <class Visitor>
void messageColumns(const handarm::setpoint_t& m, const TableLabels&, Visitor& v) {
  detail::stamp(m.utime, m.run_id, m.tick, v);
  detail::taskVector("xd", false, m.x_d, v);
  detail::taskVector("xdotd", true, m.xdot_d, v);
  // F_d: a force along the base axes (the force loop's only shape).
  for (size_t i = 0; i < m.f_d.size(); ++i) {
    const std::string index = std::to_string(i + 1);
    v.number({"fd", i < 3 ? std::string_view(detail::kAxes[i]) : std::string_view(index), "n"}, m.f_d[i]);
  }
}

template <class Visitor>
void messageColumns(const handarm::gains_t& m, const TableLabels&, Visitor& v) {
  detail::stamp(m.utime, m.run_id, m.tick, v);
  v.number(column("alpha1", "ratio"), m.alpha1);
  v.number(column("alpha2", "ratio"), m.alpha2);
  v.number(column("alpha3", "ratio"), m.alpha3);
  v.text(column("behaviour_name"), m.behaviour);
}

template <class Visitor>
void messageColumns(const handarm::ik_status_t& m, const TableLabels&, Visitor& v) {
  detail::stamp(m.utime, m.run_id, m.tick, v);
  v.number(column("tracking_error", "m"), m.tracking_error);
  v.integer(column("iterations", "count"), m.iterations);
  v.number(column("solver_time", "us"), m.solver_us);
  v.text(column("phase_name"), m.status);
  v.integer(column("dropped_messages", "count"), m.dropped_messages);
}

// The process id and exit code are identifiers, not quantities: text columns.
template <class Visitor>
void messageColumns(const handarm::process_status_t& m, const TableLabels& labels, Visitor& v) {
  detail::wallStamp(m.utime, m.run_id, m.tick, labels, v);
  v.text(column("process_name"), m.name);
  v.text(column("pid"), std::to_string(m.pid));
  v.text(column("state_name"), m.state);
  v.text(column("exit_code"), std::to_string(m.exit_code));
  v.integer(column("restarts", "count"), m.restarts);
  v.number(column("cpu_usage", "ratio"), m.cpu_usage);
  v.integer(column("rss", "bytes"), m.rss_bytes);
}

template <class Visitor>
void messageColumns(const handarm::mac_rejections_t& m, const TableLabels& labels, Visitor& v) {
  detail::wallStamp(m.utime, m.run_id, m.tick, labels, v);
  v.text(column("process_name"), m.name);
  v.integer(column("unsigned_messages", "count"), m.unsigned_messages);
  v.integer(column("forged", "count"), m.forged);
  v.integer(column("replayed", "count"), m.replayed);
}

template <class Visitor>
void messageColumns(const handarm::run_control_t& m, const TableLabels& labels, Visitor& v) {
  detail::wallStamp(m.utime, m.run_id, m.tick, labels, v);
  v.text(column("command_code"), std::to_string(m.command));
  v.text(column("command_name"), runCommandName(m.command));
  v.text(column("reason"), m.reason);
}

}  // namespace handarm::node
