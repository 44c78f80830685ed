// The memo's whole-hand task (§4.6, eqs. 23-26): a rigid object held by three fingertips without slip.
//   x(q) = [f(q); d(q)] ∈ R⁹ (eq. 23): the object pose (6) and the fingertip distances d12, d23, d31 (3).
//
// Object pose (our choice; the memo leaves it to the grasp): the frame of the grasp triangle p1 p2 p3
// (fingertip points, base frame) — origin at the centroid c = (p1 + p2 + p3)/3, axes e1 along p2 − p1,
// e3 along the normal (p2 − p1) × (p3 − p1), e2 = e3 × e1. For a rigid grasp it moves with the object.
// The error is e = [c_d − c; log(R_d Rᵀ) (rotation vector); d_d − d], as in PoseTask.
//
// Jacobian, in the memo's grasp-matrix formulation:
//   G (9 × 9, eqs. 24-25, hand frame H): [v_o; ω_o; ḋ] = G ẋ_f for the fingertip velocities ẋ_f. Its
//     rows are the derivatives of our object frame: v_o = (ṗ1 + ṗ2 + ṗ3)/3, ω_o from the triangle's
//     edges, ḋ_ij = u_ijᵀ (ṗ_i − ṗ_j). (The memo's ẋ_f = G⁻¹ ẋ_o; G is invertible for a non-degenerate
//     triangle, but only G itself is needed.)
//   ^H J_H = G ^H J'_H (eq. 25), J'_H = blockdiag(^H J_1, ^H J_2, ^H J_3) the fingertip Jacobians over
//     each finger's joints in H.
//   ^B J_H = blockdiag(R, R, I) ^H J_H (eq. 26, R = ^B R_H). Reading of eq. 26: its R P_O⊗ block turns a
//     twist referred to H's origin into one referred to the object; our G already refers the twist to
//     the object origin, so that block is 0. Its third block R acts on distances, which are invariant
//     under rotation: we use I. (The finite-difference test in tests/test_whole_hand.cpp would catch a
//     wrong block.)
//   J_Pf = [J_Pv − P_X J_Pω; J_Pω] for the arm (§4.6), with J_Pv, J_Pω the geometric Jacobian of H's
//     origin over the arm joints and P_X = [c − o_H]× (P_X v = (c − o_H) × v), so J_Pv − P_X J_Pω is
//     the velocity of the object origin carried rigidly by the hand. The arm cannot change d: its d rows
//     are 0.
//   J_S = [[J_Pf, J_Hf], [0, J_Hd]] (9 × nq; 9 × 15 for Puma + hand). Joints in neither the arm nor a
//   finger get zero columns.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "handarm/ik/task.hpp"

namespace handarm::ik {

struct GraspFinger {
  std::string group;                                // the finger's joint group, e.g. "finger1"
  std::string tip_frame;                            // the frame holding the contact point, e.g. "f1_tip"
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // the contact point in the tip frame
};

using Matrix9d = Eigen::Matrix<double, 9, 9>;

class WholeHandTask : public Task {
 public:
  // `hand_frame` is the memo's H (the palm), moved by the arm group only; each finger's joints move
  // only its own tip and not H.
  WholeHandTask(const model::Model& model, const std::string& arm_group, const std::string& hand_frame,
                const std::array<GraspFinger, 3>& fingers);

  int dimension() const override { return 9; }
  void evaluate(const model::Data& data, const Target& target, Eigen::Ref<Eigen::VectorXd> error,
                Eigen::Ref<Eigen::MatrixXd> jacobian) const override;
  double valueNorm(const model::Data& data) const override;
  void valueAt(const model::Data& data, Target& target) const override;  // object pose and distances
  // Translational size: the object position error and the distance errors together (all in m).
  double positionError(const Eigen::Ref<const Eigen::VectorXd>& error) const override;
  double orientationError(const Eigen::Ref<const Eigen::VectorXd>& error) const override {
    return error.segment<3>(3).norm();
  }
  // False when the object position is outside every fingertip's reach sphere, or the distances are not
  // the sides of a triangle (positive, each at most the sum of the others).
  bool withinReach(const Target& target, double tolerance, std::string& why) const override;

  // x(q) of eq. 23 at the data: the object pose and the distances.
  Eigen::Isometry3d objectPose(const model::Data& data) const;
  Eigen::Vector3d distances(const model::Data& data) const;
  // G of eqs. 24-25 for fingertip positions given in the hand frame.
  static Matrix9d graspMatrix(const std::array<Eigen::Vector3d, 3>& fingertips);

  const std::vector<int>& armJoints() const { return arm_; }
  const std::vector<int>& handJoints() const { return hand_; }  // finger 1, then 2, then 3

 private:
  std::array<Eigen::Vector3d, 3> fingertips(const model::Data& data) const;

  const model::Model& model_;
  int hand_frame_;
  std::array<int, 3> tip_frames_;
  std::array<Eigen::Vector3d, 3> points_;
  std::array<std::vector<int>, 3> finger_joints_;
  std::vector<int> arm_, hand_;
  std::array<ReachSphere, 3> reach_;
  // Workspaces of evaluate() (const in the Task interface): one evaluation at a time per task object.
  mutable Eigen::Matrix3Xd tip_jacobian_;
  mutable model::Matrix6Xd hand_jacobian_;
};

}  // namespace handarm::ik
