#include "handarm/ik/pseudoinverse.hpp"

#include <cmath>

namespace handarm::ik {

Pseudoinverse::Pseudoinverse(const model::Model& model, int task_dimension, PseudoinverseOptions options)
    : Solver(model, task_dimension),
      options_(std::move(options)),
      svd_(task_dimension, model.nq(), Eigen::ComputeThinU | Eigen::ComputeThinV),
      projected_(model.nq()),
      gradient_(model.nq()),
      coefficients_(std::min(task_dimension, model.nq())) {}

void Pseudoinverse::computeStep(const StepInput& input, Eigen::Ref<Eigen::VectorXd> dq) {
  svd_.compute(input.jacobian);
  const Eigen::VectorXd& sigma = svd_.singularValues();
  const double cutoff = options_.singular_threshold * (sigma.size() ? sigma[0] : 0.0);
  // J⁺ e = Σ_i (1/σ_i) v_i u_iᵀ e over the singular values above the cutoff (finger paper eq. 3).
  coefficients_.noalias() = svd_.matrixU().transpose() * input.error;
  for (Eigen::Index i = 0; i < sigma.size(); ++i)
    coefficients_[i] = sigma[i] > cutoff ? coefficients_[i] / sigma[i] : 0.0;
  dq.noalias() = svd_.matrixV() * coefficients_;
  if (options_.nullspace_gain == 0.0) return;
  if (options_.objective_gradient) {
    options_.objective_gradient(input.q, gradient_);
  } else {
    const model::Model& m = model();
    for (int i = 0; i < m.nq(); ++i) {
      const double range = m.upperLimits()[i] - m.lowerLimits()[i];
      gradient_[i] = std::isfinite(range) && range > 0
                         ? -(input.q[i] - 0.5 * (m.upperLimits()[i] + m.lowerLimits()[i])) / (range * range)
                         : 0.0;
    }
  }
  // (I − J⁺ J) ∇H = ∇H − V_r V_rᵀ ∇H over the retained singular directions.
  coefficients_.noalias() = svd_.matrixV().transpose() * gradient_;
  for (Eigen::Index i = 0; i < sigma.size(); ++i) {
    if (!(sigma[i] > cutoff)) coefficients_[i] = 0.0;
  }
  projected_ = gradient_;
  projected_.noalias() -= svd_.matrixV() * coefficients_;
  dq += options_.nullspace_gain * projected_;
}

}  // namespace handarm::ik
