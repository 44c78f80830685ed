#include "handarm/ik/switched.hpp"

#include <stdexcept>

namespace handarm::ik {
namespace {

JacobianTransposeOptions farOptions(const SwitchedOptions& options) {
  JacobianTransposeOptions far;
  far.gain = JacobianTransposeOptions::Gain::kOptimalScale;  // eq. 13
  far.max_error_norm = options.near.dx_allowable;            // the straight line of Δx_max increments
  return far;
}

}  // namespace

Switched::Switched(const model::Model& model, int task_dimension, SwitchedOptions options)
    : Solver(model, task_dimension),
      options_(options),
      far_(model, task_dimension, farOptions(options)),
      near_(model, task_dimension, options.near) {
  if (!(options_.switch_distance > 0)) throw std::invalid_argument("switched: switch_distance must be positive");
}

void Switched::computeStep(const StepInput& input, Eigen::Ref<Eigen::VectorXd> dq) {
  near_phase_ = input.error.norm() < options_.switch_distance;
  if (near_phase_) {
    near_.computeStep(input, dq);
  } else {
    far_.computeStep(input, dq);
  }
}

}  // namespace handarm::ik
