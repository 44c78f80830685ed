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
      scale_(Eigen::VectorXd::Ones(model.nq())),
      direction_(model.nq()),
      task_motion_(task_dimension),
      residual_(task_dimension),
      gradient_(model.nq()),
      conjugate_(model.nq()),
      preconditioned_(model.nq()) {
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
  if (options_.directions < 1) throw std::invalid_argument("jacobian transpose: directions must be at least 1");
  // Eq. 8 adds to a scalar gain what keeps V̇ < 0 while the goal moves; the matrix gain's step already all but
  // closes the error to the goal it is given (in a run, the next period's), and eq. 8 beside it overshoots.
  if (options_.gain == JacobianTransposeOptions::Gain::kMatrix && options_.feed_forward) {
    throw std::invalid_argument("jacobian transpose: eq. 8's feed-forward is for a scalar gain, not the matrix gain");
  }
}

const char* JacobianTranspose::name() const {
  switch (options_.gain) {
    case JacobianTransposeOptions::Gain::kFixed: return "jt-fixed";
    case JacobianTransposeOptions::Gain::kAdaptive: return "jt";
    case JacobianTransposeOptions::Gain::kOptimalScale: return "jt-optimal";
    case JacobianTransposeOptions::Gain::kMatrix: return "jt-matrix";
  }
  return "jt";
}

void JacobianTranspose::precondition(const Eigen::VectorXd& gradient, Eigen::VectorXd& out) const {
  if (options_.gain_matrix.size() != 0) {
    out.noalias() = options_.gain_matrix * gradient;  // q̇ = Λ Jᵀ K_E e
  } else {
    out = gradient.cwiseProduct(scale_);
  }
}

// Memo §7: "considering the gain λ of the loop not simply as a scalar, but as a full n_j × n_j matrix". Eq. 11
// picks the length along d = S Jᵀ K e that minimises V (eq. 6) of the linearised task; Λ_n picks the step in the
// span of k directions d, (S JᵀJ) d, ... that minimises the same V: k steps of conjugate gradients on
// JᵀJ Δq = Jᵀ e preconditioned by S (CGLS), each eq. 11's optimal length along a direction conjugate to the
// previous ones. So Δq = Λ_n Jᵀ K e with Λ_n = p(S JᵀJ) S, a polynomial of degree k - 1; k = 1 is eq. 11, and V
// falls at least as far as with eq. 11's λ_n. Where J's rows mix metres and radians, steepest descent zig-zags
// across the long valley of V that the mix makes; the conjugate directions do not. Only products with J and Jᵀ:
// no inverse of J Jᵀ, O(k m n) a step.
void JacobianTranspose::addMatrixGainStep(const Eigen::MatrixXd& j, Eigen::Ref<Eigen::VectorXd> dq) {
  residual_ = error_;  // e − J Δq at Δq = 0
  gradient_ = tau_;    // Jᵀ (e − J Δq)
  conjugate_ = direction_;
  double gamma = gradient_.dot(direction_);
  for (int k = 0; k < options_.directions && gamma > kTiny; ++k) {
    task_motion_.noalias() = j * conjugate_;
    const double curvature = task_motion_.squaredNorm();
    if (curvature <= kTiny) break;
    const double length = gamma / curvature;  // eq. 11 along the k-th direction
    dq += length * conjugate_;
    residual_ -= length * task_motion_;
    gradient_.noalias() = j.transpose() * residual_;
    precondition(gradient_, preconditioned_);
    const double next = gradient_.dot(preconditioned_);
    conjugate_ = preconditioned_ + (next / gamma) * conjugate_;
    gamma = next;
  }
}

void JacobianTranspose::computeStep(const StepInput& input, Eigen::Ref<Eigen::VectorXd> dq) {
  const Eigen::MatrixXd& j = input.jacobian;
  error_ = input.error;
  const double error_norm = error_.norm();
  if (error_norm > options_.max_error_norm) error_ *= options_.max_error_norm / error_norm;
  tau_.noalias() = j.transpose() * error_;  // τ = Jᵀ K_E e, the virtual joint torque of Fig. 1
  using Gain = JacobianTransposeOptions::Gain;
  if ((options_.gain == Gain::kAdaptive || options_.gain == Gain::kMatrix) && options_.torque_limit.size() != 0) {
    // S_n: scale down the joints whose τ exceeds its limit (eq. 11).
    scale_ = (options_.torque_limit.array() / tau_.array().abs().max(kTiny)).min(1.0).matrix();
  }
  precondition(tau_, direction_);
  double gain = options_.gain == Gain::kMatrix ? 0.0 : options_.lambda;
  if (options_.gain == Gain::kAdaptive || options_.gain == Gain::kOptimalScale) {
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
  if (options_.gain == Gain::kMatrix) addMatrixGainStep(j, dq);
}

}  // namespace handarm::ik
