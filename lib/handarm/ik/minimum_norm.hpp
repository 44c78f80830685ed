// y = A⁺ b, the minimum-norm least-squares solution, for a matrix A of fixed size: the J_A⁺ J_B terms
// of the memo's projectors (eqs. 15, 18, 19), evaluated once per control step without heap allocation.
//
// Method (our choice, documented because the memo only says "pseudoinverse"): Cholesky of the smaller
// Gram matrix — A Aᵀ when A is wide (y = Aᵀ (A Aᵀ)⁻¹ b), Aᵀ A when it is tall (y = (Aᵀ A)⁻¹ Aᵀ b) —
// with a tiny relative damping δ = 1e-12 · mean(diag) so that the factorisation exists at singular
// configurations, followed by one step of iterative refinement (iterated Tikhonov). The refinement
// squares the damping's relative bias, δ/σ², and the Gram matrix's rounding error, κ² ε, so the result
// equals the pseudoinverse to ~1e-15 wherever σ_min² ≥ 1e-5 mean(σ²), while a direction with σ = 0 gets
// zero (as in the pseudoinverse) instead of a division by zero. Cost for 9 × 9: one 9³ product, one
// 9³/3 factorisation, a few matrix-vector products — far cheaper than an SVD or a complete orthogonal
// decomposition, and Eigen's SVD/COD `solve` allocate temporaries for dynamic sizes.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace handarm::ik {

class MinimumNormSolver {
 public:
  MinimumNormSolver(int rows, int cols);
  int rows() const { return static_cast<int>(a_.rows()); }
  int cols() const { return static_cast<int>(a_.cols()); }

  // Factorises A (rows × cols, as constructed).
  void compute(const Eigen::Ref<const Eigen::MatrixXd>& a);
  // y = A⁺ b for b of size rows(); y of size cols(). Uses the last compute().
  void solve(const Eigen::Ref<const Eigen::VectorXd>& b, Eigen::Ref<Eigen::VectorXd> y);

 private:
  void solveGram(Eigen::VectorXd& rhs_and_solution) const;

  bool wide_;  // rows ≤ cols: Gram matrix A Aᵀ (rows × rows); otherwise Aᵀ A (cols × cols)
  Eigen::MatrixXd a_, gram_;
  Eigen::LLT<Eigen::MatrixXd> cholesky_;
  Eigen::VectorXd gram_vector_, correction_, residual_;
};

}  // namespace handarm::ik
