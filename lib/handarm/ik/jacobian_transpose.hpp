// The Jacobian transpose method (memo §3, Fig. 1; finger paper §III): Δq = T λ S Jᵀ K_E e.
#pragma once

#include <limits>

#include "handarm/ik/solver.hpp"

namespace handarm::ik {

struct JacobianTransposeOptions {
  enum class Gain {
    kFixed,         // λ constant (memo eqs. 9, 10; finger paper eq. 10)
    kAdaptive,      // λ_n of memo eq. 11, with the diagonal scaling S_n
    kOptimalScale,  // α of finger paper eq. 13 (= eq. 11 with S = I)
    kMatrix,        // λ as an nq × nq matrix Λ_n (memo §7): eq. 11's optimal step over `directions` directions
  };
  Gain gain = Gain::kAdaptive;
  double lambda = 1.0;  // λ for kFixed
  double period = 1.0;  // T: the step is T q̇ (1 for iterative solves, the control period in a loop)
  // Memo eq. 8: add (eᵀ K_E ẋ_d) / (eᵀ K_Eᵀ J Jᵀ K_E e) to λ when the target carries ẋ_d.
  bool feed_forward = false;
  // S_n of eq. 11, "computed to limit the maximum values of τ" (τ = Jᵀ K_E e, Fig. 1): joint i is scaled
  // by min(1, τ_max,i / |τ_i|). Empty: S = I.
  Eigen::VectorXd torque_limit;
  // A constant nq × nq gain matrix Λ (symmetric positive definite), used in place of S. Empty: none.
  Eigen::MatrixXd gain_matrix;
  // kMatrix: the number k of directions Λ_n optimises V over (1: eq. 11 itself; the task's dimension: the
  // Gauss-Newton step, reached without inverting J Jᵀ).
  int directions = 3;
  // Clamp of the task error to this norm before the step (Buss's clamping, finger paper Alg. 1 lines
  // 8-9); infinity: no clamp.
  double max_error_norm = std::numeric_limits<double>::infinity();
};

class JacobianTranspose : public Solver {
 public:
  JacobianTranspose(const model::Model& model, int task_dimension, JacobianTransposeOptions options = {});
  const char* name() const override;
  void computeStep(const StepInput& input, Eigen::Ref<Eigen::VectorXd> dq) override;
  const JacobianTransposeOptions& options() const { return options_; }

 private:
  // M d: the direction S, Λ or nothing makes of a joint-space gradient d (the first one, Jᵀ K_E e, sets S).
  void precondition(const Eigen::VectorXd& gradient, Eigen::VectorXd& out) const;
  // Λ_n Jᵀ K_E e of kMatrix, added to dq.
  void addMatrixGainStep(const Eigen::MatrixXd& j, Eigen::Ref<Eigen::VectorXd> dq);

  JacobianTransposeOptions options_;
  Eigen::VectorXd error_, tau_, scale_, direction_, task_motion_;
  Eigen::VectorXd residual_, gradient_, conjugate_, preconditioned_;  // kMatrix's
};

}  // namespace handarm::ik
