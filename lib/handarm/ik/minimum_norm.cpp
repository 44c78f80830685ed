#include "handarm/ik/minimum_norm.hpp"

#include <algorithm>
#include <cmath>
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
      inverse_diagonal_(std::min(rows, cols)),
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
  // The lower triangle of the Gram matrix (all the factorisation reads), in plain loops for the same
  // reason as the factorisation's.
  const Eigen::Index n = gram_.rows();
  if (wide_) {  // A Aᵀ
    gram_.setZero();
    for (Eigen::Index c = 0; c < a_.cols(); ++c) {
      for (Eigen::Index j = 0; j < n; ++j) {
        const double factor = a_(j, c);
        for (Eigen::Index i = j; i < n; ++i) gram_(i, j) += a_(i, c) * factor;
      }
    }
  } else {  // Aᵀ A
    for (Eigen::Index j = 0; j < n; ++j) {
      for (Eigen::Index i = j; i < n; ++i) gram_(i, j) = a_.col(i).dot(a_.col(j));
    }
  }
  const double mean_diagonal = gram_.trace() / static_cast<double>(gram_.rows());
  // An all-zero A still gets a factorisable Gram matrix (and then y = 0).
  const double damping = kRelativeDamping * std::max(mean_diagonal, 1e-300);
  gram_.diagonal().array() += damping;
  // Cholesky G = L Lᵀ in place (lower triangle). The damping keeps every pivot positive; a pivot that
  // rounding still drives to ≤ 0 is replaced by the damping itself.
  for (Eigen::Index j = 0; j < n; ++j) {
    double pivot = gram_(j, j);
    for (Eigen::Index p = 0; p < j; ++p) pivot -= gram_(j, p) * gram_(j, p);
    const double diagonal = std::sqrt(pivot > 0 ? pivot : damping);
    gram_(j, j) = diagonal;
    inverse_diagonal_[j] = 1.0 / diagonal;
    for (Eigen::Index i = j + 1; i < n; ++i) {
      double value = gram_(i, j);
      for (Eigen::Index p = 0; p < j; ++p) value -= gram_(i, p) * gram_(j, p);
      gram_(i, j) = value * inverse_diagonal_[j];
    }
  }
}

void MinimumNormSolver::solveGram(Eigen::VectorXd& v) const {
  const Eigen::Index n = gram_.rows();
  for (Eigen::Index i = 0; i < n; ++i) {  // L w = v
    double value = v[i];
    for (Eigen::Index p = 0; p < i; ++p) value -= gram_(i, p) * v[p];
    v[i] = value * inverse_diagonal_[i];
  }
  for (Eigen::Index i = n - 1; i >= 0; --i) {  // Lᵀ x = w
    double value = v[i];
    for (Eigen::Index p = i + 1; p < n; ++p) value -= gram_(p, i) * v[p];
    v[i] = value * inverse_diagonal_[i];
  }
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
    solveGram(gram_vector_);
    y.noalias() = a_.transpose() * gram_vector_;
  } else {  // y = (Aᵀ A + δ)⁻¹ Aᵀ b
    correction_.noalias() = a_.transpose() * b;
    solveGram(correction_);
    y = correction_;
  }
  for (int k = 0; k < kMaxRefinements; ++k) {
    residual_ = b;
    residual_.noalias() -= a_ * y;
    if (wide_) {
      if (residual_.norm() <= kTolerance * scale) break;
      gram_vector_ = residual_;
      solveGram(gram_vector_);
      y.noalias() += a_.transpose() * gram_vector_;
    } else {
      correction_.noalias() = a_.transpose() * residual_;
      solveGram(correction_);
      y += correction_;
      if (correction_.norm() <= kTallCorrection * y.norm()) break;
    }
  }
}

}  // namespace handarm::ik
