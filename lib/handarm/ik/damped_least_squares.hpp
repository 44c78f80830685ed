// Damped least squares (Wampler; Nakamura & Hanafusa): Δq = Jᵀ (J Jᵀ + λ² I)⁻¹ e, which stays
// bounded at singularities. With adaptive damping (Sugihara 2011, the Levenberg-Marquardt choice
// λ² = w‖e‖² + λ_min², as RTB's ik_LM) it converges quadratically near the goal, near-singular ones too,
// and stays robust far from it.
#pragma once

#include <Eigen/Cholesky>

#include "handarm/ik/solver.hpp"

namespace handarm::ik {

struct DampedLeastSquaresOptions {
  double damping = 1e-3;  // λ of the fixed damping, in task units
  bool adaptive = true;
  // λ_min of the adaptive damping. It only keeps J Jᵀ + λ² I definite once ‖e‖ ≈ 0 (w‖e‖² already bounds
  // the step by 1 / (2√w) wherever J is singular); a larger floor slows the last steps near a singularity:
  // with 1e-3, targets with the Puma's wrist nearly straight (q5 = 5e-4) took 15 iterations from 0.05 rad
  // away instead of 3.
  double min_damping = 1e-6;
  // w of the adaptive damping. Sugihara's w = 1 damps hard far from the goal; 0.1 takes half the
  // iterations on the Puma's 6-D problem (bench/) at the same solve rate.
  double error_weight = 0.1;
};

class DampedLeastSquares : public Solver {
 public:
  DampedLeastSquares(const model::Model& model, int task_dimension, DampedLeastSquaresOptions options = {});
  const char* name() const override { return "dls"; }
  void computeStep(const StepInput& input, Eigen::Ref<Eigen::VectorXd> dq) override;
  // With the adaptive damping a descent that will converge does so in a few steps; one that has not after 20, or stalls
  // twice, is cheaper restarted (bench/RESULTS.md).
  AttemptLimits defaultAttemptLimits() const override { return {20, 2}; }
  bool holdsJointsAtLimits() const override { return true; }

 private:
  DampedLeastSquaresOptions options_;
  bool task_side_;  // solve the smaller of the task-space (m × m) and joint-space (n × n) systems
  Eigen::MatrixXd normal_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::VectorXd rhs_;
};

}  // namespace handarm::ik
