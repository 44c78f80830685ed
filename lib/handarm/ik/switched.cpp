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
      near_(model, task_dimension, options.near),
      far_increment_(task_dimension, model.nq(), options.near.max_joint_step, options.near.dx_allowable,
                     options.near.increment_evaluation, options.near.singular_threshold),
      far_error_(task_dimension) {
  if (!(options_.switch_distance > 0)) throw std::invalid_argument("switched: switch_distance must be positive");
}

void Switched::computeStep(const StepInput& input, Eigen::Ref<Eigen::VectorXd> dq) {
  near_phase_ = input.error.norm() < options_.switch_distance;
  if (near_phase_) {
    near_.computeStep(input, dq);
    return;
  }
  // Algorithm 1 lines 8-9 with the Δx_max of eq. 7 (lines 1-5).
  far_error_ = input.error;
  clampNorm(far_error_, far_increment_.fromJacobian(input.jacobian, input.q.norm(), input.task_value_norm));
  far_.computeStep(StepInput{input.q, far_error_, input.jacobian, input.velocity, input.task_value_norm}, dq);
}

void Switched::startDescent() {
  far_increment_.reset();
  near_.startDescent();
}

}  // namespace handarm::ik
