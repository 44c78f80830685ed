// y = A⁺ b, the minimum-norm least-squares solution, for a matrix A of fixed size: the J_A⁺ J_B terms
// of the memo's projectors (eqs. 15, 18, 19), evaluated once per control step without heap allocation.
//
// Method (our choice, documented because the memo only says "pseudoinverse"): Cholesky of the smaller
// Gram matrix — A Aᵀ when A is wide (y = Aᵀ (A Aᵀ)⁻¹ b), Aᵀ A when it is tall (y = (Aᵀ A)⁻¹ Aᵀ b) —
// with a tiny relative damping δ = 1e-14 · mean(diag), so that the factorisation exists at singular
// configurations, followed by iterative refinement with the residual of the original system (iterated
// Tikhonov). Each refinement multiplies the error by ρ ≈ κ² ε + δ/σ_min² (κ the condition number); we
// stop once the relative residual b − A y is below 1e-12 (wide A, which has an exact solution), once a
// correction is below 1e-8 ‖y‖ (tall A, least squares: the error left is about its square), or after
// three. Well-conditioned sub-Jacobians need no refinement, and up to κ ~ 1e6 the result is the
// pseudoinverse's to that tolerance, while a direction with σ = 0 gets zero (as in the pseudoinverse)
// instead of a division by zero; near such a direction the result is the damped one.
//
// Cost for 9 × 9: a 9³ product, a 9³/3 factorisation and a few matrix-vector products and triangular
// solves — cheaper than an SVD or a complete orthogonal decomposition (whose `solve` also allocates
// temporaries for dynamic sizes), and than forming P = A⁺ explicitly for one to three right-hand sides.
// The Cholesky factorisation and its triangular solves are plain loops: at these sizes the overhead of
// Eigen's blocked triangular kernels (LLT) exceeds the arithmetic.
#pragma once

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
  // v ← (L Lᵀ)⁻¹ v with the factor of the last compute().
  void solveGram(Eigen::VectorXd& v) const;

  bool wide_;  // rows ≤ cols: Gram matrix A Aᵀ (rows × rows); otherwise Aᵀ A (cols × cols)
  Eigen::MatrixXd a_;
  Eigen::MatrixXd gram_;              // the damped Gram matrix, overwritten by its Cholesky factor L (lower triangle)
  Eigen::VectorXd inverse_diagonal_;  // 1 / L(i, i)
  Eigen::VectorXd gram_vector_, residual_, correction_;
};

}  // namespace handarm::ik
