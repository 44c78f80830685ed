// The finger paper's switched method (§III-IV, Fig. 2): the plain Jacobian transpose with the optimal
// scale of eq. 13 while the goal is far (‖Δx‖ ≥ ε_switch), the JT-MSDLS of Algorithm 1 near it, where
// the plain JT "shatters". Both phases step by the same Δx_max (eq. 7, clamped to Δx_allowable), as the
// paper's Figs. 2-3 compare the methods at one increment.
#pragma once

#include "handarm/ik/jacobian_transpose.hpp"
#include "handarm/ik/jt_msdls.hpp"

namespace handarm::ik {

struct SwitchedOptions {
  // ε_switch (m). The paper's "ε ≃ 0.08" is its convergence threshold in mm; it gives no separate
  // switching distance, so this is our choice: a few of the 1 mm increments.
  double switch_distance = 5e-3;
  JtMsdlsOptions near;  // also sets the far phase's increment: eq. 7 with its Δq_max, Δx_allowable, evaluation
};

class Switched : public Solver {
 public:
  Switched(const model::Model& model, int task_dimension, SwitchedOptions options = {});
  const char* name() const override { return "switched"; }
  void computeStep(const StepInput& input, Eigen::Ref<Eigen::VectorXd> dq) override;
  // Whether the last step was taken by JT-MSDLS.
  bool nearPhase() const { return near_phase_; }
  void startDescent() override;

 private:
  SwitchedOptions options_;
  JacobianTranspose far_;
  JtMsdls near_;
  OptimalIncrement far_increment_;
  Eigen::VectorXd far_error_;
  bool near_phase_ = false;
};

}  // namespace handarm::ik
