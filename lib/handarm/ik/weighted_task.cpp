#include "handarm/ik/weighted_task.hpp"

#include "handarm/ik/solver.hpp"

namespace handarm::ik {

WeightedTask::WeightedTask(int task_dimension, int nq)
    : error_(task_dimension),
      sqrt_weights_(task_dimension),
      weighted_error_(task_dimension),
      weighted_velocity_(task_dimension),
      jacobian_(task_dimension, nq),
      weighted_jacobian_(task_dimension, nq) {}

void WeightedTask::evaluate(const Task& task, const model::Data& data, const Target& target) {
  task.evaluate(data, target, error_, jacobian_);
  if ((task.weights().array() == 1.0).all()) {
    // K_E = I (the default): the same values as the products by √1 = 1, without them.
    sqrt_weights_.setOnes();
    weighted_error_ = error_;
    weighted_jacobian_ = jacobian_;
  } else {
    sqrt_weights_ = task.weights().cwiseSqrt();
    weighted_error_ = sqrt_weights_.cwiseProduct(error_);
    weighted_jacobian_ = (jacobian_.array().colwise() * sqrt_weights_.array()).matrix();
  }
  if (target.velocity.size() == error_.size()) {
    weighted_velocity_ = sqrt_weights_.cwiseProduct(target.velocity);
  } else {
    weighted_velocity_.setZero();
  }
  value_norm_ = task.valueNorm(data);
}

StepInput WeightedTask::stepInput(const Eigen::VectorXd& q) const {
  return StepInput{q, weighted_error_, weighted_jacobian_, weighted_velocity_, value_norm_};
}

}  // namespace handarm::ik
