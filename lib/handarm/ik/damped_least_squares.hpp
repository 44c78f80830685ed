// Damped least squares (Wampler; Nakamura & Hanafusa): Δq = Jᵀ (J Jᵀ + λ² I)⁻¹ e, which stays
// bounded at singularities. With adaptive damping (Sugihara 2011, the Levenberg-Marquardt choice
// λ² = ‖e‖² + λ_min²) it converges quadratically near the goal and stays robust far from it.
#pragma once

#include <Eigen/Cholesky>

#include "handarm/ik/solver.hpp"

namespace handarm::ik {

struct DampedLeastSquaresOptions {
  double damping = 1e-3;  // λ (fixed), or λ_min (adaptive), in task units
  bool adaptive = true;
  // w of the adaptive damping. Sugihara's w = 1 damps hard far from the goal; 0.1 takes half the
  // iterations on the Puma's 6-D problem (bench/) at the same solve rate.
  double error_weight = 0.1;
};

class DampedLeastSquares : public Solver {
 public:
  DampedLeastSquares(const model::Model& model, int task_dimension, DampedLeastSquaresOptions options = {});
  const char* name() const override { return "dls"; }
  void computeStep(const StepInput& input, Eigen::Ref<Eigen::VectorXd> dq) override;

 private:
  DampedLeastSquaresOptions options_;
  bool task_side_;  // solve the smaller of the task-space (m × m) and joint-space (n × n) systems
  Eigen::MatrixXd normal_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::VectorXd rhs_;
};

}  // namespace handarm::ik
