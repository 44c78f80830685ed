// The memo's hand-arm redundancy (§4, Fig. 3): the joints split into the arm (subscript P) and the
// hand or one finger (F, H); three joint-velocity terms in Null(J_S) built from the Jacobian-transpose
// solution q̇_A = λ J_Sᵀ K_E e by non-orthogonal projectors:
//   q̇_N1 = P_F q̇_A              (eq. 15)  finger-only motion: the arm's velocities cancelled
//   q̇_N2 = P_P q̇_A              (eq. 18)  arm-only motion: the finger's velocities cancelled
//   q̇_N3 = −P_P K (q_Fd − q_F)  (eq. 19)  restoring the finger to q_Fd while the task is kept
// combined as q̇_S = q̇_A + α1 q̇_N1 + α2 q̇_N2 + α3 q̇_N3 (§4.4).
//
// Exactness (memo end of §4.3): P_F contains J_F⁺ J_P and P_P contains J_P⁺ J_F; a term lies in
// Null(J_S) — the task is tracked exactly — iff the motion to be compensated, J_B q̇_B, lies in
// Range(J_A). For the planar 2+2 robot and for Puma + one finger with a position task both ranges are
// the whole task space (away from singularities), so all three terms are in Null(J_S). For the 9-D
// whole-hand task, Range(J_P) has zero d rows: P_H (eq. 15 of §4.6.1) is exact, but P_P and the
// restoring term are exact only in the object rows, and their d rows are −J_Hd q̇_HA and J_Hd K δ —
// the memo's case 4.6.3 ("nothing can be done for ḋ"). We implement the memo's projectors as written.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "handarm/ik/minimum_norm.hpp"
#include "handarm/model/model.hpp"

namespace handarm::ik {

// Which joints are the arm and which the hand (or finger). The two index sets are disjoint and cover
// every joint of the model; they need not be contiguous or ordered in the model's joint vector.
class JointPartition {
 public:
  // From two of the model's joint groups, e.g. ("arm", "finger") or ("arm", "hand"); errors name the joints.
  JointPartition(const model::Model& model, const std::string& arm_group, const std::string& hand_group);
  // `joint_names` (one per joint, or none) name the joints in errors, else their indices do.
  JointPartition(int nq, std::vector<int> arm, std::vector<int> hand, const std::vector<std::string>& joint_names = {});

  int nq() const { return nq_; }
  const std::vector<int>& arm() const { return arm_; }
  const std::vector<int>& hand() const { return hand_; }
  int armSize() const { return static_cast<int>(arm_.size()); }
  int handSize() const { return static_cast<int>(hand_.size()); }

 private:
  int nq_;
  std::vector<int> arm_, hand_;
};

// The three gains of Fig. 3, 0 ≤ αi ≤ 1: α1 weighs q̇_N1 (finger only), α2 q̇_N2 (arm only), α3 q̇_N3
// (restoring).
struct HandArmGains {
  double alpha1 = 0.0;
  double alpha2 = 0.0;
  double alpha3 = 0.0;
};

struct HandArmOptions {
  // q_Fd of eq. 19, one value per hand joint (in the partition's hand order). Empty: set later with
  // setHandReference (the controller uses the initial configuration).
  Eigen::VectorXd hand_reference;
  // The diagonal of K in eq. 19 (1/s), one per hand joint. Empty: 1 for every joint.
  Eigen::VectorXd restoring_gain;
  // Scale q̇_S uniformly so that no joint exceeds the model's velocity limit (keeps its direction, so
  // the combination stays a task-space motion along J_S q̇_S, only slower).
  bool limit_velocity = false;
  // Memo §7, the wrist as part of the hand: "the 'arm' would have only the responsibility to position the
  // 'hand' in the work-space, while all the remaining actions would be executed by the 'hand'". In eqs. 18 and
  // 19 the hand then gives up to the arm only the task motion the arm can make, J_P J_P⁺ (J_F q̇_F), and keeps
  // the rest, J_F⁺ (I − J_P J_P⁺) J_F q̇_F: exact (in Null(J_S)) whenever the hand alone spans the task, as a
  // wrist + finger does a pose. false: eqs. 18 and 19 as written, exact only where Range(J_P) covers the hand's
  // motion.
  bool hand_keeps_remainder = false;
};

class HandArmRedundancy {
 public:
  HandArmRedundancy(const model::Model& model, JointPartition partition, int task_dimension,
                    HandArmOptions options = {});

  // q̇_N1, q̇_N2, q̇_N3 for the task Jacobian J_S (task_dimension × nq, columns over all joints, base
  // frame, unweighted), the Jacobian-transpose solution q̇_A and the configuration q (for q_F).
  void update(const Eigen::Ref<const Eigen::MatrixXd>& task_jacobian, const Eigen::Ref<const Eigen::VectorXd>& qdot_a,
              const Eigen::Ref<const Eigen::VectorXd>& q);

  const Eigen::VectorXd& qdotA() const { return qdot_a_; }
  const Eigen::VectorXd& handOnly() const { return hand_only_; }   // q̇_N1 = P_F q̇_A (eq. 15)
  const Eigen::VectorXd& armOnly() const { return arm_only_; }     // q̇_N2 = P_P q̇_A (eq. 18)
  const Eigen::VectorXd& restoring() const { return restoring_; }  // q̇_N3 = −P_P K (q_Fd − q_F) (eq. 19)

  // q̇_S = q̇_A + α1 q̇_N1 + α2 q̇_N2 + α3 q̇_N3 from the last update. Returns the uniform scale applied
  // for the velocity limits (1 when limit_velocity is off or no limit is exceeded).
  double combine(const HandArmGains& gains, Eigen::Ref<Eigen::VectorXd> qdot) const;

  void setHandReference(const Eigen::Ref<const Eigen::VectorXd>& hand_reference);
  const Eigen::VectorXd& handReference() const { return options_.hand_reference; }
  const JointPartition& partition() const { return partition_; }

 private:
  const model::Model& model_;
  JointPartition partition_;
  int task_dimension_;
  HandArmOptions options_;
  // J_F⁺ (task_motion_ − J_P arm_velocity_): the hand's share of the task motion the arm does not make.
  const Eigen::VectorXd& handRemainder();

  MinimumNormSolver arm_solver_, hand_solver_;    // J_P⁺ and J_F⁺
  Eigen::MatrixXd arm_jacobian_, hand_jacobian_;  // J_P, J_F: the columns of J_S
  Eigen::VectorXd qdot_a_, hand_only_, arm_only_, restoring_;
  Eigen::VectorXd task_motion_, arm_velocity_, hand_velocity_, remainder_, hand_remainder_;  // workspaces
};

}  // namespace handarm::ik
