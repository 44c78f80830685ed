#include "handarm/ik/hand_arm_controller.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace handarm::ik {
namespace {

JacobianTransposeOptions withPeriod(JacobianTransposeOptions options, double period) {
  if (!(period > 0) || !std::isfinite(period)) {
    std::ostringstream message;
    message << "hand-arm controller: period = " << period << " must be positive";
    throw std::invalid_argument(message.str());
  }
  options.period = period;
  return options;
}

}  // namespace

HandArmController::HandArmController(const model::Model& model, const Task& task, const JointPartition& partition,
                                     HandArmControllerOptions options)
    : model_(model),
      task_(task),
      period_(options.period),
      hand_reference_given_(options.redundancy.hand_reference.size() != 0),
      data_(model),
      jacobian_transpose_(model, task.dimension(), withPeriod(options.jacobian_transpose, options.period)),
      redundancy_(model, partition, task.dimension(), options.redundancy),
      schedule_(model, partition, options.schedule),
      q_(model.nq()),
      raw_error_(task.dimension()),
      weighted_error_(task.dimension()),
      sqrt_weights_(task.weights().cwiseSqrt()),
      velocity_(Eigen::VectorXd::Zero(task.dimension())),
      step_(model.nq()),
      hand_q_(partition.handSize()),
      jacobian_(task.dimension(), model.nq()),
      weighted_jacobian_(task.dimension(), model.nq()) {}

void HandArmController::reset() {
  schedule_.reset();
  hand_reference_set_ = false;
}

void HandArmController::step(double time, const Eigen::Ref<const Eigen::VectorXd>& q, const Target& target,
                             Eigen::Ref<Eigen::VectorXd> qdot) {
  if (!target.pose.matrix().allFinite() || !target.distances.allFinite() || !target.velocity.allFinite()) {
    throw std::invalid_argument("hand-arm controller: the target (pose, distances or velocity) is not finite");
  }
  q_ = q;  // (checked by forwardKinematics: size and finiteness)
  model::forwardKinematics(model_, data_, q_);
  task_.evaluate(data_, target, raw_error_, jacobian_);  // e (eq. 5) and J_S (eq. 12)

  // The solver sees √K_E e and √K_E J, so that its Jᵀ e is J_Sᵀ K_E e (eq. 9).
  weighted_error_ = sqrt_weights_.cwiseProduct(raw_error_);
  weighted_jacobian_ = jacobian_;
  weighted_jacobian_.array().colwise() *= sqrt_weights_.array();
  if (target.velocity.size() == task_.dimension()) {
    velocity_ = sqrt_weights_.cwiseProduct(target.velocity);
  } else {
    velocity_.setZero();
  }
  jacobian_transpose_.computeStep(StepInput{q_, weighted_error_, weighted_jacobian_, velocity_, task_.valueNorm(data_)},
                                  step_);
  step_ /= period_;  // the solver returns T q̇_A (eqs. 10, 11)

  const std::vector<int>& hand = redundancy_.partition().hand();
  for (size_t k = 0; k < hand.size(); ++k) hand_q_[static_cast<Eigen::Index>(k)] = q_[hand[k]];
  if (!hand_reference_given_ && !hand_reference_set_) {
    redundancy_.setHandReference(hand_q_);  // q_Fd: the hand's initial posture (Fig. 8 restores it)
    hand_reference_set_ = true;
  }
  redundancy_.update(jacobian_, step_, q_);
  phase_switched_ = schedule_.update(time, q_, raw_error_.norm(), redundancy_.handReference());
  velocity_scale_ = redundancy_.combine(schedule_.gains(), qdot);
}

}  // namespace handarm::ik
