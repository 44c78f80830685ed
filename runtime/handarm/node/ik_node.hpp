// The IK's role: tick k's state (with tick k's force when the scenario has a force loop) and the
// set-points for ticks k and k+1 in -> tick k's joint command, IK status and gains out.
//
// The kinematic scheme is the memo's, the ik::ControlStep that ik::runKinematicLoop runs: the controller
// (the hand-arm scheme of Fig. 3, or one step of a solver) runs on the commanded configuration q_cmd, which is
// integrated as q_cmd,k+1 = q_cmd,k + T q̇_S,k (clamped into the joint limits) towards x_d(t_{k+1}); the plant's servos
// track q_cmd. The measured q only gives the reported tracking error ‖x_d(t_k) − x(q_k)‖ (and q_cmd,0). With a force
// loop (Fig. 4) the measured force of tick k and F_d(t_k) move the reference.
//
// Inputs are checked (another run id, wrong sizes, NaN or inf, a tick outside the window the node is
// waiting for) and dropped with a count; a repeated state of the tick just answered asks for the same
// command again (a lost reply), which the caller re-sends unchanged. In real time a state newer than
// the one awaited skips the ticks in between (counted): the plant did not wait for them. After construction no step
// allocates on the heap.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "handarm/config/scenario.hpp"
#include "handarm/force_t.hpp"
#include "handarm/gains_t.hpp"
#include "handarm/ik/control_step.hpp"
#include "handarm/ik/force_loop.hpp"
#include "handarm/ik/velocity_controller.hpp"
#include "handarm/ik_status_t.hpp"
#include "handarm/joint_command_t.hpp"
#include "handarm/joint_state_t.hpp"
#include "handarm/node/message_checks.hpp"
#include "handarm/setpoint_t.hpp"

namespace handarm::node {

// What the IK node uses of a run.
struct IkPart {
  std::shared_ptr<const model::Model> model;
  config::TaskConfig task;
  config::ControllerConfig controller;
  std::optional<ik::ForceLoopOptions> force_loop;  // with a force task
  int force_sensor = -1;                           // the force loop's sensor, its index in force_t.sensors
  config::RunClock clock;
  MessageShape shape;
};
IkPart ikPart(const config::Scenario& scenario);

class IkNode {
 public:
  IkNode(IkPart part, std::string run_id);

  enum class StateResult { kNew, kRepeat, kRejected };
  StateResult onState(const handarm::joint_state_t& state);
  void onSetpoint(const handarm::setpoint_t& setpoint);
  void onForce(const handarm::force_t& force);

  // Everything tick nextTick() needs has come.
  bool ready() const;
  // Computes tick nextTick() (precondition: ready()) into command(), status() and gains().
  void answer();

  int64_t nextTick() const { return next_tick_; }
  int64_t lastTick() const { return last_tick_; }
  bool finished() const { return next_tick_ > last_tick_; }  // the last tick is answered
  const handarm::joint_command_t& command() const { return command_; }
  const handarm::ik_status_t& status() const { return status_; }
  const handarm::gains_t& gains() const { return gains_; }
  const RejectionCounts& rejected() const { return rejected_; }
  // Real time: ticks passed over because a newer state (or force) came before they were answered.
  int64_t skippedTicks() const { return skipped_ticks_; }

 private:
  // Set-points ahead of the next tick that are kept: the supervisor sends one tick ahead of the IK.
  static constexpr int kSetpointSlots = 4;

  bool fromThisRun(const std::string& run_id);
  bool inWindow(int64_t tick, int64_t first, int64_t last);  // counts past and future ticks
  // The tick of a state or force: in real time a newer one moves the node on to it; then inWindow.
  bool admitTick(int64_t tick);
  const handarm::setpoint_t* setpoint(int64_t tick) const;

  std::shared_ptr<const model::Model> model_;
  std::string run_id_;
  double period_;
  int64_t last_tick_;
  bool real_time_;
  std::unique_ptr<ik::Task> task_;
  std::unique_ptr<ik::VelocityController> controller_;
  std::unique_ptr<ik::ForceLoop> force_loop_;
  ik::ControlStep control_;
  int force_sensor_ = -1;  // index in force_t.sensors
  MessageShape shape_;

  int64_t next_tick_ = 0;
  int64_t skipped_ticks_ = 0;
  bool state_ready_ = false, force_ready_ = false;
  bool commanding_ = false;  // q_command_ holds the command of the last tick answered
  std::array<handarm::setpoint_t, kSetpointSlots> setpoints_;
  std::array<bool, kSetpointSlots> setpoint_valid_{};
  Eigen::VectorXd q_measured_, q_command_;
  Eigen::Vector3d measured_force_ = Eigen::Vector3d::Zero();
  ik::Target now_, next_;

  handarm::joint_command_t command_;
  handarm::ik_status_t status_;
  handarm::gains_t gains_;
  RejectionCounts rejected_;
};

}  // namespace handarm::node
