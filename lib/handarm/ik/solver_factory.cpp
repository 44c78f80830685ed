#include "handarm/ik/solver_factory.hpp"

#include <stdexcept>

namespace handarm::ik {

void SolverSettings::setMaxStep(double step) {
  jacobian_transpose.max_error_norm = step;
  sdls.max_error_norm = step;
  msdls.dx_allowable = step;
  jt_msdls.dx_allowable = step;
  switched.near.dx_allowable = step;
}

void SolverSettings::setMaxJointStep(double step) {
  msdls.max_joint_step = step;
  jt_msdls.max_joint_step = step;
  switched.near.max_joint_step = step;
}

void SolverSettings::setIncrementEvaluation(IncrementEvaluation evaluation) {
  msdls.increment_evaluation = evaluation;
  jt_msdls.increment_evaluation = evaluation;
  switched.near.increment_evaluation = evaluation;
}

const std::vector<std::string>& solverNames() {
  static const std::vector<std::string> names = {"jt",  "jt-fixed", "jt-optimal", "jt-matrix", "pinv",
                                                 "dls", "sdls",     "msdls",      "jt-msdls",  "switched"};
  return names;
}

std::unique_ptr<Solver> makeSolver(const std::string& name, const model::Model& model, int task_dimension,
                                   const SolverSettings& settings) {
  const auto jacobianTranspose = [&](JacobianTransposeOptions::Gain gain) {
    JacobianTransposeOptions options = settings.jacobian_transpose;
    options.gain = gain;
    return std::make_unique<JacobianTranspose>(model, task_dimension, options);
  };
  if (name == "jt") return jacobianTranspose(JacobianTransposeOptions::Gain::kAdaptive);
  if (name == "jt-fixed") return jacobianTranspose(JacobianTransposeOptions::Gain::kFixed);
  if (name == "jt-optimal") return jacobianTranspose(JacobianTransposeOptions::Gain::kOptimalScale);
  if (name == "jt-matrix") return jacobianTranspose(JacobianTransposeOptions::Gain::kMatrix);
  if (name == "pinv") return std::make_unique<Pseudoinverse>(model, task_dimension, settings.pseudoinverse);
  if (name == "dls") return std::make_unique<DampedLeastSquares>(model, task_dimension, settings.damped_least_squares);
  if (name == "sdls") return std::make_unique<Sdls>(model, task_dimension, settings.sdls);
  if (name == "msdls") return std::make_unique<Msdls>(model, task_dimension, settings.msdls);
  if (name == "jt-msdls") return std::make_unique<JtMsdls>(model, task_dimension, settings.jt_msdls);
  if (name == "switched") return std::make_unique<Switched>(model, task_dimension, settings.switched);
  std::string known;
  for (const std::string& n : solverNames()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown solver '" + name + "' (solvers: " + known + ")");
}

}  // namespace handarm::ik
