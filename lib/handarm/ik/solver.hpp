// The one interface every IK solver of both papers shares: a step (Δq from q, the task's error and
// Jacobian) and a solve (iterate the step to a tolerance or a limit). Each solver lives in its own file
// and only implements `computeStep`; the iteration, joint limits, stuck detection and escape, random
// restarts and timing are here, the same for all.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "handarm/ik/task.hpp"
#include "handarm/ik/weighted_task.hpp"
#include "handarm/model/kinematics.hpp"

namespace handarm::ik {

// A random engine seeded when first drawn from: seeding a mt19937_64 (312 words) costs about 1 us, as much as
// the rest of a converging 3-joint solve's bookkeeping, and most solves never draw (no escape, no restart).
class SeededOnFirstDraw {
 public:
  explicit SeededOnFirstDraw(std::uint64_t seed) : seed_(seed) {}
  std::mt19937_64& engine() {
    if (!engine_) engine_.emplace(seed_);
    return *engine_;
  }

 private:
  std::uint64_t seed_;
  std::optional<std::mt19937_64> engine_;
};

enum class Status {
  kConverged,       // within tolerance
  kIterationLimit,  // max_iterations (or the time budget) ran out
  kStuck,           // q̇ = 0 while e ≠ 0 (memo §3) and the escapes did not help
  kUnreachable,     // the goal lies outside the workspace
  kInvalidInput,    // NaN, wrong sizes
};
const char* statusName(Status status);  // "converged", "iteration_limit", "stuck", "unreachable", "invalid_input"

// The defaults are the settings that solve fastest with every target solved (bench/RESULTS.md,
// docs/benchmarks.md): short attempts, a stalled attempt handed over to a random restart, restarts
// while the time budget lasts.
struct SolveOptions {
  double position_tolerance = 1e-6;     // m
  double orientation_tolerance = 1e-6;  // rad
  // Per attempt; unset: the solver's own cap (Solver::defaultAttemptLimits: 20 for dls, whose descent either
  // converges in a few steps or is better restarted; 1000 for the others, which converge linearly).
  std::optional<int> max_iterations;
  bool respect_position_limits = true;  // every iterate is clamped into [lower, upper]
  // A line search on V = ½ eᵀ K_E e (memo eq. 6): a step that increases V is halved, up to this many
  // times. 0 takes every step as the solver gives it.
  int max_backtracks = 0;
  // Stuck: ‖Δq‖ below this (after clamping) while not converged. Escape: a random joint-space
  // perturbation of this size (rad or m) per joint, up to max_escapes times (the memo's way out of
  // K_E e ∈ Null(Jᵀ): a constraint added in joint space).
  double stuck_step = 1e-12;
  double escape_perturbation = 0.1;
  int max_escapes = 3;
  // Stalled: V fell by less than this fraction in each of `stall_iterations` consecutive steps. While
  // restarts are left, a stalled attempt gives way to the next one. 0 iterations: never; unset: the
  // solver's own (2 for dls, 0 for the others).
  double stall_decrease = 0.1;
  std::optional<int> stall_iterations;
  // Restarts within the joint limits while time is left (TRAC-IK-style): the first attempt starts from
  // the given q, restart k from the k-th point of a Halton sequence over the joint box, shifted by a random
  // offset drawn from `seed` (independent draws clump, so that the few restart points of a solve left parts
  // of the joint space unvisited: 2.1 restarts per Puma pose against 1.7). By default as many as the time
  // budget allows. The budget is wall time for all attempts (infinity: none); 20 ms is ~7x the
  // slowest of 2,000 random Puma poses on an idle machine, and leaves room for a busy one.
  int restarts = std::numeric_limits<int>::max();
  double time_budget_us = 20000;
  std::uint64_t seed = 1;
  // Called after every iteration with the attempt's q and raw task error e (for traces of a solve,
  // as the finger paper's figures plot them per iteration); null: nothing is called.
  const std::function<void(int iteration, const Eigen::VectorXd& q, const Eigen::VectorXd& error)>* observer = nullptr;
};

// The iteration cap and stall detection of one attempt.
struct AttemptLimits {
  int max_iterations = 1000;
  int stall_iterations = 0;
};

struct SolveResult {
  Status status = Status::kInvalidInput;
  int iterations = 0;                                                  // steps taken, over all attempts
  int restarts = 0;                                                    // attempts after the first
  double position_error = std::numeric_limits<double>::infinity();     // m, of the returned q
  double orientation_error = std::numeric_limits<double>::infinity();  // rad
  double time_us = 0.0;
  std::string message;  // why, for invalid_input and unreachable
};

// What a step sees: everything weighted by K_E, i.e. e_w = √K_E e and J_w = √K_E J, so that
// J_wᵀ e_w = Jᵀ K_E e (memo eq. 9) and ‖e_w‖² = 2 V (eq. 6); WeightedTask computes them.
struct StepInput {
  const Eigen::VectorXd& q;
  const Eigen::VectorXd& error;
  const Eigen::MatrixXd& jacobian;
  const Eigen::VectorXd& velocity;  // √K_E ẋ_d (zero when the target has none)
  double task_value_norm;           // ‖x_current‖ (finger paper eq. 7)
};

class Solver {
 public:
  Solver(const model::Model& model, int task_dimension);
  virtual ~Solver() = default;
  Solver(const Solver&) = delete;
  Solver& operator=(const Solver&) = delete;

  virtual const char* name() const = 0;

  // One increment Δq for the task at q (forward kinematics is run on the solver's own Data).
  void step(const Task& task, const Target& target, const Eigen::VectorXd& q, Eigen::Ref<Eigen::VectorXd> dq);

  // Iterates from q (in/out) to the target. Never throws for bad input: reports kInvalidInput.
  SolveResult solve(const Task& task, const Target& target, Eigen::Ref<Eigen::VectorXd> q,
                    const SolveOptions& options = {});

  const model::Model& model() const { return model_; }

  // The solver's own equation: Δq from the weighted error and Jacobian.
  virtual void computeStep(const StepInput& input, Eigen::Ref<Eigen::VectorXd> dq) = 0;
  int taskDimension() const { return task_dimension_; }
  // The iteration cap and stall detection of this solver's attempts where SolveOptions leaves them unset.
  virtual AttemptLimits defaultAttemptLimits() const { return {}; }
  // A descent begins (each attempt of a solve): a solver that keeps something from one step to the next
  // (the finger paper's Δx_max evaluated once, Algorithm 1 lines 1-5) starts afresh.
  virtual void startDescent() {}
  // Whether a solve's descent holds the joints at a limit that a step pushes past it (holdJointsAtLimits).
  virtual bool holdsJointsAtLimits() const { return false; }

 private:
  // Forward kinematics at q, then the weighted error and Jacobian into weighted_.
  void evaluate(const Task& task, const Target& target, const Eigen::VectorXd& q);
  bool converged(const Task& task, const SolveOptions& options) const;
  Status attempt(const Task& task, const Target& target, const SolveOptions& options, const AttemptLimits& limits,
                 bool last_attempt, std::chrono::steady_clock::time_point deadline, SeededOnFirstDraw& rng,
                 SolveResult& result);
  // The start of restart `restart` (1, 2, ...): the Halton point of that index, shifted by restart_shift_
  // (drawn from rng at the first restart of a solve).
  void restartConfiguration(long long restart, SeededOnFirstDraw& rng, Eigen::VectorXd& q);
  void clampToLimits(Eigen::VectorXd& q) const;
  // dq again with the Jacobian's columns of the joints at a limit that dq pushes past it taken out, until no
  // joint left in is pushed out.
  void holdJointsAtLimits(Eigen::Ref<Eigen::VectorXd> dq);

  const model::Model& model_;
  int task_dimension_;
  model::Data data_;
  WeightedTask weighted_;
  Eigen::VectorXd q_, q_previous_, best_q_, dq_;
  Eigen::MatrixXd held_jacobian_;  // the weighted Jacobian without the held joints' columns
  std::vector<int> halton_bases_;  // the first nq primes, one per joint
  Eigen::VectorXd restart_shift_;
};

}  // namespace handarm::ik
