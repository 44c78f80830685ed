#include "handarm/ik/msdls.hpp"

#include <cmath>
#include <stdexcept>

namespace handarm::ik {

double optimalIncrement(const Eigen::VectorXd& singular_values, double singular_threshold, double dq_max, double q_norm,
                        double x_norm, double dx_allowable) {
  if (singular_values.size() == 0 || !(singular_values[0] > 0)) return dx_allowable;
  double smallest = singular_values[0];  // σ_r: the smallest singular value of the rank
  for (Eigen::Index i = 0; i < singular_values.size(); ++i) {
    if (singular_values[i] > singular_threshold * singular_values[0]) smallest = singular_values[i];
  }
  const double kappa = singular_values[0] / smallest;
  if (!(q_norm > 0)) return dx_allowable;
  return std::min(kappa * dq_max / q_norm * x_norm, dx_allowable);  // eq. 7, then the allowable clamp
}

Msdls::Msdls(const model::Model& model, int task_dimension, MsdlsOptions options)
    : Sdls(model, task_dimension,
           SdlsOptions{options.dq_max, std::numeric_limits<double>::infinity(), options.singular_threshold}),
      options_(options) {
  if (!(options_.dx_allowable > 0) || !(options_.dq_max > 0)) {
    throw std::invalid_argument("msdls: dx_allowable and dq_max must be positive");
  }
}

void Msdls::computeStep(const StepInput& input, Eigen::Ref<Eigen::VectorXd> dq) {
  decompose(input.jacobian);
  const double dx_max = optimalIncrement(svd().singularValues(), options_.singular_threshold, options_.dq_max,
                                         input.q.norm(), input.task_value_norm, options_.dx_allowable);
  clamped_error_ = input.error;
  clampNorm(clamped_error_, dx_max);
  selectivelyDampedStep(input.jacobian, clamped_error_, options_.dq_max, dq);
}

}  // namespace handarm::ik
