// The kinematic simulation of the memo's §5: the commanded joint velocities are integrated without
// physics, q_{n+1} = q_n + T q̇_S,n, with the controller of Fig. 3 in the loop. The figure reproductions
// and the tests drive it; each period is one ControlStep, as in the IK node (the loop around it records,
// and so allocates).
#pragma once

#include <vector>

#include "handarm/ik/control_step.hpp"
#include "handarm/ik/force_loop.hpp"
#include "handarm/ik/hand_arm_controller.hpp"

namespace handarm::ik {

// The goal over time.
class TaskTrajectory {
 public:
  virtual ~TaskTrajectory() = default;
  virtual void sample(double time, Target& target) const = 0;
};

// From one pose to another in `duration` seconds with the quintic time law s(τ) = 10τ³ − 15τ⁴ + 6τ⁵
// (zero velocity and acceleration at both ends): positions on the straight line, orientations on the
// geodesic (slerp), the fingertip distances of the whole-hand task linearly from their start to their
// end values. Held at the end afterwards. Fills target.velocity with ẋ_d for the feed-forward of eq. 8:
// linear (3); linear, angular (6); linear, angular, ḋ (9). A duration of 0 is a step to the end at
// time 0 (the finger paper's goals), with ẋ_d = 0.
class QuinticTrajectory : public TaskTrajectory {
 public:
  QuinticTrajectory(const Eigen::Isometry3d& start, const Eigen::Isometry3d& end, double duration, int task_dimension,
                    const Eigen::Vector3d& start_distances = Eigen::Vector3d::Zero(),
                    const Eigen::Vector3d& end_distances = Eigen::Vector3d::Zero());
  void sample(double time, Target& target) const override;

 private:
  Eigen::Vector3d start_position_, end_position_, start_distances_, end_distances_;
  Eigen::Quaterniond start_rotation_, end_rotation_;
  Eigen::Vector3d angular_axis_;  // unit axis · angle of the whole rotation (base frame)
  double duration_;
  int task_dimension_;
};

// What the robot pushes against: the force on the robot at the task's position (memo §5, Figs. 9-10).
class Environment {
 public:
  virtual ~Environment() = default;
  virtual Eigen::Vector3d force(const Eigen::Vector3d& position) const = 0;
};

// A plane through `point` with outward normal `normal` (pointing into the free space); a position
// beyond it by the penetration p = (point − x)·n > 0 gets the spring reaction F = k p n.
class SpringWall : public Environment {
 public:
  SpringWall(const Eigen::Vector3d& point, const Eigen::Vector3d& normal, double stiffness);
  Eigen::Vector3d force(const Eigen::Vector3d& position) const override;

 private:
  Eigen::Vector3d point_, normal_;
  double stiffness_;
};

struct KinematicSample {
  double time = 0.0;
  Eigen::VectorXd q;     // q(t)
  Eigen::VectorXd qdot;  // q̇_S commanded at t
  // Of the task at q(t) against x_d(t) (Task::positionError) — with a force loop, against the reference
  // x_ref = x_d + Δx that q(t) was commanded to.
  double position_error = 0.0;
  double orientation_error = 0.0;  // (Task::orientationError)
  HandArmGains gains;
  Phase phase = Phase::kHand;
  double velocity_scale = 1.0;
  Eigen::Vector3d force = Eigen::Vector3d::Zero();          // F on the robot (with a force loop)
  Eigen::Vector3d desired_force = Eigen::Vector3d::Zero();  // F_d(t)
};

struct KinematicRun {
  std::vector<KinematicSample> samples;  // one per period, t = 0, T, 2T, … up to the duration
  std::vector<ScheduleSwitch> switches;  // every phase change of the gain schedule, in order
};

struct KinematicLoopOptions {
  double duration = 1.0;        // s
  bool clamp_to_limits = true;  // keep q inside the position limits after each integration step
  // Optional force loop (Fig. 4): every step F is read from the environment at the task's position
  // (x_d − e, the first three components) and e_F = F_d − F moves the goal. Both or neither.
  ForceLoop* force_loop = nullptr;
  const Environment* environment = nullptr;
  Eigen::Vector3d desired_force = Eigen::Vector3d::Zero();  // F_d on the robot (docs/models.md §4 sign)
  double force_ramp_time = 0.0;                             // F_d rises linearly from 0 over this time (s)
};

// Runs the loop from q0. At step n the controller gets the goal x_d(t_{n+1}) (plus the force loop's
// offset), where q_{n+1} should be — the supervisor's set-point for the next tick — so that a sample's
// error at t_n is measured against x_d(t_n) at the q the loop reached for it.
KinematicRun runKinematicLoop(HandArmController& controller, const TaskTrajectory& trajectory,
                              const Eigen::VectorXd& q0, const KinematicLoopOptions& options = {});

}  // namespace handarm::ik
