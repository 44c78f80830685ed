#include "handarm/ik/minimum_norm.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace handarm::ik {
namespace {

constexpr double kRelativeDamping = 1e-14;
constexpr int kMaxRefinements = 3;
constexpr double kTolerance = 1e-12;
// Tall A: ‖Aᵀ r‖ can be small while r's component in Range(A) is not (by up to κ), so the refinement
// instead stops after a correction below 1e-8 ‖y‖ — the error it leaves is about its square.
constexpr double kTallCorrection = 1e-8;

}  // namespace

MinimumNormSolver::MinimumNormSolver(int rows, int cols)
    : wide_(rows <= cols),
      a_(rows, cols),
      gram_(std::min(rows, cols), std::min(rows, cols)),
      cholesky_(std::min(rows, cols)),
      gram_vector_(std::min(rows, cols)),
      residual_(rows),
      correction_(cols) {
  if (rows <= 0 || cols <= 0) {
    throw std::invalid_argument("minimum-norm solver: matrix size " + std::to_string(rows) + " x " +
                                std::to_string(cols) + " must be positive");
  }
}

void MinimumNormSolver::compute(const Eigen::Ref<const Eigen::MatrixXd>& a) {
  if (a.rows() != a_.rows() || a.cols() != a_.cols()) {
    throw std::invalid_argument("minimum-norm solver: expected a " + std::to_string(a_.rows()) + " x " +
                                std::to_string(a_.cols()) + " matrix, got " + std::to_string(a.rows()) + " x " +
                                std::to_string(a.cols()));
  }
  a_ = a;
  if (wide_) {
    gram_.noalias() = a_ * a_.transpose();
  } else {
    gram_.noalias() = a_.transpose() * a_;
  }
  const double mean_diagonal = gram_.trace() / static_cast<double>(gram_.rows());
  // An all-zero A still gets a factorisable Gram matrix (and then y = 0).
  gram_.diagonal().array() += kRelativeDamping * std::max(mean_diagonal, 1e-300);
  cholesky_.compute(gram_);
}

void MinimumNormSolver::solve(const Eigen::Ref<const Eigen::VectorXd>& b, Eigen::Ref<Eigen::VectorXd> y) {
  if (b.size() != a_.rows() || y.size() != a_.cols()) {
    throw std::invalid_argument("minimum-norm solver: b has " + std::to_string(b.size()) + " values and y " +
                                std::to_string(y.size()) + ", expected " + std::to_string(a_.rows()) + " and " +
                                std::to_string(a_.cols()));
  }
  // A wide A has an exact solution: the refinement stops once b − A y is below kTolerance ‖b‖.
  const double scale = b.norm();
  if (wide_) {  // y = Aᵀ (A Aᵀ + δ)⁻¹ b
    gram_vector_ = b;
    cholesky_.solveInPlace(gram_vector_);
    y.noalias() = a_.transpose() * gram_vector_;
  } else {  // y = (Aᵀ A + δ)⁻¹ Aᵀ b
    correction_.noalias() = a_.transpose() * b;
    cholesky_.solveInPlace(correction_);
    y = correction_;
  }
  for (int k = 0; k < kMaxRefinements; ++k) {
    residual_ = b;
    residual_.noalias() -= a_ * y;
    if (wide_) {
      if (residual_.norm() <= kTolerance * scale) break;
      gram_vector_ = residual_;
      cholesky_.solveInPlace(gram_vector_);
      y.noalias() += a_.transpose() * gram_vector_;
    } else {
      correction_.noalias() = a_.transpose() * residual_;
      cholesky_.solveInPlace(correction_);
      y += correction_;
      if (correction_.norm() <= kTallCorrection * y.norm()) break;
    }
  }
}

}  // namespace handarm::ik
