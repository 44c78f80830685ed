// MSDLS (finger paper §II): SDLS whose task increment is not fixed but the optimal Δx_max of eq. 7,
// clamped to the physically allowable Δx_allowable.
#pragma once

#include <optional>
#include <string>

#include <Eigen/SVD>

#include "handarm/ik/sdls.hpp"

namespace handarm::ik {

// When eq. 7 is evaluated. The paper's text (§II) updates Δx_max "using this updating" as the solve goes;
// Algorithm 1 computes it in lines 1-5, before its loop (lines 7-33), from the start's σ, q and x.
enum class IncrementEvaluation {
  kEveryIteration,  // eq. 7 at every step, from that step's J, q and x_current
  kOnce,            // Algorithm 1 lines 1-5: once per descent (per solve attempt), at its first step
};
const char* incrementEvaluationName(IncrementEvaluation evaluation);  // "every_iteration", "once"
// The evaluation of a name; std::invalid_argument naming `what`, the value and the choices otherwise.
IncrementEvaluation parseIncrementEvaluation(const std::string& name, const std::string& what);

// Δq_max is the paper's only bound on the joints; it gives no value. The default, π/4, is the γ_max of Buss &
// Kim's SDLS [11] that MSDLS extends. With it eq. 7 allows ≈ 28 mm on the finger of §V, so Δx_allowable wins
// and MSDLS steps as SDLS with a clamp; with ≈ 0.01 rad eq. 7 limits the step (docs/figures.md).
struct MsdlsOptions {
  double max_joint_step = M_PI / 4;  // Δq_max: eq. 7, and the largest joint change of one step (rad, SDLS's γ_max)
  double dx_allowable = 1e-3;        // Δx_allowable (m): the figures' Δx_max = 1 mm
  IncrementEvaluation increment_evaluation = IncrementEvaluation::kEveryIteration;
  double singular_threshold = 1e-12;  // relative to σ_1
};

// Finger paper eq. 7: ‖Δx_max‖ = κ(J) ‖Δq_max‖ / ‖q‖ · ‖x_current‖, κ = σ_1 / σ_r over the nonzero singular
// values (r = rank J: those above singular_threshold · σ_1), clamped to Δx_allowable. At ‖q‖ = 0 (the
// outstretched finger) eq. 7 is unbounded and gives Δx_allowable.
double optimalIncrement(const Eigen::VectorXd& singular_values, double singular_threshold, double max_joint_step,
                        double q_norm, double x_norm, double dx_allowable);

// Eq. 7 as a solver evaluates it: every step, or once per descent (IncrementEvaluation).
class OptimalIncrement {
 public:
  OptimalIncrement(int task_dimension, int nq, double max_joint_step, double dx_allowable,
                   IncrementEvaluation evaluation, double singular_threshold);
  // A new descent: the next step evaluates eq. 7 again.
  void reset() { once_.reset(); }
  // Δx_max from the singular values of J (a solver that has the SVD).
  double fromSingularValues(const Eigen::VectorXd& singular_values, double q_norm, double x_norm);
  // Δx_max from J, its singular values computed only when κ could matter: κ ≥ 1, so when
  // Δq_max / ‖q‖ · ‖x‖ ≥ Δx_allowable already, the clamp wins whatever J is (the plain JT phase of the
  // switched method needs no SVD then).
  double fromJacobian(const Eigen::MatrixXd& jacobian, double q_norm, double x_norm);

 private:
  double max_joint_step_, dx_allowable_;
  IncrementEvaluation evaluation_;
  double singular_threshold_;
  std::optional<double> once_;
  Eigen::JacobiSVD<Eigen::MatrixXd> values_;  // singular values only
};

class Msdls : public Sdls {
 public:
  Msdls(const model::Model& model, int task_dimension, MsdlsOptions options = {});
  const char* name() const override { return "msdls"; }
  void computeStep(const StepInput& input, Eigen::Ref<Eigen::VectorXd> dq) override;
  void startDescent() override { increment_.reset(); }

 private:
  MsdlsOptions options_;
  OptimalIncrement increment_;
};

}  // namespace handarm::ik
