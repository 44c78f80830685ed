#include "handarm/ik/control_step.hpp"

namespace handarm::ik {

ControlStep::ControlStep(VelocityController& controller, ForceLoop* force_loop, bool clamp_to_limits)
    : controller_(controller),
      force_loop_(force_loop),
      clamp_to_limits_(clamp_to_limits),
      data_(controller.model()),
      error_(controller.task().dimension()),
      qdot_(controller.model().nq()),
      jacobian_(controller.task().dimension(), controller.model().nq()) {}

void ControlStep::reset() {
  controller_.reset();
  if (force_loop_ != nullptr) force_loop_->reset();
}

void ControlStep::measure(const Eigen::VectorXd& q_measured, Target& now) {
  if (force_loop_ != nullptr) force_loop_->apply(now);
  model::forwardKinematics(controller_.model(), data_, q_measured);
  controller_.task().evaluate(data_, now, error_, jacobian_);
}

void ControlStep::command(double time, Target& next, const Eigen::Vector3d& desired_force,
                          const Eigen::Vector3d& measured_force, Eigen::VectorXd& q_command) {
  if (force_loop_ != nullptr) {
    force_loop_->update(desired_force, measured_force);
    force_loop_->apply(next);
    controller_.measureForce(measured_force);
  }
  controller_.step(time, q_command, next, qdot_);
  q_command += controller_.period() * qdot_;
  const model::Model& model = controller_.model();
  if (clamp_to_limits_) q_command = q_command.cwiseMax(model.lowerLimits()).cwiseMin(model.upperLimits());
}

}  // namespace handarm::ik
