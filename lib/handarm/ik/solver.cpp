#include "handarm/ik/solver.hpp"

#include <cmath>

namespace handarm::ik {

const char* statusName(Status status) {
  switch (status) {
    case Status::kConverged: return "converged";
    case Status::kIterationLimit: return "iteration_limit";
    case Status::kStuck: return "stuck";
    case Status::kUnreachable: return "unreachable";
    case Status::kInvalidInput: return "invalid_input";
  }
  return "unknown";
}

namespace {

// The radical inverse of `index` in `base`: its digits mirrored about the point, in [0, 1).
double radicalInverse(long long index, int base) {
  double scale = 1.0, value = 0.0;
  for (; index > 0; index /= base) {
    scale /= base;
    value += scale * static_cast<double>(index % base);
  }
  return value;
}

std::vector<int> firstPrimes(int count) {
  std::vector<int> primes;
  for (int candidate = 2; static_cast<int>(primes.size()) < count; ++candidate) {
    bool prime = true;
    for (const int p : primes) prime = prime && candidate % p != 0;
    if (prime) primes.push_back(candidate);
  }
  return primes;
}

}  // namespace

Solver::Solver(const model::Model& model, int task_dimension)
    : model_(model),
      task_dimension_(task_dimension),
      data_(model),
      weighted_(task_dimension, model.nq()),
      q_(model.nq()),
      q_previous_(model.nq()),
      best_q_(model.nq()),
      dq_(model.nq()),
      held_jacobian_(task_dimension, model.nq()),
      halton_bases_(firstPrimes(model.nq())),
      restart_shift_(model.nq()) {}

void Solver::evaluate(const Task& task, const Target& target, const Eigen::VectorXd& q) {
  model::forwardKinematics(model_, data_, q);
  weighted_.evaluate(task, data_, target);
}

bool Solver::converged(const Task& task, const SolveOptions& options) const {
  return task.positionError(weighted_.error()) <= options.position_tolerance &&
         task.orientationError(weighted_.error()) <= options.orientation_tolerance;
}

void Solver::step(const Task& task, const Target& target, const Eigen::VectorXd& q, Eigen::Ref<Eigen::VectorXd> dq) {
  evaluate(task, target, q);
  computeStep(weighted_.stepInput(q), dq);
}

void Solver::clampToLimits(Eigen::VectorXd& q) const {
  q = q.cwiseMax(model_.lowerLimits()).cwiseMin(model_.upperLimits());
}

// Clamping alone undoes a held joint's share of every step while the others move as if it had been taken: on the
// Panda's finger (a 4 cm prismatic joint on a 7-joint arm) a descent crawled to its iteration cap and the default
// solve needed a median 37 restarts. Taking the joint out of the step lets the others do its share (the clamping
// loop of Baerlocher and Boulic, 2004).
void Solver::holdJointsAtLimits(Eigen::Ref<Eigen::VectorXd> dq) {
  const Eigen::VectorXd& lower = model_.lowerLimits();
  const Eigen::VectorXd& upper = model_.upperLimits();
  const auto pushed_out = [&](int i) { return (q_[i] <= lower[i] && dq[i] < 0) || (q_[i] >= upper[i] && dq[i] > 0); };
  bool any = false;
  for (int i = 0; i < model_.nq() && !any; ++i) any = pushed_out(i);
  if (!any) return;
  held_jacobian_ = weighted_.weightedJacobian();
  for (int pass = 0; pass < model_.nq(); ++pass) {
    bool held_more = false;
    for (int i = 0; i < model_.nq(); ++i) {
      if (!pushed_out(i) || held_jacobian_.col(i).isZero(0.0)) continue;
      held_jacobian_.col(i).setZero();
      held_more = true;
    }
    if (!held_more) return;
    computeStep(
        StepInput{q_, weighted_.weightedError(), held_jacobian_, weighted_.weightedVelocity(), weighted_.valueNorm()},
        dq);
  }
}

void Solver::restartConfiguration(long long restart, SeededOnFirstDraw& rng, Eigen::VectorXd& q) {
  if (restart == 1) {
    for (int i = 0; i < model_.nq(); ++i) restart_shift_[i] = std::generate_canonical<double, 53>(rng.engine());
  }
  for (int i = 0; i < model_.nq(); ++i) {
    const double lower = std::isfinite(model_.limits(i).lower) ? model_.limits(i).lower : -M_PI;
    const double upper = std::isfinite(model_.limits(i).upper) ? model_.limits(i).upper : M_PI;
    double u = radicalInverse(restart, halton_bases_[static_cast<size_t>(i)]) + restart_shift_[i];
    u -= std::floor(u);
    q[i] = lower + (upper - lower) * u;
  }
}

// One descent from q_: the solver's steps, clamped into the limits, with the optional line search on
// V (eq. 6) and the escape from stuck points.
Status Solver::attempt(const Task& task, const Target& target, const SolveOptions& options, const AttemptLimits& limits,
                       bool last_attempt, std::chrono::steady_clock::time_point deadline, SeededOnFirstDraw& rng,
                       SolveResult& result) {
  int escapes = 0;
  int stalled = 0;
  startDescent();
  evaluate(task, target, q_);
  if (options.observer && result.iterations == 0) (*options.observer)(0, q_, weighted_.error());
  for (int iteration = 0;; ++iteration) {
    if (converged(task, options)) return Status::kConverged;
    if (iteration >= limits.max_iterations || std::chrono::steady_clock::now() > deadline) {
      return Status::kIterationLimit;
    }
    computeStep(weighted_.stepInput(q_), dq_);
    if (options.respect_position_limits && holdsJointsAtLimits()) holdJointsAtLimits(dq_);
    q_previous_ = q_;
    q_ += dq_;
    if (options.respect_position_limits) clampToLimits(q_);
    if (!q_.allFinite() || (q_ - q_previous_).norm() < options.stuck_step) {
      // q̇ = 0 while e ≠ 0 (memo §3): K_E e ∈ Null(Jᵀ), or every joint that would help is at a limit.
      if (escapes == options.max_escapes) {
        q_ = q_previous_;
        evaluate(task, target, q_);
        return Status::kStuck;
      }
      ++escapes;
      for (int i = 0; i < model_.nq(); ++i) {
        q_[i] =
            q_previous_[i] + options.escape_perturbation * (2 * std::generate_canonical<double, 53>(rng.engine()) - 1);
      }
      if (options.respect_position_limits) clampToLimits(q_);
      evaluate(task, target, q_);
      continue;
    }
    const double previous_v = weighted_.weightedError().squaredNorm();
    evaluate(task, target, q_);
    for (int halving = 0; halving < options.max_backtracks && weighted_.weightedError().squaredNorm() > previous_v;
         ++halving) {
      dq_ *= 0.5;
      q_ = q_previous_ + dq_;
      if (options.respect_position_limits) clampToLimits(q_);
      evaluate(task, target, q_);
    }
    ++result.iterations;
    if (options.observer) (*options.observer)(result.iterations, q_, weighted_.error());
    stalled = weighted_.weightedError().squaredNorm() > (1.0 - options.stall_decrease) * previous_v ? stalled + 1 : 0;
    if (!last_attempt && limits.stall_iterations > 0 && stalled >= limits.stall_iterations) return Status::kStuck;
  }
}

SolveResult Solver::solve(const Task& task, const Target& target, Eigen::Ref<Eigen::VectorXd> q,
                          const SolveOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  SolveResult result;
  const auto finish = [&](Status status) {
    result.status = status;
    result.position_error = task.positionError(weighted_.error());
    result.orientation_error = task.orientationError(weighted_.error());
    result.time_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
    return result;
  };
  if (task.dimension() != task_dimension_ || q.size() != model_.nq() || !q.allFinite() ||
      !target.pose.matrix().allFinite() || !target.distances.allFinite() || !target.velocity.allFinite()) {
    result.message = task.dimension() != task_dimension_ ? "the task's dimension differs from the solver's"
                     : q.size() != model_.nq()           ? "q has the wrong size"
                     : !q.allFinite()                    ? "q is not finite"
                                                         : "the target is not finite";
    result.status = Status::kInvalidInput;
    result.time_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
    return result;
  }
  q_ = q;
  if (options.respect_position_limits) clampToLimits(q_);
  if (!task.withinReach(target, options.position_tolerance, result.message)) {
    evaluate(task, target, q_);
    q = q_;
    return finish(Status::kUnreachable);
  }
  const auto deadline = std::isfinite(options.time_budget_us)
                            ? start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                          std::chrono::duration<double, std::micro>(options.time_budget_us))
                            : std::chrono::steady_clock::time_point::max();
  const AttemptLimits defaults = defaultAttemptLimits();
  const AttemptLimits limits{options.max_iterations.value_or(defaults.max_iterations),
                             options.stall_iterations.value_or(defaults.stall_iterations)};
  SeededOnFirstDraw rng(options.seed);
  Status status = Status::kIterationLimit;
  double best_v = std::numeric_limits<double>::infinity();
  for (long long attempt_index = 0; attempt_index <= options.restarts; ++attempt_index) {
    if (attempt_index > 0) {
      if (std::chrono::steady_clock::now() > deadline) break;
      restartConfiguration(attempt_index, rng, q_);
      ++result.restarts;
    }
    const Status attempt_status =
        attempt(task, target, options, limits, attempt_index == options.restarts, deadline, rng, result);
    if (attempt_status == Status::kConverged) {
      q = q_;
      return finish(Status::kConverged);
    }
    if (weighted_.weightedError().squaredNorm() < best_v) {
      best_v = weighted_.weightedError().squaredNorm();
      best_q_ = q_;
      status = attempt_status;
    }
  }
  q = best_q_;
  evaluate(task, target, best_q_);
  return finish(status);
}

}  // namespace handarm::ik
