#include "handarm/ik/damped_least_squares.hpp"

#include <cmath>
#include <stdexcept>

namespace handarm::ik {
namespace {

// The task-side step of an m-row task (m = 3, a position; m = 6, a pose) with fixed-size m x m matrices:
// J Jᵀ + λ² I, its Cholesky factor L (lower triangle, in place), L Lᵀ y = e, Δq = Jᵀ y. On the Puma's pose task
// Eigen's dynamic-size product and LLT of the 6 x 6 cost more than the rest of the step (docs/benchmarks.md).
// The loops over the M rows are unrolled (GCC does not unroll these nested loops at -O2, and their bookkeeping
// cost more than the arithmetic); the order of every sum is as written.
// N: the number of joints where it is known at compile time, else Eigen::Dynamic. λ² > 0 keeps the matrix
// definite; were it lost in the rounding, the NaN step is caught by the solve's stuck test.
template <int M, int N>
void taskSideStep(const Eigen::MatrixXd& j, const Eigen::VectorXd& error, double lambda_squared,
                  Eigen::Ref<Eigen::VectorXd> dq) {
  const double* jd = j.data();  // column-major: J(r, c) = jd[M c + r]
  const Eigen::Index n = N == Eigen::Dynamic ? j.cols() : N;
  const Eigen::Map<const Eigen::Matrix<double, M, N>> jm(jd, M, n);
  Eigen::Matrix<double, M, M> normal;
  normal.noalias() = jm.lazyProduct(jm.transpose());
  double l[M][M];
#pragma GCC unroll 6
  for (int r = 0; r < M; ++r) {
#pragma GCC unroll 6
    for (int c = 0; c <= r; ++c) l[r][c] = normal(r, c) + (r == c ? lambda_squared : 0.0);
  }
#pragma GCC unroll 6
  for (int c = 0; c < M; ++c) {
#pragma GCC unroll 6
    for (int p = 0; p < c; ++p) l[c][c] -= l[c][p] * l[c][p];
    l[c][c] = std::sqrt(l[c][c]);
#pragma GCC unroll 6
    for (int r = c + 1; r < M; ++r) {
#pragma GCC unroll 6
      for (int p = 0; p < c; ++p) l[r][c] -= l[r][p] * l[c][p];
      l[r][c] /= l[c][c];
    }
  }
  double y[M];
#pragma GCC unroll 6
  for (int r = 0; r < M; ++r) {
    y[r] = error[r];
#pragma GCC unroll 6
    for (int p = 0; p < r; ++p) y[r] -= l[r][p] * y[p];
    y[r] /= l[r][r];
  }
#pragma GCC unroll 6
  for (int r = M - 1; r >= 0; --r) {
#pragma GCC unroll 6
    for (int p = r + 1; p < M; ++p) y[r] -= l[p][r] * y[p];
    y[r] /= l[r][r];
  }
  for (Eigen::Index k = 0; k < n; ++k) {
    double sum = 0.0;
#pragma GCC unroll 6
    for (int r = 0; r < M; ++r) sum += jd[M * k + r] * y[r];
    dq[k] = sum;
  }
}

}  // namespace

DampedLeastSquares::DampedLeastSquares(const model::Model& model, int task_dimension, DampedLeastSquaresOptions options)
    : Solver(model, task_dimension),
      options_(options),
      task_side_(task_dimension <= model.nq()),
      normal_(task_side_ ? task_dimension : model.nq(), task_side_ ? task_dimension : model.nq()),
      llt_(normal_.rows()),
      rhs_(normal_.rows()) {
  if (!(options_.damping > 0) || !(options_.min_damping > 0)) {
    throw std::invalid_argument("damped least squares: damping and min_damping must be positive");
  }
}

void DampedLeastSquares::computeStep(const StepInput& input, Eigen::Ref<Eigen::VectorXd> dq) {
  const Eigen::MatrixXd& j = input.jacobian;
  const double lambda_squared = options_.adaptive ? options_.min_damping * options_.min_damping +
                                                        options_.error_weight * input.error.squaredNorm()
                                                  : options_.damping * options_.damping;
  if (task_side_ && j.rows() == 6 && j.cols() == 6) {
    taskSideStep<6, 6>(j, input.error, lambda_squared, dq);
  } else if (task_side_ && j.rows() == 6) {
    taskSideStep<6, Eigen::Dynamic>(j, input.error, lambda_squared, dq);
  } else if (task_side_ && j.rows() == 3) {
    taskSideStep<3, Eigen::Dynamic>(j, input.error, lambda_squared, dq);
  } else if (task_side_) {
    normal_.noalias() = j * j.transpose();
    normal_.diagonal().array() += lambda_squared;
    llt_.compute(normal_);
    rhs_ = llt_.solve(input.error);
    dq.noalias() = j.transpose() * rhs_;
  } else {
    normal_.noalias() = j.transpose() * j;  // (JᵀJ + λ²I)⁻¹ Jᵀ e, the same step for tall J
    normal_.diagonal().array() += lambda_squared;
    llt_.compute(normal_);
    rhs_.noalias() = j.transpose() * input.error;
    dq = llt_.solve(rhs_);
  }
}

}  // namespace handarm::ik
