#include "handarm/model/kinematics.hpp"

#include <cmath>

namespace handarm::model {
namespace {

// Rodrigues' formula for a unit axis, cheaper than going through Eigen::AngleAxis.
Eigen::Matrix3d axisRotation(const Eigen::Vector3d& a, double angle) {
  const double s = std::sin(angle);
  const double c = std::cos(angle);
  const double v = 1.0 - c;
  Eigen::Matrix3d r;
  r << c + a.x() * a.x() * v, a.x() * a.y() * v - a.z() * s, a.x() * a.z() * v + a.y() * s,
      a.y() * a.x() * v + a.z() * s, c + a.y() * a.y() * v, a.y() * a.z() * v - a.x() * s,
      a.z() * a.x() * v - a.y() * s, a.z() * a.y() * v + a.x() * s, c + a.z() * a.z() * v;
  return r;
}

// R · Rot(axis, angle) written into `out`. Joints about a coordinate axis (every joint of the robots
// here) take a plane rotation of two columns instead of a full 3 x 3 product.
void rotateAboutAxis(const Eigen::Matrix3d& r, const Eigen::Vector3d& axis, double angle,
                     Eigen::Ref<Eigen::Matrix3d> out) {
  for (int k = 0; k < 3; ++k) {
    const double sign = axis[k];
    if (std::abs(sign) != 1.0) continue;
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    const double s = std::sin(sign * angle), c = std::cos(sign * angle);
    out.col(k) = r.col(k);
    out.col(i) = c * r.col(i) + s * r.col(j);
    out.col(j) = c * r.col(j) - s * r.col(i);
    return;
  }
  out.noalias() = r * axisRotation(axis, angle);
}

}  // namespace

Data::Data(const Model& model) : oMf(model.nframes(), Eigen::Isometry3d::Identity()) {}

namespace {

// oMf[f] of a frame other than the root from its parent's pose, its origin and its joint value.
inline void updateFrame(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q, int f) {
  const Frame& frame = model.frame(f);
  const Eigen::Isometry3d& parent = data.oMf[static_cast<size_t>(frame.parent)];
  Eigen::Isometry3d& pose = data.oMf[static_cast<size_t>(f)];
  Eigen::Isometry3d joint_frame;
  joint_frame.translation().noalias() = parent.translation() + parent.linear() * frame.origin.translation();
  if (model.originIsTranslation(f)) {
    joint_frame.linear() = parent.linear();
  } else {
    joint_frame.linear().noalias() = parent.linear() * frame.origin.linear();
  }
  switch (frame.joint_type) {
    case JointType::kFixed: pose = joint_frame; break;
    case JointType::kRevolute:
    case JointType::kContinuous:
      rotateAboutAxis(joint_frame.linear(), frame.axis, q[frame.q_index], pose.linear());
      pose.translation() = joint_frame.translation();
      break;
    case JointType::kPrismatic:
      pose.linear() = joint_frame.linear();
      pose.translation().noalias() = joint_frame.translation() + joint_frame.linear() * (frame.axis * q[frame.q_index]);
      break;
  }
}

}  // namespace

void forwardKinematics(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q) {
  model.checkConfiguration(q);
  data.oMf[0] = model.frame(0).origin;
  for (int f = 1; f < model.nframes(); ++f) updateFrame(model, data, q, f);
}

void forwardKinematics(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q, int frame_index) {
  model.checkConfiguration(q);
  data.oMf[0] = model.frame(0).origin;
  const std::vector<int>& path = model.pathTo(frame_index);  // path[0] is the root
  for (size_t k = 1; k < path.size(); ++k) updateFrame(model, data, q, path[k]);
}

namespace {

// Visits the joints that move frame `frame_index` and hands each one's Jacobian column (memo eq. 3,
// ẋ = J(q) q̇) to `write(q_index, linear, angular)`: a revolute joint with world axis z through o moves
// the point p with velocity z × (p − o) and turns it with z; a prismatic joint translates it along z.
template <typename Write>
void forEachJacobianColumn(const Model& model, const Data& data, int frame_index, const Eigen::Vector3d& point,
                           Write&& write) {
  const Eigen::Vector3d p = data.oMf[frame_index] * point;
  for (const int k : model.supportOf(frame_index)) {
    const Frame& frame = model.frame(k);
    const Eigen::Vector3d z = data.oMf[k].linear() * frame.axis;
    if (frame.joint_type == JointType::kPrismatic) {
      write(frame.q_index, z, Eigen::Vector3d::Zero());
    } else {
      write(frame.q_index, z.cross(p - data.oMf[k].translation()), z);
    }
  }
}

}  // namespace

void frameJacobian(const Model& model, const Data& data, int frame_index, const Eigen::Vector3d& point,
                   Eigen::Ref<Matrix6Xd> jacobian) {
  jacobian.setZero();
  forEachJacobianColumn(model, data, frame_index, point,
                        [&](int column, const Eigen::Vector3d& linear, const Eigen::Vector3d& angular) {
                          jacobian.col(column) << linear, angular;
                        });
}

void framePositionJacobian(const Model& model, const Data& data, int frame_index, const Eigen::Vector3d& point,
                           Eigen::Ref<Eigen::Matrix3Xd> jacobian) {
  jacobian.setZero();
  forEachJacobianColumn(
      model, data, frame_index, point,
      [&](int column, const Eigen::Vector3d& linear, const Eigen::Vector3d&) { jacobian.col(column) = linear; });
}

}  // namespace handarm::model
