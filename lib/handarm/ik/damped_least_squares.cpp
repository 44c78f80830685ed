#include "handarm/ik/damped_least_squares.hpp"

#include <stdexcept>

namespace handarm::ik {

DampedLeastSquares::DampedLeastSquares(const model::Model& model, int task_dimension, DampedLeastSquaresOptions options)
    : Solver(model, task_dimension),
      options_(options),
      task_side_(task_dimension <= model.nq()),
      normal_(task_side_ ? task_dimension : model.nq(), task_side_ ? task_dimension : model.nq()),
      llt_(normal_.rows()),
      rhs_(normal_.rows()) {
  if (!(options_.damping > 0) || !(options_.min_damping > 0)) {
    throw std::invalid_argument("damped least squares: damping and min_damping must be positive");
  }
}

void DampedLeastSquares::computeStep(const StepInput& input, Eigen::Ref<Eigen::VectorXd> dq) {
  const Eigen::MatrixXd& j = input.jacobian;
  const double lambda_squared = options_.adaptive ? options_.min_damping * options_.min_damping +
                                                        options_.error_weight * input.error.squaredNorm()
                                                  : options_.damping * options_.damping;
  if (task_side_) {
    normal_.noalias() = j * j.transpose();
    normal_.diagonal().array() += lambda_squared;
    llt_.compute(normal_);
    rhs_ = llt_.solve(input.error);
    dq.noalias() = j.transpose() * rhs_;
  } else {
    normal_.noalias() = j.transpose() * j;  // (JᵀJ + λ²I)⁻¹ Jᵀ e, the same step for tall J
    normal_.diagonal().array() += lambda_squared;
    llt_.compute(normal_);
    rhs_.noalias() = j.transpose() * input.error;
    dq = llt_.solve(rhs_);
  }
}

}  // namespace handarm::ik
