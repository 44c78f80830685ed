#include "handarm/ik/jt_msdls.hpp"

#include <cmath>
#include <stdexcept>

#include "handarm/ik/sdls.hpp"

namespace handarm::ik {

JtMsdls::JtMsdls(const model::Model& model, int task_dimension, JtMsdlsOptions options)
    : Solver(model, task_dimension),
      options_(options),
      increment_(task_dimension, model.nq(), options.max_joint_step, options.dx_allowable, options.increment_evaluation,
                 options.singular_threshold),
      svd_(task_dimension, model.nq(), Eigen::ComputeThinU | Eigen::ComputeThinV),
      dx_(task_dimension),
      rho_(model.nq()),
      phi_(model.nq()),
      jjt_dx_(task_dimension),
      jt_dx_(model.nq()) {
  if (!(options_.max_joint_step > 0) || !(options_.dx_allowable > 0) || !(options_.exponent > 0)) {
    throw std::invalid_argument("jt-msdls: max_joint_step, dx_allowable and exponent must be positive");
  }
}

// Algorithm 1, one pass of its loop body. The paper's loop (lines 7-33) advances x_current with the
// linear model (line 32); here the solve loop re-evaluates the forward kinematics instead, so that the
// iterations converge to the real goal.
void JtMsdls::computeStep(const StepInput& input, Eigen::Ref<Eigen::VectorXd> dq) {
  const Eigen::MatrixXd& j = input.jacobian;
  svd_.compute(j);
  const Eigen::VectorXd& sigma = svd_.singularValues();
  // Lines 1-5: κ, Δx_max of eq. 7, clamped to Δx_allowable (every step, or once per descent).
  const double dx_max = increment_.fromSingularValues(sigma, input.q.norm(), input.task_value_norm);
  // Lines 6-10: Δx = x_goal − x_current, clamped to Δx_max.
  dx_ = input.error;
  clampNorm(dx_, dx_max);
  // Line 11: ρ_j = ‖∂x/∂q_j‖.
  rho_ = j.colwise().norm().transpose();
  // Line 12 (eq. 13): α = ⟨Δx, J Jᵀ Δx⟩ / ⟨J Jᵀ Δx, J Jᵀ Δx⟩.
  jt_dx_.noalias() = j.transpose() * dx_;
  jjt_dx_.noalias() = j * jt_dx_;
  const double alpha = dx_.dot(jjt_dx_) / std::max(jjt_dx_.squaredNorm(), 1e-300);
  dq.setZero();
  const double cutoff = options_.singular_threshold * (sigma.size() ? sigma[0] : 0.0);
  for (Eigen::Index i = 0; i < sigma.size(); ++i) {  // lines 13-27, i = 1..r
    if (!(sigma[i] > cutoff)) continue;
    const double n_i = dx_.dot(svd_.matrixU().col(i));  // line 14
    // Lines 15-16: M_i = α N_i σ_i Σ_j |v_ji| ρ_j, D_i = N_i / M_i; N_i cancels, which keeps D_i defined
    // when Δx ⟂ u_i (that component is zero then anyway).
    const double spread = alpha * sigma[i] * svd_.matrixV().col(i).cwiseAbs().dot(rho_);
    const double d_i = spread > 0 ? 1.0 / spread : std::numeric_limits<double>::infinity();
    // Lines 17-21: damp when D_i ≤ 1. (Eq. 19 prints the opposite inequality; Algorithm 1's is the one
    // that damps the components that would overshoot.)
    const double gamma_i =
        d_i <= 1.0 ? std::pow(d_i, options_.exponent) * options_.max_joint_step : options_.max_joint_step;
    // Line 22: φ_i = σ_i N_i v_i, the i-th singular component of Jᵀ Δx. We scale it by α as the JT step
    // of eq. 13 is: line 15 predicts the motion of the α-scaled step, and without α the step would be
    // 1/α (≈ 1/σ², hundreds of times for a finger) shorter than the Δx it is meant to produce.
    phi_ = (alpha * sigma[i] * n_i) * svd_.matrixV().col(i);
    clampMaxAbs(phi_, gamma_i);  // lines 23-26
    dq += phi_;                  // line 28
  }
  clampNorm(dq, options_.max_joint_step);  // lines 29-31
}

}  // namespace handarm::ik
