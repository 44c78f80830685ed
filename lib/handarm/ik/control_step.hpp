// One control period of the memo's kinematic scheme (Fig. 3, with the force loop of Fig. 4 when there
// is one): the task's error at the measured q, the controller's q̇_S at the commanded q towards
// x_d(t_{k+1}), and the integration q_cmd,k+1 = q_cmd,k + T q̇_S (memo §5), clamped into the joint limits.
// ik::runKinematicLoop and the IK node both run it. After construction a period allocates nothing.
#pragma once

#include <Eigen/Core>

#include "handarm/ik/force_loop.hpp"
#include "handarm/ik/velocity_controller.hpp"

namespace handarm::ik {

class ControlStep {
 public:
  // `force_loop` (may be null) moves the goals by its offset x_ref = x_d + Δx.
  explicit ControlStep(VelocityController& controller, ForceLoop* force_loop = nullptr, bool clamp_to_limits = true);

  // The tracking error of tick k: forward kinematics at the measured q, e = x_ref(t_k) − x(q) (eq. 5),
  // where `now` holds x_d(t_k) and gets the force loop's offset (the reference q_cmd,k was sent to).
  void measure(const Eigen::VectorXd& q_measured, Target& now);
  const Eigen::VectorXd& error() const { return error_; }  // of the last measure

  // q̇_S at q_command towards `next` = x_d(t_{k+1}), which the force loop first moves by its new offset
  // from e_F = F_d − F of tick k (both forces on the robot; ignored without a force loop); then
  // q_command is integrated over T (and clamped into the joint limits).
  void command(double time, Target& next, const Eigen::Vector3d& desired_force, const Eigen::Vector3d& measured_force,
               Eigen::VectorXd& q_command);
  const Eigen::VectorXd& qdot() const { return qdot_; }  // q̇_S of the last command

  // Back to the start of a task: the controller and the force loop.
  void reset();

  VelocityController& controller() { return controller_; }
  const VelocityController& controller() const { return controller_; }

 private:
  VelocityController& controller_;
  ForceLoop* force_loop_;
  bool clamp_to_limits_;
  model::Data data_;
  Eigen::VectorXd error_, qdot_;
  Eigen::MatrixXd jacobian_;
};

}  // namespace handarm::ik
