#include "handarm/ik/damped_least_squares.hpp"

#include <cmath>
#include <stdexcept>

namespace handarm::ik {
namespace {

// (A + λ² I) x = b for a K x K symmetric positive semi-definite A (only its lower triangle is read), by its
// Cholesky factor L (L Lᵀ y = b). The loops are unrolled (GCC does not unroll these nested loops at -O2, and
// their bookkeeping cost more than the arithmetic); the order of every sum is as written. λ² > 0 keeps the
// matrix definite; were it lost in the rounding, the NaN step is caught by the solve's stuck test.
template <int K>
void solveDamped(const Eigen::Matrix<double, K, K>& a, double lambda_squared, const double* b, double* x) {
  double l[K][K];
#pragma GCC unroll 6
  for (int r = 0; r < K; ++r) {
#pragma GCC unroll 6
    for (int c = 0; c <= r; ++c) l[r][c] = a(r, c) + (r == c ? lambda_squared : 0.0);
  }
#pragma GCC unroll 6
  for (int c = 0; c < K; ++c) {
#pragma GCC unroll 6
    for (int p = 0; p < c; ++p) l[c][c] -= l[c][p] * l[c][p];
    l[c][c] = std::sqrt(l[c][c]);
#pragma GCC unroll 6
    for (int r = c + 1; r < K; ++r) {
#pragma GCC unroll 6
      for (int p = 0; p < c; ++p) l[r][c] -= l[r][p] * l[c][p];
      l[r][c] /= l[c][c];
    }
  }
#pragma GCC unroll 6
  for (int r = 0; r < K; ++r) {
    x[r] = b[r];
#pragma GCC unroll 6
    for (int p = 0; p < r; ++p) x[r] -= l[r][p] * x[p];
    x[r] /= l[r][r];
  }
#pragma GCC unroll 6
  for (int r = K - 1; r >= 0; --r) {
#pragma GCC unroll 6
    for (int p = r + 1; p < K; ++p) x[r] -= l[p][r] * x[p];
    x[r] /= l[r][r];
  }
}

// The task-side step of an m-row task (m = 3, a position; m = 6, a pose) with fixed-size m x m matrices:
// Δq = Jᵀ (J Jᵀ + λ² I)⁻¹ e. On the Puma's pose task Eigen's dynamic-size product and LLT of the 6 x 6 cost more
// than the rest of the step (docs/benchmarks.md). N: the number of joints where it is known at compile time,
// else Eigen::Dynamic.
template <int M, int N>
void taskSideStep(const Eigen::MatrixXd& j, const Eigen::VectorXd& error, double lambda_squared,
                  Eigen::Ref<Eigen::VectorXd> dq) {
  const double* jd = j.data();  // column-major: J(r, c) = jd[M c + r]
  const Eigen::Index n = N == Eigen::Dynamic ? j.cols() : N;
  const Eigen::Map<const Eigen::Matrix<double, M, N>> jm(jd, M, n);
  Eigen::Matrix<double, M, M> normal;
  normal.noalias() = jm.lazyProduct(jm.transpose());
  double y[M];
  solveDamped<M>(normal, lambda_squared, error.data(), y);
  for (Eigen::Index k = 0; k < n; ++k) {
    double sum = 0.0;
#pragma GCC unroll 6
    for (int r = 0; r < M; ++r) sum += jd[M * k + r] * y[r];
    dq[k] = sum;
  }
}

// The same step for a chain of fewer joints than the task has rows (a 3-joint torso or finger given a pose):
// Δq = (JᵀJ + λ² I)⁻¹ Jᵀ e with fixed-size N x N matrices, which for these sizes the dynamic-size path costs
// several times over.
template <int M, int N>
void jointSideStep(const Eigen::MatrixXd& j, const Eigen::VectorXd& error, double lambda_squared,
                   Eigen::Ref<Eigen::VectorXd> dq) {
  const Eigen::Map<const Eigen::Matrix<double, M, N>> jm(j.data());
  Eigen::Matrix<double, N, N> normal;
  normal.noalias() = jm.transpose().lazyProduct(jm);
  Eigen::Matrix<double, N, 1> rhs;
  rhs.noalias() = jm.transpose().lazyProduct(Eigen::Map<const Eigen::Matrix<double, M, 1>>(error.data()));
  solveDamped<N>(normal, lambda_squared, rhs.data(), dq.data());
}

// jointSideStep for a J of M rows and N to M - 1 columns; false for other sizes.
template <int M, int N = 1>
bool fixedSizeJointSideStep(const Eigen::MatrixXd& j, const Eigen::VectorXd& error, double lambda_squared,
                            Eigen::Ref<Eigen::VectorXd> dq) {
  if constexpr (N < M) {
    if (j.cols() == N) {
      jointSideStep<M, N>(j, error, lambda_squared, dq);
      return true;
    }
    return fixedSizeJointSideStep<M, N + 1>(j, error, lambda_squared, dq);
  }
  return false;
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
  if (task_side_) {
    if (j.rows() == 6 && j.cols() == 6) return taskSideStep<6, 6>(j, input.error, lambda_squared, dq);
    if (j.rows() == 6) return taskSideStep<6, Eigen::Dynamic>(j, input.error, lambda_squared, dq);
    if (j.rows() == 3) return taskSideStep<3, Eigen::Dynamic>(j, input.error, lambda_squared, dq);
    normal_.noalias() = j * j.transpose();
    normal_.diagonal().array() += lambda_squared;
    llt_.compute(normal_);
    rhs_ = llt_.solve(input.error);
    dq.noalias() = j.transpose() * rhs_;
    return;
  }
  if (j.rows() == 6 && fixedSizeJointSideStep<6>(j, input.error, lambda_squared, dq)) return;
  if (j.rows() == 3 && fixedSizeJointSideStep<3>(j, input.error, lambda_squared, dq)) return;
  normal_.noalias() = j.transpose() * j;  // (JᵀJ + λ²I)⁻¹ Jᵀ e, the same step for tall J
  normal_.diagonal().array() += lambda_squared;
  llt_.compute(normal_);
  rhs_.noalias() = j.transpose() * input.error;
  dq = llt_.solve(rhs_);
}

}  // namespace handarm::ik
