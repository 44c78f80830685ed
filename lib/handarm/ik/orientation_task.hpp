// The orientation of a frame, a task that a stack adds below the memo's one (task_stack.hpp) beside task.hpp's
// position and pose tasks.
#pragma once

#include <string>

#include "handarm/ik/task.hpp"

namespace handarm::ik {

// The orientation of a frame: e = log(R_d Rᵀ) ∈ R³ (base frame, as PoseTask's rotational part), J the geometric
// Jacobian's angular rows.
class OrientationTask : public Task {
 public:
  OrientationTask(const model::Model& model, const std::string& frame);
  int dimension() const override { return 3; }
  void evaluate(const model::Data& data, const Target& target, Eigen::Ref<Eigen::VectorXd> error,
                Eigen::Ref<Eigen::MatrixXd> jacobian) const override;
  double valueNorm(const model::Data&) const override { return 0.0; }
  void valueAt(const model::Data& data, Target& target) const override;
  double positionError(const Eigen::Ref<const Eigen::VectorXd>&) const override { return 0.0; }
  double orientationError(const Eigen::Ref<const Eigen::VectorXd>& error) const override { return error.norm(); }
  bool withinReach(const Target&, double, std::string&) const override { return true; }

 private:
  const model::Model& model_;
  int frame_;
  mutable model::Matrix6Xd frame_jacobian_;  // evaluate's workspace
};

}  // namespace handarm::ik
