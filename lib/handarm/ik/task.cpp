#include "handarm/ik/task.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace handarm::ik {

void Task::setWeights(const Eigen::VectorXd& weights) {
  if (weights.size() != weights_.size()) {
    throw std::invalid_argument("task weights K_E: expected " + std::to_string(weights_.size()) + " values, got " +
                                std::to_string(weights.size()));
  }
  if (!weights.allFinite() || (weights.array() < 0).any()) {
    throw std::invalid_argument("task weights K_E must be finite and non-negative");
  }
  weights_ = weights;
}

Eigen::Vector3d rotationVector(const Eigen::Matrix3d& r) {
  const Eigen::Vector3d skew(r(2, 1) - r(1, 2), r(0, 2) - r(2, 0), r(1, 0) - r(0, 1));  // 2 sin θ · axis
  const double cos_angle = std::clamp((r.trace() - 1.0) / 2.0, -1.0, 1.0);
  const double sin_angle = skew.norm() / 2.0;
  const double angle = std::atan2(sin_angle, cos_angle);
  if (angle < 1e-6) return skew / 2.0 * (1.0 + angle * angle / 6.0);  // θ/sin θ ≈ 1 + θ²/6
  if (M_PI - angle > 1e-6) return skew * (angle / (2.0 * sin_angle));
  // Near π the skew part vanishes: take the axis from R + I = 2 a aᵀ (its largest column), signed by skew.
  const Eigen::Matrix3d outer = (r + Eigen::Matrix3d::Identity()) / 2.0;
  int k = 0;
  outer.diagonal().maxCoeff(&k);
  Eigen::Vector3d axis = outer.col(k) / std::sqrt(std::max(outer(k, k), 1e-300));
  if (axis.dot(skew) < 0) axis = -axis;
  return axis.normalized() * angle;
}

ReachSphere::ReachSphere(const model::Model& model, int frame, const Eigen::Vector3d& point) {
  const std::vector<int>& support = model.supportOf(frame);
  model::Data data(model);
  model::forwardKinematics(model, data, Eigen::VectorXd::Zero(model.nq()));
  if (support.empty()) {  // nothing moves the point: it can only be where it is
    centre_ = data.oMf[frame] * point;
    return;
  }
  centre_ = data.oMf[support.front()].translation();
  for (int f = frame;; f = model.frame(f).parent) {
    if (f != support.front()) radius_ += model.frame(f).origin.translation().norm();
    if (model.frame(f).joint_type == model::JointType::kPrismatic) {
      const model::JointLimits& limits = model.limits(model.frame(f).q_index);
      radius_ += std::max(std::abs(limits.lower), std::abs(limits.upper));
    }
    if (f == support.front()) break;
  }
  radius_ += point.norm();
}

bool ReachSphere::contains(const Eigen::Vector3d& position, double tolerance, std::string& why) const {
  const double distance = (position - centre_).norm();
  if (distance <= radius_ * (1 + 1e-9) + 1e-12 + tolerance) return true;
  std::ostringstream message;
  message << "the target is " << distance << " m from the first moving joint, beyond the chain's reach of " << radius_
          << " m (and the tolerance " << tolerance << " m)";
  why = message.str();
  return false;
}

PointTask::PointTask(int dimension, const model::Model& model, const std::string& frame, const Eigen::Vector3d& point)
    : Task(dimension), model_(model), frame_(model.frameIndex(frame)), point_(point), reach_(model, frame_, point) {}

void PositionTask::evaluate(const model::Data& data, const Target& target, Eigen::Ref<Eigen::VectorXd> error,
                            Eigen::Ref<Eigen::MatrixXd> jacobian) const {
  error = target.pose.translation() - position(data);  // memo eq. 5
  model::framePositionJacobian(model_, data, frame_, point_, jacobian);
}

void PositionTask::valueAt(const model::Data& data, Target& target) const {
  target.pose.setIdentity();
  target.pose.translation() = position(data);
  target.distances.setZero();
}

void PoseTask::evaluate(const model::Data& data, const Target& target, Eigen::Ref<Eigen::VectorXd> error,
                        Eigen::Ref<Eigen::MatrixXd> jacobian) const {
  const Eigen::Isometry3d& pose = data.oMf[frame_];
  error.head<3>() = target.pose.translation() - position(data);  // memo eq. 5, linear part
  // The rotation that takes the current orientation to the goal, as a base-frame rotation vector.
  error.tail<3>() = rotationVector(target.pose.linear() * pose.linear().transpose());
  model::frameJacobian(model_, data, frame_, point_, jacobian);
}

void PoseTask::valueAt(const model::Data& data, Target& target) const {
  target.pose = data.oMf[frame_];
  target.pose.translation() = position(data);
  target.distances.setZero();
}

}  // namespace handarm::ik
