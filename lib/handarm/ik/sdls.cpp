#include "handarm/ik/sdls.hpp"

#include <cmath>
#include <stdexcept>

namespace handarm::ik {

void clampMaxAbs(Eigen::Ref<Eigen::VectorXd> v, double bound) {
  const double largest = v.cwiseAbs().maxCoeff();
  if (largest > bound) v *= bound / largest;
}

void clampNorm(Eigen::Ref<Eigen::VectorXd> v, double bound) {
  const double norm = v.norm();
  if (norm > bound) v *= bound / norm;
}

double blockNormSum(const Eigen::Ref<const Eigen::VectorXd>& v) {
  double sum = 0.0;
  for (Eigen::Index start = 0; start < v.size(); start += 3)
    sum += v.segment(start, std::min<Eigen::Index>(3, v.size() - start)).norm();
  return sum;
}

Sdls::Sdls(const model::Model& model, int task_dimension, SdlsOptions options)
    : Solver(model, task_dimension),
      clamped_error_(task_dimension),
      options_(options),
      svd_(task_dimension, model.nq(), Eigen::ComputeThinU | Eigen::ComputeThinV),
      rho_(model.nq()),
      phi_(model.nq()) {
  if (!(options_.gamma_max > 0)) throw std::invalid_argument("sdls: gamma_max must be positive");
}

void Sdls::computeStep(const StepInput& input, Eigen::Ref<Eigen::VectorXd> dq) {
  clamped_error_ = input.error;
  clampNorm(clamped_error_, options_.max_error_norm);
  decompose(input.jacobian);
  selectivelyDampedStep(input.jacobian, clamped_error_, options_.gamma_max, dq);
}

void Sdls::selectivelyDampedStep(const Eigen::MatrixXd& jacobian, const Eigen::VectorXd& error, double gamma_max,
                                 Eigen::Ref<Eigen::VectorXd> dq) {
  const Eigen::VectorXd& sigma = svd_.singularValues();
  const Eigen::MatrixXd& u = svd_.matrixU();
  const Eigen::MatrixXd& v = svd_.matrixV();
  // ρ_j = Σ_l ‖∂s_l/∂θ_j‖: how far joint j moves the end effectors per radian.
  for (Eigen::Index j = 0; j < jacobian.cols(); ++j) rho_[j] = blockNormSum(jacobian.col(j));
  dq.setZero();
  const double cutoff = options_.singular_threshold * (sigma.size() ? sigma[0] : 0.0);
  for (Eigen::Index i = 0; i < sigma.size(); ++i) {
    if (!(sigma[i] > cutoff)) continue;
    const double alpha = u.col(i).dot(error);                   // α_i = u_iᵀ e
    const double n = blockNormSum(u.col(i));                    // N_i = Σ_l ‖u_{l,i}‖
    const double m = v.col(i).cwiseAbs().dot(rho_) / sigma[i];  // M_i = σ_i⁻¹ Σ_j |v_{j,i}| ρ_j
    const double gamma = std::min(1.0, n / m) * gamma_max;      // γ_i = min(1, N_i / M_i) γ_max
    phi_ = (alpha / sigma[i]) * v.col(i);                       // φ_i = σ_i⁻¹ α_i v_i
    clampMaxAbs(phi_, gamma);
    dq += phi_;
  }
  clampMaxAbs(dq, gamma_max);
}

}  // namespace handarm::ik
