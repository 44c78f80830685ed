#include "handarm/ik/jacobian_transpose.hpp"

#include <stdexcept>

namespace handarm::ik {
namespace {

constexpr double kTiny = 1e-300;

}  // namespace

JacobianTranspose::JacobianTranspose(const model::Model& model, int task_dimension, JacobianTransposeOptions options)
    : Solver(model, task_dimension),
      options_(std::move(options)),
      error_(task_dimension),
      tau_(model.nq()),
      direction_(model.nq()),
      task_motion_(task_dimension) {
  const int n = model.nq();
  if (options_.torque_limit.size() != 0 && options_.torque_limit.size() != n) {
    throw std::invalid_argument("jacobian transpose: torque_limit needs one value per joint (" + std::to_string(n) +
                                ")");
  }
  if (options_.gain_matrix.size() != 0 && (options_.gain_matrix.rows() != n || options_.gain_matrix.cols() != n)) {
    throw std::invalid_argument("jacobian transpose: gain_matrix must be " + std::to_string(n) + " x " +
                                std::to_string(n));
  }
  if (!(options_.lambda > 0) || !(options_.period > 0)) {
    throw std::invalid_argument("jacobian transpose: lambda and period must be positive");
  }
}

const char* JacobianTranspose::name() const {
  switch (options_.gain) {
    case JacobianTransposeOptions::Gain::kFixed: return "jt-fixed";
    case JacobianTransposeOptions::Gain::kAdaptive: return "jt";
    case JacobianTransposeOptions::Gain::kOptimalScale: return "jt-optimal";
  }
  return "jt";
}

void JacobianTranspose::computeStep(const StepInput& input, Eigen::Ref<Eigen::VectorXd> dq) {
  const Eigen::MatrixXd& j = input.jacobian;
  error_ = input.error;
  const double error_norm = error_.norm();
  if (error_norm > options_.max_error_norm) error_ *= options_.max_error_norm / error_norm;
  tau_.noalias() = j.transpose() * error_;  // τ = Jᵀ K_E e, the virtual joint torque of Fig. 1
  if (options_.gain_matrix.size() != 0) {
    direction_.noalias() = options_.gain_matrix * tau_;  // memo §7: q̇ = Λ Jᵀ K_E e
  } else if (options_.gain == JacobianTransposeOptions::Gain::kAdaptive && options_.torque_limit.size() != 0) {
    // S_n: scale down the joints whose τ exceeds its limit (eq. 11).
    direction_ = tau_.cwiseProduct((options_.torque_limit.array() / tau_.array().abs().max(kTiny)).min(1.0).matrix());
  } else {
    direction_ = tau_;
  }
  double gain = options_.lambda;
  if (options_.gain != JacobianTransposeOptions::Gain::kFixed) {
    // Memo eq. 11 (finger paper eq. 13 when S = I, K_E = I, T = 1):
    //   λ_n = (1/T) (eᵀ K J S Jᵀ K e) / (eᵀ K J S Jᵀ K J S Jᵀ K e) = (1/T) (eᵀ J d) / ‖J d‖²,  d = S Jᵀ K e,
    // with e and J already weighted by √K_E: the step along d that minimises V of the linearised task.
    // The memo's eq. 10 writes q̇ = λ_n Jᵀ K e without S; we move along d = S Jᵀ K e, the direction
    // whose optimal length eq. 11 is (they agree when S = I).
    task_motion_.noalias() = j * direction_;
    gain = error_.dot(task_motion_) / std::max(task_motion_.squaredNorm(), kTiny) / options_.period;
  }
  if (options_.feed_forward) {
    // Memo eq. 8: λ + (eᵀ K_E ẋ_d) / (eᵀ K_Eᵀ J Jᵀ K_E e) keeps V̇ negative while the goal moves.
    gain += error_.dot(input.velocity) / std::max(tau_.squaredNorm(), kTiny);
  }
  dq = options_.period * gain * direction_;
}

}  // namespace handarm::ik
