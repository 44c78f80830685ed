#include "handarm/ik/whole_hand_task.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>

namespace handarm::ik {
namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

bool contains(const std::vector<int>& values, int value) {
  return std::find(values.begin(), values.end(), value) != values.end();
}

// The q indices that move frame `frame`.
std::vector<int> jointsMoving(const model::Model& model, int frame) {
  std::vector<int> joints;
  for (const int k : model.supportOf(frame)) joints.push_back(model.frame(k).q_index);
  return joints;
}

// The grasp triangle's frame: origin at the centroid, e1 along p2 − p1, e3 along the normal.
Eigen::Isometry3d triangleFrame(const std::array<Eigen::Vector3d, 3>& p) {
  const Eigen::Vector3d e1 = (p[1] - p[0]).normalized();
  const Eigen::Vector3d e3 = (p[1] - p[0]).cross(p[2] - p[0]).normalized();
  Eigen::Isometry3d frame = Eigen::Isometry3d::Identity();
  frame.linear() << e1, e3.cross(e1), e3;
  frame.translation() = (p[0] + p[1] + p[2]) / 3.0;
  return frame;
}

Eigen::Vector3d triangleSides(const std::array<Eigen::Vector3d, 3>& p) {
  return {(p[0] - p[1]).norm(), (p[1] - p[2]).norm(), (p[2] - p[0]).norm()};  // d12, d23, d31
}

}  // namespace

WholeHandTask::WholeHandTask(const model::Model& model, const std::string& arm_group, const std::string& hand_frame,
                             const std::array<GraspFinger, 3>& fingers)
    : Task(9),
      model_(model),
      hand_frame_(model.frameIndex(hand_frame)),
      tip_frames_{model.frameIndex(fingers[0].tip_frame), model.frameIndex(fingers[1].tip_frame),
                  model.frameIndex(fingers[2].tip_frame)},
      points_{fingers[0].point, fingers[1].point, fingers[2].point},
      finger_joints_{model.group(fingers[0].group), model.group(fingers[1].group), model.group(fingers[2].group)},
      arm_(model.group(arm_group)),
      reach_{ReachSphere(model, tip_frames_[0], points_[0]), ReachSphere(model, tip_frames_[1], points_[1]),
             ReachSphere(model, tip_frames_[2], points_[2])},
      tip_jacobian_(3, model.nq()),
      hand_jacobian_(6, model.nq()) {
  const std::vector<int> moving_hand = jointsMoving(model, hand_frame_);
  for (const int joint : arm_) {
    if (!contains(moving_hand, joint)) {
      throw std::invalid_argument("whole-hand task: arm joint '" + model.jointName(joint) + "' (group '" + arm_group +
                                  "') does not move the hand frame '" + hand_frame + "'");
    }
  }
  for (int k = 0; k < 3; ++k) {
    if (!points_[k].allFinite()) {
      throw std::invalid_argument("whole-hand task: the contact point of finger '" + fingers[k].group +
                                  "' is not finite");
    }
    const std::vector<int> moving_tip = jointsMoving(model, tip_frames_[k]);
    for (const int joint : finger_joints_[k]) {
      const std::string name =
          "whole-hand task: joint '" + model.jointName(joint) + "' of finger '" + fingers[k].group + "'";
      if (contains(moving_hand, joint))
        throw std::invalid_argument(name + " moves the hand frame '" + hand_frame + "'");
      if (!contains(moving_tip, joint)) {
        throw std::invalid_argument(name + " does not move its tip frame '" + fingers[k].tip_frame + "'");
      }
      if (contains(hand_, joint)) throw std::invalid_argument(name + " belongs to two fingers");
      hand_.push_back(joint);
    }
  }
}

std::array<Eigen::Vector3d, 3> WholeHandTask::fingertips(const model::Data& data) const {
  return {data.oMf[tip_frames_[0]] * points_[0], data.oMf[tip_frames_[1]] * points_[1],
          data.oMf[tip_frames_[2]] * points_[2]};
}

Eigen::Isometry3d WholeHandTask::objectPose(const model::Data& data) const { return triangleFrame(fingertips(data)); }

Eigen::Vector3d WholeHandTask::distances(const model::Data& data) const { return triangleSides(fingertips(data)); }

Matrix9d WholeHandTask::graspMatrix(const std::array<Eigen::Vector3d, 3>& p) {
  const Eigen::Vector3d a = p[1] - p[0];
  const Eigen::Vector3d b = p[2] - p[0];
  const Eigen::Vector3d n = a.cross(b);
  const double length_a = a.norm();
  const double length_n = n.norm();
  if (!(length_n > 1e-12 * std::max(a.squaredNorm(), b.squaredNorm()))) {
    std::ostringstream message;
    message << "whole-hand task: the grasp triangle is degenerate (|(p2 - p1) x (p3 - p1)| = " << length_n << " m^2)";
    throw std::invalid_argument(message.str());
  }
  const Eigen::Vector3d e1 = a / length_a;
  const Eigen::Vector3d e3 = n / length_n;
  const Eigen::Vector3d e2 = e3.cross(e1);
  // ω of the triangle frame from ė1 = ω × e1 and ė3 = ω × e3, with ṅ = ȧ × b + a × ḃ:
  //   ω·e3 = e2ᵀ ȧ / |a|,  ω·e2 = −e3ᵀ ȧ / |a|,  ω·e1 = −e2ᵀ ṅ / |n| = −((b × e2)ᵀ ȧ − |a| e3ᵀ ḃ) / |n|.
  const Eigen::Matrix3d w_a =
      -e1 * b.cross(e2).transpose() / length_n + (e3 * e2.transpose() - e2 * e3.transpose()) / length_a;
  const Eigen::Matrix3d w_b = e1 * e3.transpose() * (length_a / length_n);
  const Eigen::Vector3d u12 = (p[0] - p[1]).normalized();
  const Eigen::Vector3d u23 = (p[1] - p[2]).normalized();
  const Eigen::Vector3d u31 = (p[2] - p[0]).normalized();

  Matrix9d g = Matrix9d::Zero();
  for (int k = 0; k < 3; ++k) g.block<3, 3>(0, 3 * k) = Eigen::Matrix3d::Identity() / 3.0;  // v_o = ċ
  g.block<3, 3>(3, 0) = -(w_a + w_b);  // ȧ = ṗ2 − ṗ1, ḃ = ṗ3 − ṗ1
  g.block<3, 3>(3, 3) = w_a;
  g.block<3, 3>(3, 6) = w_b;
  g.block<1, 3>(6, 0) = u12.transpose();  // ḋ12 = u12ᵀ (ṗ1 − ṗ2)
  g.block<1, 3>(6, 3) = -u12.transpose();
  g.block<1, 3>(7, 3) = u23.transpose();  // ḋ23 = u23ᵀ (ṗ2 − ṗ3)
  g.block<1, 3>(7, 6) = -u23.transpose();
  g.block<1, 3>(8, 6) = u31.transpose();  // ḋ31 = u31ᵀ (ṗ3 − ṗ1)
  g.block<1, 3>(8, 0) = -u31.transpose();
  return g;
}

void WholeHandTask::evaluate(const model::Data& data, const Target& target, Eigen::Ref<Eigen::VectorXd> error,
                             Eigen::Ref<Eigen::MatrixXd> jacobian) const {
  const std::array<Eigen::Vector3d, 3> tips = fingertips(data);
  const Eigen::Isometry3d object = triangleFrame(tips);
  error.head<3>() = target.pose.translation() - object.translation();  // eq. 5 on x of eq. 23
  error.segment<3>(3) = rotationVector(target.pose.linear() * object.linear().transpose());
  error.tail<3>() = target.distances - triangleSides(tips);

  const Eigen::Isometry3d& hand = data.oMf[hand_frame_];
  const Eigen::Matrix3d& rotation = hand.linear();  // ^B R_H
  std::array<Eigen::Vector3d, 3> local_tips;
  for (int k = 0; k < 3; ++k) local_tips[k] = rotation.transpose() * (tips[k] - hand.translation());
  const Matrix9d grasp = graspMatrix(local_tips);  // G in H (eqs. 24-25)

  jacobian.setZero();
  for (int k = 0; k < 3; ++k) {
    model::framePositionJacobian(model_, data, tip_frames_[k], points_[k], tip_jacobian_);
    for (const int joint : finger_joints_[k]) {
      // A column of ^H J'_H (the finger's own block), then of ^H J_H = G ^H J'_H (eq. 25) …
      const Eigen::Vector3d local_column = rotation.transpose() * tip_jacobian_.col(joint);
      const Eigen::Matrix<double, 9, 1> object_column = grasp.middleCols<3>(3 * k) * local_column;
      // … in the base frame by eq. 26 (read as blockdiag(R, R, I), see the header).
      jacobian.col(joint).head<3>() = rotation * object_column.head<3>();
      jacobian.col(joint).segment<3>(3) = rotation * object_column.segment<3>(3);
      jacobian.col(joint).tail<3>() = object_column.tail<3>();
    }
  }
  // J_Pf = [J_Pv − P_X J_Pω; J_Pω] with P_X = [c − o_H]×; the arm's d rows stay 0.
  model::frameJacobian(model_, data, hand_frame_, hand_jacobian_);
  const Eigen::Matrix3d object_offset = skew(object.translation() - hand.translation());
  for (const int joint : arm_) {
    jacobian.col(joint).head<3>() =
        hand_jacobian_.col(joint).head<3>() - object_offset * hand_jacobian_.col(joint).tail<3>();
    jacobian.col(joint).segment<3>(3) = hand_jacobian_.col(joint).tail<3>();
  }
}

double WholeHandTask::valueNorm(const model::Data& data) const { return objectPose(data).translation().norm(); }

void WholeHandTask::valueAt(const model::Data& data, Target& target) const {
  const std::array<Eigen::Vector3d, 3> tips = fingertips(data);
  target.pose = triangleFrame(tips);
  target.distances = triangleSides(tips);
}

double WholeHandTask::positionError(const Eigen::Ref<const Eigen::VectorXd>& error) const {
  return std::sqrt(error.head<3>().squaredNorm() + error.tail<3>().squaredNorm());
}

bool WholeHandTask::withinReach(const Target& target, double tolerance, std::string& why) const {
  const Eigen::Vector3d& d = target.distances;
  if (!d.allFinite() || (d.array() <= 0).any() || d[0] > d[1] + d[2] || d[1] > d[2] + d[0] || d[2] > d[0] + d[1]) {
    std::ostringstream message;
    message << "the fingertip distances (" << d.transpose() << ") m are not the sides of a triangle";
    why = message.str();
    return false;
  }
  // Each fingertip lies in its sphere (all centred on the arm's first joint), so their centroid lies in
  // the largest one.
  std::string reason;
  for (const ReachSphere& sphere : reach_) {
    if (sphere.contains(target.pose.translation(), tolerance, reason)) return true;
  }
  why = "the object position: " + reason;
  return false;
}

}  // namespace handarm::ik
