#include "handarm/ik/msdls.hpp"

#include <cmath>
#include <stdexcept>

namespace handarm::ik {

const char* incrementEvaluationName(IncrementEvaluation evaluation) {
  return evaluation == IncrementEvaluation::kOnce ? "once" : "every_iteration";
}

IncrementEvaluation parseIncrementEvaluation(const std::string& name, const std::string& what) {
  if (name == "every_iteration") return IncrementEvaluation::kEveryIteration;
  if (name == "once") return IncrementEvaluation::kOnce;
  throw std::invalid_argument(what + " is '" + name + "'; it must be every_iteration or once");
}

double optimalIncrement(const Eigen::VectorXd& singular_values, double singular_threshold, double max_joint_step,
                        double q_norm, double x_norm, double dx_allowable) {
  if (singular_values.size() == 0 || !(singular_values[0] > 0)) return dx_allowable;
  double smallest = singular_values[0];  // σ_r: the smallest nonzero singular value, r = rank J (eq. 2)
  for (Eigen::Index i = 0; i < singular_values.size(); ++i) {
    if (singular_values[i] > singular_threshold * singular_values[0]) smallest = singular_values[i];
  }
  const double kappa = singular_values[0] / smallest;  // κ(J) = σ_1 / σ_r (eq. 6)
  if (!(q_norm > 0)) return dx_allowable;
  return std::min(kappa * max_joint_step / q_norm * x_norm, dx_allowable);  // eq. 7, then the allowable clamp
}

OptimalIncrement::OptimalIncrement(int task_dimension, int nq, double max_joint_step, double dx_allowable,
                                   IncrementEvaluation evaluation, double singular_threshold)
    : max_joint_step_(max_joint_step),
      dx_allowable_(dx_allowable),
      evaluation_(evaluation),
      singular_threshold_(singular_threshold),
      values_(task_dimension, nq) {}

double OptimalIncrement::fromSingularValues(const Eigen::VectorXd& singular_values, double q_norm, double x_norm) {
  if (once_) return *once_;
  const double dx_max =
      optimalIncrement(singular_values, singular_threshold_, max_joint_step_, q_norm, x_norm, dx_allowable_);
  if (evaluation_ == IncrementEvaluation::kOnce) once_ = dx_max;  // Algorithm 1 lines 1-5, before the loop
  return dx_max;
}

double OptimalIncrement::fromJacobian(const Eigen::MatrixXd& jacobian, double q_norm, double x_norm) {
  if (once_) return *once_;
  if (q_norm > 0 && max_joint_step_ / q_norm * x_norm >= dx_allowable_) {  // eq. 7 with κ = 1 already exceeds it
    if (evaluation_ == IncrementEvaluation::kOnce) once_ = dx_allowable_;
    return dx_allowable_;
  }
  values_.compute(jacobian);
  return fromSingularValues(values_.singularValues(), q_norm, x_norm);
}

Msdls::Msdls(const model::Model& model, int task_dimension, MsdlsOptions options)
    : Sdls(model, task_dimension,
           SdlsOptions{options.max_joint_step, std::numeric_limits<double>::infinity(), options.singular_threshold}),
      options_(options),
      increment_(task_dimension, model.nq(), options.max_joint_step, options.dx_allowable, options.increment_evaluation,
                 options.singular_threshold) {
  if (!(options_.dx_allowable > 0) || !(options_.max_joint_step > 0)) {
    throw std::invalid_argument("msdls: dx_allowable and max_joint_step must be positive");
  }
}

void Msdls::computeStep(const StepInput& input, Eigen::Ref<Eigen::VectorXd> dq) {
  decompose(input.jacobian);
  // Eq. 7: Δx_max from κ(J), Δq_max, ‖q‖ and ‖x_current‖, clamped to Δx_allowable.
  const double dx_max = increment_.fromSingularValues(svd().singularValues(), input.q.norm(), input.task_value_norm);
  clamped_error_ = input.error;
  clampNorm(clamped_error_, dx_max);
  selectivelyDampedStep(input.jacobian, clamped_error_, options_.max_joint_step, dq);
}

}  // namespace handarm::ik
