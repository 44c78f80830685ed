#include "handarm/ik/hand_arm.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace handarm::ik {
namespace {

std::string sizeMismatch(const char* what, Eigen::Index expected, Eigen::Index got) {
  std::ostringstream message;
  message << "hand-arm redundancy: " << what << " has size " << got << ", expected " << expected;
  return message.str();
}

void gatherColumns(const Eigen::Ref<const Eigen::MatrixXd>& full, const std::vector<int>& columns,
                   Eigen::MatrixXd& out) {
  for (size_t k = 0; k < columns.size(); ++k) out.col(static_cast<Eigen::Index>(k)) = full.col(columns[k]);
}

std::vector<std::string> jointNames(const model::Model& model) {
  std::vector<std::string> names;
  for (int i = 0; i < model.nq(); ++i) names.push_back(model.jointName(i));
  return names;
}

}  // namespace

JointPartition::JointPartition(const model::Model& model, const std::string& arm_group, const std::string& hand_group)
    : JointPartition(model.nq(), model.group(arm_group), model.group(hand_group), jointNames(model)) {}

JointPartition::JointPartition(int nq, std::vector<int> arm, std::vector<int> hand,
                               const std::vector<std::string>& joint_names)
    : nq_(nq), arm_(std::move(arm)), hand_(std::move(hand)) {
  const auto joint = [&](int index) {
    return index < static_cast<int>(joint_names.size()) ? "joint '" + joint_names[index] + "'"
                                                        : "joint " + std::to_string(index);
  };
  if (arm_.empty() || hand_.empty()) {
    throw std::invalid_argument(std::string("joint partition: the ") + (arm_.empty() ? "arm" : "hand") +
                                " group is empty");
  }
  std::vector<int> owner(static_cast<size_t>(std::max(nq, 0)), -1);  // 0 arm, 1 hand
  const std::vector<int>* sides[2] = {&arm_, &hand_};
  const char* names[2] = {"arm", "hand"};
  for (int side = 0; side < 2; ++side) {
    for (const int index : *sides[side]) {
      if (index < 0 || index >= nq) {
        throw std::invalid_argument(std::string("joint partition: ") + names[side] + " joint index " +
                                    std::to_string(index) + " is outside 0.." + std::to_string(nq - 1));
      }
      if (owner[index] != -1) {
        throw std::invalid_argument("joint partition: " + joint(index) + " is in the " + names[owner[index]] +
                                    " group and again in the " + names[side] + " group");
      }
      owner[index] = side;
    }
  }
  for (int index = 0; index < nq; ++index) {
    if (owner[index] == -1) {
      throw std::invalid_argument("joint partition: " + joint(index) + " is in neither the arm nor the hand group");
    }
  }
}

HandArmRedundancy::HandArmRedundancy(const model::Model& model, JointPartition partition, int task_dimension,
                                     HandArmOptions options)
    : model_(model),
      partition_(std::move(partition)),
      task_dimension_(task_dimension),
      options_(std::move(options)),
      arm_solver_(task_dimension, partition_.armSize()),
      hand_solver_(task_dimension, partition_.handSize()),
      arm_jacobian_(task_dimension, partition_.armSize()),
      hand_jacobian_(task_dimension, partition_.handSize()),
      qdot_a_(Eigen::VectorXd::Zero(model.nq())),
      hand_only_(Eigen::VectorXd::Zero(model.nq())),
      arm_only_(Eigen::VectorXd::Zero(model.nq())),
      restoring_(Eigen::VectorXd::Zero(model.nq())),
      task_motion_(task_dimension),
      arm_velocity_(partition_.armSize()),
      hand_velocity_(partition_.handSize()),
      remainder_(task_dimension),
      hand_remainder_(Eigen::VectorXd::Zero(partition_.handSize())) {
  if (partition_.nq() != model.nq()) {
    throw std::invalid_argument(sizeMismatch("the joint partition", model.nq(), partition_.nq()));
  }
  const int n_hand = partition_.handSize();
  if (options_.restoring_gain.size() == 0) options_.restoring_gain = Eigen::VectorXd::Ones(n_hand);
  if (options_.restoring_gain.size() != n_hand) {
    throw std::invalid_argument(sizeMismatch("restoring_gain (K of eq. 19)", n_hand, options_.restoring_gain.size()));
  }
  for (int i = 0; i < n_hand; ++i) {
    if (!(options_.restoring_gain[i] >= 0) || !std::isfinite(options_.restoring_gain[i])) {
      throw std::invalid_argument("hand-arm redundancy: restoring_gain[" + std::to_string(i) +
                                  "] = " + std::to_string(options_.restoring_gain[i]) + " must be finite and >= 0");
    }
  }
  if (options_.hand_reference.size() == 0) {
    options_.hand_reference = Eigen::VectorXd::Zero(n_hand);
  } else {
    setHandReference(options_.hand_reference);
  }
}

void HandArmRedundancy::setHandReference(const Eigen::Ref<const Eigen::VectorXd>& hand_reference) {
  if (hand_reference.size() != partition_.handSize()) {
    throw std::invalid_argument(sizeMismatch("hand_reference (q_Fd)", partition_.handSize(), hand_reference.size()));
  }
  if (!hand_reference.allFinite())
    throw std::invalid_argument("hand-arm redundancy: hand_reference (q_Fd) is not finite");
  options_.hand_reference = hand_reference;
}

void HandArmRedundancy::update(const Eigen::Ref<const Eigen::MatrixXd>& task_jacobian,
                               const Eigen::Ref<const Eigen::VectorXd>& qdot_a,
                               const Eigen::Ref<const Eigen::VectorXd>& q) {
  if (task_jacobian.rows() != task_dimension_ || task_jacobian.cols() != model_.nq()) {
    throw std::invalid_argument("hand-arm redundancy: task Jacobian is " + std::to_string(task_jacobian.rows()) +
                                " x " + std::to_string(task_jacobian.cols()) + ", expected " +
                                std::to_string(task_dimension_) + " x " + std::to_string(model_.nq()));
  }
  if (qdot_a.size() != model_.nq()) throw std::invalid_argument(sizeMismatch("qdot_a", model_.nq(), qdot_a.size()));
  if (q.size() != model_.nq()) throw std::invalid_argument(sizeMismatch("q", model_.nq(), q.size()));
  if (!task_jacobian.allFinite()) throw std::invalid_argument("hand-arm redundancy: the task Jacobian is not finite");
  if (!qdot_a.allFinite()) throw std::invalid_argument("hand-arm redundancy: qdot_a is not finite");
  if (!q.allFinite()) throw std::invalid_argument("hand-arm redundancy: q is not finite");

  const std::vector<int>& arm = partition_.arm();
  const std::vector<int>& hand = partition_.hand();
  qdot_a_ = qdot_a;
  gatherColumns(task_jacobian, arm, arm_jacobian_);
  gatherColumns(task_jacobian, hand, hand_jacobian_);
  arm_solver_.compute(arm_jacobian_);
  hand_solver_.compute(hand_jacobian_);

  // Eq. 15: q̇_N1 = [−q̇_PA; J_F⁺ J_P q̇_PA] (P_F = [[−I_p, 0], [J_F⁺ J_P, 0]]): the finger takes over
  // the task motion the arm would have made.
  for (size_t k = 0; k < arm.size(); ++k) arm_velocity_[static_cast<Eigen::Index>(k)] = qdot_a_[arm[k]];
  task_motion_.noalias() = arm_jacobian_ * arm_velocity_;
  hand_solver_.solve(task_motion_, hand_velocity_);
  for (size_t k = 0; k < arm.size(); ++k) hand_only_[arm[k]] = -qdot_a_[arm[k]];
  for (size_t k = 0; k < hand.size(); ++k) hand_only_[hand[k]] = hand_velocity_[static_cast<Eigen::Index>(k)];

  // Eq. 18: q̇_N2 = [J_P⁺ J_F q̇_FA; −q̇_FA] (P_P = [[0, J_P⁺ J_F], [0, −I_f]]): the arm takes over the
  // finger's task motion.
  for (size_t k = 0; k < hand.size(); ++k) hand_velocity_[static_cast<Eigen::Index>(k)] = qdot_a_[hand[k]];
  task_motion_.noalias() = hand_jacobian_ * hand_velocity_;
  arm_solver_.solve(task_motion_, arm_velocity_);
  for (size_t k = 0; k < arm.size(); ++k) arm_only_[arm[k]] = arm_velocity_[static_cast<Eigen::Index>(k)];
  for (size_t k = 0; k < hand.size(); ++k) arm_only_[hand[k]] = -qdot_a_[hand[k]];
  if (options_.hand_keeps_remainder) {
    const Eigen::VectorXd& kept = handRemainder();
    for (size_t k = 0; k < hand.size(); ++k) arm_only_[hand[k]] += kept[static_cast<Eigen::Index>(k)];
  }

  // Eq. 19: q̇_N3 = −P_P [·; K (q_Fd − q_F)] = [−J_P⁺ J_F K (q_Fd − q_F); K (q_Fd − q_F)]. The memo's
  // sign makes the finger move towards q_Fd (q̇_FN = +K (q_Fd − q_F)) while the arm compensates.
  for (size_t k = 0; k < hand.size(); ++k) {
    const auto i = static_cast<Eigen::Index>(k);
    hand_velocity_[i] = options_.restoring_gain[i] * (options_.hand_reference[i] - q[hand[k]]);
  }
  task_motion_.noalias() = hand_jacobian_ * hand_velocity_;
  arm_solver_.solve(task_motion_, arm_velocity_);
  for (size_t k = 0; k < arm.size(); ++k) restoring_[arm[k]] = -arm_velocity_[static_cast<Eigen::Index>(k)];
  for (size_t k = 0; k < hand.size(); ++k) restoring_[hand[k]] = hand_velocity_[static_cast<Eigen::Index>(k)];
  if (options_.hand_keeps_remainder) {  // the hand restores only as far as the arm can compensate
    const Eigen::VectorXd& kept = handRemainder();
    for (size_t k = 0; k < hand.size(); ++k) restoring_[hand[k]] -= kept[static_cast<Eigen::Index>(k)];
  }
}

const Eigen::VectorXd& HandArmRedundancy::handRemainder() {
  remainder_ = task_motion_;
  remainder_.noalias() -= arm_jacobian_ * arm_velocity_;  // (I − J_P J_P⁺) J_F q̇_F
  hand_solver_.solve(remainder_, hand_remainder_);
  return hand_remainder_;
}

double HandArmRedundancy::combine(const HandArmGains& gains, Eigen::Ref<Eigen::VectorXd> qdot) const {
  if (qdot.size() != model_.nq()) throw std::invalid_argument(sizeMismatch("qdot", model_.nq(), qdot.size()));
  const double alphas[3] = {gains.alpha1, gains.alpha2, gains.alpha3};
  for (int i = 0; i < 3; ++i) {
    if (!(alphas[i] >= 0.0 && alphas[i] <= 1.0)) {
      throw std::invalid_argument("hand-arm redundancy: alpha" + std::to_string(i + 1) + " = " +
                                  std::to_string(alphas[i]) + " is outside [0, 1]");
    }
  }
  // §4.4: q̇_S = q̇_A + α1 q̇_N1 + α2 q̇_N2 + α3 q̇_N3. With α1 = 1 the arm entries are q̇_PA − q̇_PA = 0
  // exactly (and likewise the hand's with α2 = 1), as long as the other terms' gains are 0.
  qdot = qdot_a_ + gains.alpha1 * hand_only_ + gains.alpha2 * arm_only_ + gains.alpha3 * restoring_;
  if (!options_.limit_velocity) return 1.0;
  double scale = 1.0;
  const Eigen::VectorXd& limits = model_.velocityLimits();
  for (int i = 0; i < model_.nq(); ++i) {
    const double speed = std::abs(qdot[i]);
    if (speed > limits[i]) scale = std::min(scale, limits[i] / speed);
  }
  qdot *= scale;
  return scale;
}

}  // namespace handarm::ik
