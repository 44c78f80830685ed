// What the launcher reports at the end of a run, gathered from the run's messages: the tracking error
// (max and RMS over the ticks) from the IK status, the final force error |F_d − F| at the last tick,
// the phase switches of the α schedule (hand: α1 ≥ ½, arm: α1 < ½), the IK's dropped inputs and the
// loop latency state -> command. A message of another run, with NaN or inf, outside the run's ticks or
// outside the window of ticks the run is at (TickWindow: a forged far-ahead or stale tick) is ignored.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "handarm/force_t.hpp"
#include "handarm/gains_t.hpp"
#include "handarm/ik_status_t.hpp"
#include "handarm/joint_command_t.hpp"
#include "handarm/joint_state_t.hpp"
#include "handarm/node/message_checks.hpp"
#include "handarm/node/tick_window.hpp"
#include "handarm/setpoint_t.hpp"

namespace handarm::node {

struct PhaseSwitch {
  double time = 0.0;  // s, simulated
  std::string to;     // "hand" or "arm"
};

class RunSummary {
 public:
  // `shape`: the run's message sizes and ticks (messageShape); `force_sensor`: the sensor of the force
  // loop, "" for none.
  RunSummary(std::string run_id, MessageShape shape, std::string force_sensor);

  void onIkStatus(const handarm::ik_status_t& status);
  void onGains(const handarm::gains_t& gains);
  void onSetpoint(const handarm::setpoint_t& setpoint);
  void onForce(const handarm::force_t& force);
  // The loop as an observer sees it, `wall_seconds` the reception time: from tick k's state to the
  // command answering it.
  void onStateReceived(const handarm::joint_state_t& state, double wall_seconds);
  void onCommandReceived(const handarm::joint_command_t& command, double wall_seconds);

  int64_t ticks() const { return ticks_; }  // ticks with an IK status
  int64_t lastTickSeen() const { return last_tick_seen_; }
  double maxTrackingError() const { return max_error_; }
  double rmsTrackingError() const;
  std::optional<double> finalForceError() const;
  const std::vector<PhaseSwitch>& switches() const { return switches_; }
  int64_t ikDroppedMessages() const { return ik_dropped_; }

  struct LoopLatency {
    int64_t samples = 0;
    double p50_us = 0, p99_us = 0, max_us = 0;
    int64_t unanswered = 0;  // states whose command did not come before the next state
  };
  LoopLatency loopLatency() const;

 private:
  // Of this run and its sizes, finite, within its ticks and the window; takes the tick into the window.
  template <class Message>
  bool admit(const Message& message);

  std::string run_id_;
  MessageShape shape_;
  int64_t last_tick_;
  std::string force_sensor_;
  TickWindow window_;
  std::vector<bool> status_seen_;  // per tick: its IK status was counted
  int64_t ticks_ = 0;
  int64_t last_tick_seen_ = -1;
  double max_error_ = 0.0, sum_squared_error_ = 0.0;
  int64_t ik_dropped_ = 0;
  std::optional<std::string> phase_;
  int64_t last_gains_tick_ = -1;
  std::vector<PhaseSwitch> switches_;
  std::optional<std::vector<double>> final_desired_force_, final_force_;
  int64_t latest_state_tick_ = -1;
  double latest_state_time_ = 0.0;
  bool latest_state_answered_ = true;
  int64_t unanswered_ = 0;
  std::vector<double> latencies_us_;  // reserved for every tick: no allocation during the run
};

}  // namespace handarm::node
