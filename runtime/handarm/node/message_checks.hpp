// What every node checks on a message before it acts on it, and the counts of what it dropped. A
// dropped message never throws: a stray or corrupt publisher must not stop a run.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include "handarm/config/scenario.hpp"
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

struct RejectionCounts {
  int64_t other_run = 0;    // another run id
  int64_t wrong_size = 0;   // arrays of another size than the robot's or the task's
  int64_t not_finite = 0;   // NaN or inf
  int64_t past_tick = 0;    // a tick already handled (not a repeat the node answers)
  int64_t future_tick = 0;  // a tick too far ahead
  int64_t total() const { return other_run + wrong_size + not_finite + past_tick + future_tick; }
};

// "3 rejected (1 other run, 2 wrong size)" or "0 rejected".
std::string describe(const RejectionCounts& counts);

inline bool allFinite(const std::vector<double>& values) {
  for (const double value : values) {
    if (!std::isfinite(value)) return false;
  }
  return true;
}

template <size_t N>
bool allFinite(const double (&values)[N]) {
  for (const double value : values) {
    if (!std::isfinite(value)) return false;
  }
  return true;
}

// Every number of a message is finite (the types without numbers to check: true).
bool allFinite(const handarm::joint_state_t& message);
bool allFinite(const handarm::joint_command_t& message);
bool allFinite(const handarm::force_t& message);
bool allFinite(const handarm::setpoint_t& message);
bool allFinite(const handarm::gains_t& message);
bool allFinite(const handarm::ik_status_t& message);
bool allFinite(const handarm::process_status_t& message);
inline bool allFinite(const handarm::run_control_t&) { return true; }
inline bool allFinite(const handarm::mac_rejections_t&) { return true; }

// The sizes of a run's messages and its ticks, known from its validated scenario and model (never from a
// message): a message of another size or outside [0, last tick] is none of the run's.
struct MessageShape {
  int joints = 0;
  int task_dimension = 0;
  int force_dimension = 0;           // 3 with a force loop, else 0
  std::vector<std::string> sensors;  // the plant's force sensors (their links), in order
  int64_t last_tick = 0;             // the run's final tick; set-points go one further
};

MessageShape messageShape(const config::Scenario& scenario);

// Every array of a message has the run's size (the types without arrays: true).
bool fitsShape(const MessageShape& shape, const handarm::joint_state_t& message);
bool fitsShape(const MessageShape& shape, const handarm::joint_command_t& message);
bool fitsShape(const MessageShape& shape, const handarm::force_t& message);
bool fitsShape(const MessageShape& shape, const handarm::setpoint_t& message);
template <class Message>
bool fitsShape(const MessageShape&, const Message&) {
  return true;
}

// Whether `message` has the run's shape and only finite numbers; if not, counted in `rejected`.
template <class Message>
bool isSound(const MessageShape& shape, const Message& message, RejectionCounts& rejected) {
  if (!fitsShape(shape, message)) {
    ++rejected.wrong_size;
    return false;
  }
  if (!allFinite(message)) {
    ++rejected.not_finite;
    return false;
  }
  return true;
}

// The newest tick a message of this type may carry: the supervisor sends the set-point for last + 1.
template <class Message>
int64_t lastTickOf(const MessageShape& shape) {
  return std::is_same_v<Message, handarm::setpoint_t> ? shape.last_tick + 1 : shape.last_tick;
}

// Simulated time of tick `tick` in µs, the utime of every per-tick message.
inline int64_t tickUtime(int64_t tick, double period) { return std::llround(static_cast<double>(tick) * period * 1e6); }

}  // namespace handarm::node
