#include "handarm/ik/minimum_norm.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace handarm::ik {
namespace {

constexpr double kRelativeDamping = 1e-14;
constexpr int kRefinements = 3;

}  // namespace

MinimumNormSolver::MinimumNormSolver(int rows, int cols)
    : wide_(rows <= cols),
      a_(rows, cols),
      gram_(std::min(rows, cols), std::min(rows, cols)),
      cholesky_(std::min(rows, cols)),
      gram_vector_(std::min(rows, cols)),
      correction_(std::min(rows, cols)),
      residual_(rows) {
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

void MinimumNormSolver::solveGram(Eigen::VectorXd& v) const { cholesky_.solveInPlace(v); }

void MinimumNormSolver::solve(const Eigen::Ref<const Eigen::VectorXd>& b, Eigen::Ref<Eigen::VectorXd> y) {
  if (wide_) {
    // y = Aᵀ z with (A Aᵀ + δ) z = b, refined with the residual b − A y.
    gram_vector_ = b;
    solveGram(gram_vector_);
    y.noalias() = a_.transpose() * gram_vector_;
    for (int k = 0; k < kRefinements; ++k) {
      residual_ = b;
      residual_.noalias() -= a_ * y;
      correction_ = residual_;
      solveGram(correction_);
      y.noalias() += a_.transpose() * correction_;
    }
  } else {
    // (Aᵀ A + δ) y = Aᵀ b, refined with Aᵀ (b − A y).
    gram_vector_.noalias() = a_.transpose() * b;
    solveGram(gram_vector_);
    y = gram_vector_;
    for (int k = 0; k < kRefinements; ++k) {
      residual_ = b;
      residual_.noalias() -= a_ * y;
      correction_.noalias() = a_.transpose() * residual_;
      solveGram(correction_);
      y += correction_;
    }
  }
}

}  // namespace handarm::ik
