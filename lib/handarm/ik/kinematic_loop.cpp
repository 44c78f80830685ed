#include "handarm/ik/kinematic_loop.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace handarm::ik {

QuinticTrajectory::QuinticTrajectory(const Eigen::Isometry3d& start, const Eigen::Isometry3d& end, double duration,
                                     int task_dimension, const Eigen::Vector3d& start_distances,
                                     const Eigen::Vector3d& end_distances)
    : start_position_(start.translation()),
      end_position_(end.translation()),
      start_distances_(start_distances),
      end_distances_(end_distances),
      start_rotation_(start.linear()),
      end_rotation_(end.linear()),
      angular_axis_(rotationVector(end.linear() * start.linear().transpose())),
      duration_(duration),
      task_dimension_(task_dimension) {
  if (!(duration >= 0) || !std::isfinite(duration)) {
    std::ostringstream message;
    message << "quintic trajectory: duration = " << duration << " must be finite and not negative";
    throw std::invalid_argument(message.str());
  }
  if (task_dimension != 3 && task_dimension != 6 && task_dimension != 9) {
    throw std::invalid_argument("quintic trajectory: task dimension " + std::to_string(task_dimension) +
                                " is none of 3 (position), 6 (pose), 9 (whole hand)");
  }
  if (!start.matrix().allFinite() || !end.matrix().allFinite() || !start_distances.allFinite() ||
      !end_distances.allFinite()) {
    throw std::invalid_argument("quintic trajectory: the start, end or distances are not finite");
  }
}

void QuinticTrajectory::sample(double time, Target& target) const {
  const double tau = duration_ > 0 ? std::clamp(time / duration_, 0.0, 1.0) : time >= 0 ? 1.0 : 0.0;
  const double s = tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);
  const double s_dot =
      (duration_ > 0 && time >= 0 && time <= duration_) ? 30 * tau * tau * (1 - tau) * (1 - tau) / duration_ : 0.0;
  target.pose = Eigen::Isometry3d::Identity();
  target.pose.linear() = start_rotation_.slerp(s, end_rotation_).toRotationMatrix();
  target.pose.translation() = start_position_ + s * (end_position_ - start_position_);
  target.distances = start_distances_ + s * (end_distances_ - start_distances_);
  target.velocity.resize(task_dimension_);
  target.velocity.head<3>() = s_dot * (end_position_ - start_position_);
  if (task_dimension_ >= 6) target.velocity.segment<3>(3) = s_dot * angular_axis_;
  if (task_dimension_ == 9) target.velocity.tail<3>() = s_dot * (end_distances_ - start_distances_);
}

SpringWall::SpringWall(const Eigen::Vector3d& point, const Eigen::Vector3d& normal, double stiffness)
    : point_(point), normal_(normal.normalized()), stiffness_(stiffness) {
  if (!point.allFinite() || !(normal.norm() > 0) || !normal.allFinite() || !(stiffness > 0) ||
      !std::isfinite(stiffness)) {
    std::ostringstream message;
    message << "spring wall: needs a finite point, a non-zero normal and a positive stiffness (got point ("
            << point.transpose() << "), normal (" << normal.transpose() << "), stiffness " << stiffness << ")";
    throw std::invalid_argument(message.str());
  }
}

Eigen::Vector3d SpringWall::force(const Eigen::Vector3d& position) const {
  const double penetration = (point_ - position).dot(normal_);
  return penetration > 0 ? Eigen::Vector3d(stiffness_ * penetration * normal_) : Eigen::Vector3d::Zero();
}

KinematicRun runKinematicLoop(HandArmController& controller, const TaskTrajectory& trajectory,
                              const Eigen::VectorXd& q0, const KinematicLoopOptions& options) {
  const model::Model& model = controller.model();
  const Task& task = controller.task();
  model.checkConfiguration(q0, "q0");
  if (!(options.duration >= 0) || !std::isfinite(options.duration)) {
    std::ostringstream message;
    message << "kinematic loop: duration = " << options.duration << " must be finite and >= 0";
    throw std::invalid_argument(message.str());
  }
  if ((options.force_loop == nullptr) != (options.environment == nullptr)) {
    throw std::invalid_argument("kinematic loop: a force loop needs an environment and vice versa");
  }
  if (!options.desired_force.allFinite() || !(options.force_ramp_time >= 0)) {
    throw std::invalid_argument("kinematic loop: desired_force must be finite and force_ramp_time >= 0");
  }
  const double period = controller.period();
  const auto steps = static_cast<long>(std::floor(options.duration / period + 1e-9));
  KinematicRun run;
  run.samples.reserve(static_cast<size_t>(steps) + 1);

  ControlStep control(controller, options.force_loop, options.clamp_to_limits);
  control.reset();
  Eigen::VectorXd q = q0;
  Target now, next;
  for (long n = 0; n <= steps; ++n) {
    const double time = static_cast<double>(n) * period;
    trajectory.sample(time, now);
    control.measure(q, now);  // against x_ref(t_n), which q_n was sent to
    KinematicSample sample;
    sample.time = time;
    sample.q = q;
    sample.position_error = task.positionError(control.error());
    sample.orientation_error = task.orientationError(control.error());

    trajectory.sample(time + period, next);
    if (options.force_loop != nullptr) {
      const double ramp = options.force_ramp_time > 0 ? std::min(1.0, time / options.force_ramp_time) : 1.0;
      sample.desired_force = ramp * options.desired_force;
      sample.force = options.environment->force(now.pose.translation() - control.error().head<3>());
    }
    control.command(time, next, sample.desired_force, sample.force, q);
    sample.qdot = control.qdot();
    sample.gains = controller.schedule().gains();
    sample.phase = controller.schedule().phase();
    sample.velocity_scale = controller.velocityScale();
    if (controller.phaseSwitched()) run.switches.push_back(controller.schedule().lastSwitch());
    run.samples.push_back(std::move(sample));
  }
  return run;
}

}  // namespace handarm::ik
