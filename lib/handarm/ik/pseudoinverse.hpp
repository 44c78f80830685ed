// The classical reference (memo eq. 4): Δq = J⁺ e + α (I − J⁺ J) ∇H(q), the minimum-norm
// least-squares step plus the gradient of a secondary objective H projected into Null(J).
#pragma once

#include <functional>

#include <Eigen/SVD>

#include "handarm/ik/solver.hpp"

namespace handarm::ik {

struct PseudoinverseOptions {
  // Singular values below this fraction of the largest are treated as zero (truncated SVD). The
  // default keeps the pseudoinverse undamped: near a singularity its steps grow without bound.
  double singular_threshold = 1e-12;
  double nullspace_gain = 0.0;  // α of eq. 4
  // ∇H(q). Empty: the joint-limit-centring objective H = −½ Σ ((q_i − mid_i) / range_i)², so that the
  // null-space term keeps joints away from their limits.
  std::function<void(const Eigen::VectorXd& q, Eigen::Ref<Eigen::VectorXd> gradient)> objective_gradient;
};

class Pseudoinverse : public Solver {
 public:
  Pseudoinverse(const model::Model& model, int task_dimension, PseudoinverseOptions options = {});
  const char* name() const override { return "pinv"; }
  void computeStep(const StepInput& input, Eigen::Ref<Eigen::VectorXd> dq) override;

 private:
  PseudoinverseOptions options_;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd_;
  Eigen::VectorXd projected_, gradient_, coefficients_;
};

}  // namespace handarm::ik
