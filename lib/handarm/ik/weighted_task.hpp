// The task at one configuration as a step sees it: e and J (memo eq. 5, eq. 12), and the same weighted
// by √K_E, e_w = √K_E e, J_w = √K_E J and √K_E ẋ_d, so that J_wᵀ e_w = Jᵀ K_E e (eq. 9) and
// ‖e_w‖² = 2 V (eq. 6). The one place the weighting is written; the solvers and the hand-arm controller
// both read it. Sized at construction; evaluate() allocates nothing.
#pragma once

#include <Eigen/Core>

#include "handarm/ik/task.hpp"
#include "handarm/model/kinematics.hpp"

namespace handarm::ik {

struct StepInput;

class WeightedTask {
 public:
  WeightedTask(int task_dimension, int nq);

  // From the forward kinematics in `data` (already run at the configuration) and the goal.
  void evaluate(const Task& task, const model::Data& data, const Target& target);

  // What a solver's computeStep gets at q (q must outlive the returned view).
  StepInput stepInput(const Eigen::VectorXd& q) const;

  const Eigen::VectorXd& error() const { return error_; }        // e = x_d − x(q)
  const Eigen::MatrixXd& jacobian() const { return jacobian_; }  // J
  const Eigen::VectorXd& weightedError() const { return weighted_error_; }
  const Eigen::MatrixXd& weightedJacobian() const { return weighted_jacobian_; }
  const Eigen::VectorXd& weightedVelocity() const { return weighted_velocity_; }  // zero without ẋ_d
  double valueNorm() const { return value_norm_; }                                // ‖x(q)‖ (finger paper eq. 7)

 private:
  Eigen::VectorXd error_, sqrt_weights_, weighted_error_, weighted_velocity_;
  Eigen::MatrixXd jacobian_, weighted_jacobian_;
  double value_norm_ = 0.0;
};

}  // namespace handarm::ik
