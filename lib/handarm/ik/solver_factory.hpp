// Solvers by name, for the command line and the configs.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "handarm/ik/damped_least_squares.hpp"
#include "handarm/ik/jacobian_transpose.hpp"
#include "handarm/ik/jt_msdls.hpp"
#include "handarm/ik/msdls.hpp"
#include "handarm/ik/pseudoinverse.hpp"
#include "handarm/ik/sdls.hpp"
#include "handarm/ik/switched.hpp"

namespace handarm::ik {

// The parameters of every solver; makeSolver uses the part its solver needs (the gain of `jacobian_transpose`
// is set by the name: jt, jt-fixed, jt-optimal, jt-matrix).
struct SolverSettings {
  JacobianTransposeOptions jacobian_transpose;
  PseudoinverseOptions pseudoinverse;
  DampedLeastSquaresOptions damped_least_squares;
  SdlsOptions sdls;
  MsdlsOptions msdls;
  JtMsdlsOptions jt_msdls;
  SwitchedOptions switched;

  // Δx_max (finger paper): the task-error clamp of every solver that has one (m).
  void setMaxStep(double step);
  // Δq_max (finger paper eq. 7, rad): the joint-step bound of msdls, jt-msdls and switched.
  void setMaxJointStep(double step);
  // When those three evaluate eq. 7.
  void setIncrementEvaluation(IncrementEvaluation evaluation);
};

// "jt" (memo eq. 11), "jt-fixed" (eq. 9/10), "jt-optimal" (finger paper eq. 13), "jt-matrix" (memo §7's
// matrix gain), "pinv" (memo eq. 4),
// "dls", "sdls", "msdls", "jt-msdls" (Algorithm 1), "switched".
const std::vector<std::string>& solverNames();

// Throws std::invalid_argument naming the known solvers for an unknown name.
std::unique_ptr<Solver> makeSolver(const std::string& name, const model::Model& model, int task_dimension,
                                   const SolverSettings& settings = {});

}  // namespace handarm::ik
