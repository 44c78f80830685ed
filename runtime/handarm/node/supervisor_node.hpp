// The supervisor's role: the scenario over time. x_d(t) is held at the start (the task's value at
// initial_q) until the trajectory's start time, then follows the straight line with the quintic law
// (ik::QuinticTrajectory; the whole hand's distances with it; a duration of 0 is a step), then is held; F_d(t) rises
// linearly from 0 over the ramp time from its start time. The end of the run is the IK's status for the last tick.
//
// Timing: a set-point for tick j carries x_d(t_j) and F_d(t_j); the IK answers tick k's state with
// x_d(t_{k+1}) (as ik::runKinematicLoop does). So that the supervisor stays off the per-tick critical
// path, it answers tick k's state with the set-point the IK needs at tick k+1, i.e. for tick k+2; tick
// 0's state also brings the set-points for ticks 0 and 1, the only ones the IK has to wait for. A lost
// message is made good: a re-sent state brings its set-points again, a missed state is caught up.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "handarm/config/scenario.hpp"
#include "handarm/ik/kinematic_loop.hpp"
#include "handarm/ik_status_t.hpp"
#include "handarm/joint_state_t.hpp"
#include "handarm/node/message_checks.hpp"
#include "handarm/run_control_t.hpp"
#include "handarm/setpoint_t.hpp"

namespace handarm::node {

// What the supervisor node uses of a run.
struct SupervisorPart {
  ik::QuinticTrajectory trajectory;  // x_d(t) from the task's value at plant.initial_q
  double trajectory_start = 0.0;     // s
  config::ForceConfig force;
  config::RunClock clock;
  MessageShape shape;
};
SupervisorPart supervisorPart(const config::Scenario& scenario);

class SupervisorNode {
 public:
  SupervisorNode(SupervisorPart part, std::string run_id);

  // The set-points to publish in answer to `state` (none for a message of another run, of another size
  // than the robot's, with NaN or inf, a repeat or after the end); valid until the next call.
  const std::vector<handarm::setpoint_t>& onState(const handarm::joint_state_t& state);

  // True once the status of the last tick has come (after the state that asks for its set-points: a
  // status for the last tick sooner is none of ours): the run is complete.
  bool onIkStatus(const handarm::ik_status_t& status);

  bool complete() const { return complete_; }
  // RUN_CONTROL STOP "scenario complete", stamped with the wall clock (µs since the epoch) as the type says.
  handarm::run_control_t stopMessage(int64_t wall_utime) const;

  // The set-point for tick `tick` (x_d(t), ẋ_d(t), F_d(t) at t = tick · T).
  void setpointFor(int64_t tick, handarm::setpoint_t& setpoint) const;

  int64_t lastTick() const { return last_tick_; }  // the run's final tick, duration / T
  const RejectionCounts& rejected() const { return rejected_; }

 private:
  // How far a state may be ahead of the one expected: in lockstep the plant cannot get further ahead
  // than one lost state (tick k needs the set-point sent for tick k - 2), so anything beyond is no
  // state of ours; in real time it is a gap, after which these last ticks' set-points are sent.
  static constexpr int kCatchUpTicks = 2;

  bool fromThisRun(const std::string& run_id);

  std::string run_id_;
  MessageShape shape_;
  double period_;
  int64_t last_tick_;
  bool real_time_;
  double trajectory_start_;
  int task_dimension_;
  ik::QuinticTrajectory trajectory_;  // x_d(t) from x(initial_q)
  config::ForceConfig force_;
  int64_t next_state_tick_ = 0;
  bool complete_ = false;
  RejectionCounts rejected_;
  std::vector<handarm::setpoint_t> outbox_;
  mutable ik::Target target_;
};

}  // namespace handarm::node
