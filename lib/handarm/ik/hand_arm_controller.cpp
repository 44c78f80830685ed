#include "handarm/ik/hand_arm_controller.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "handarm/model/joint_inertia.hpp"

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
      weighted_(task.dimension(), model.nq()),
      q_(model.nq()),
      step_(model.nq()),
      hand_q_(partition.handSize()),
      hand_demand_(partition.handSize()) {}

ControlStatus HandArmController::status() const { return {phaseName(schedule_.phase()), schedule_.gains()}; }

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
  // e (eq. 5) and J_S (eq. 12); the solver sees √K_E e and √K_E J, so that its Jᵀ e is J_Sᵀ K_E e (eq. 9).
  weighted_.evaluate(task_, data_, target);
  jacobian_transpose_.computeStep(weighted_.stepInput(q_), step_);
  step_ /= period_;  // the solver returns T q̇_A (eqs. 10, 11)

  const std::vector<int>& hand = redundancy_.partition().hand();
  for (size_t k = 0; k < hand.size(); ++k) hand_q_[static_cast<Eigen::Index>(k)] = q_[hand[k]];
  if (!hand_reference_given_ && !hand_reference_set_) {
    redundancy_.setHandReference(hand_q_);  // q_Fd: the hand's initial posture (Fig. 8 restores it)
    hand_reference_set_ = true;
  }
  if (schedule_.needsAccelerationLimits()) {  // q̈_max = effort / M_ii at the first posture (once per schedule)
    for (size_t k = 0; k < hand.size(); ++k) {
      const double inertia = model::jointAxisInertia(model_, data_, hand[k]);
      if (!(inertia > 0)) {
        throw std::invalid_argument("hand-arm controller: joint '" + model_.jointName(hand[k]) +
                                    "' moves no inertia (no <inertial> beyond it): give the schedule's "
                                    "acceleration_limit");
      }
      hand_demand_[static_cast<Eigen::Index>(k)] = model_.limits(hand[k]).effort / inertia;
    }
    schedule_.setAccelerationLimits(hand_demand_);
  }
  redundancy_.update(weighted_.jacobian(), step_, q_);
  phase_switched_ = schedule_.update(time, q_, weighted_.error().norm(), redundancy_.handReference());
  velocity_scale_ = redundancy_.combine(schedule_.gains(), qdot);
  if (!schedule_.watchesDemand()) return;
  // The dynamic rule: what this step asks of the hand, before the velocity limit scales it.
  for (size_t k = 0; k < hand.size(); ++k) hand_demand_[static_cast<Eigen::Index>(k)] = qdot[hand[k]] / velocity_scale_;
  if (schedule_.checkDemand(time, hand_demand_, period_)) {
    phase_switched_ = true;
    velocity_scale_ = redundancy_.combine(schedule_.gains(), qdot);
  }
}

}  // namespace handarm::ik
