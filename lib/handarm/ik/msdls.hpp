// MSDLS (finger paper §II): SDLS whose task increment is not fixed but the optimal Δx_max of eq. 7,
// clamped to the physically allowable Δx_allowable.
#pragma once

#include "handarm/ik/sdls.hpp"

namespace handarm::ik {

struct MsdlsOptions {
  double dq_max = M_PI / 4;           // Δq_max: the largest joint change of one step (rad); SDLS's γ_max
  double dx_allowable = 1e-3;         // Δx_allowable (m): the figures' Δx_max = 1 mm
  double singular_threshold = 1e-12;  // relative to σ_1
};

// Finger paper eq. 7: ‖Δx_max‖ = κ(J) ‖Δq_max‖ / ‖q‖ · ‖x_current‖, κ = σ_1 / σ_r, clamped to
// Δx_allowable. At ‖q‖ = 0 (the outstretched finger) eq. 7 is unbounded and gives Δx_allowable.
double optimalIncrement(const Eigen::VectorXd& singular_values, double singular_threshold, double dq_max, double q_norm,
                        double x_norm, double dx_allowable);

class Msdls : public Sdls {
 public:
  Msdls(const model::Model& model, int task_dimension, MsdlsOptions options = {});
  const char* name() const override { return "msdls"; }
  void computeStep(const StepInput& input, Eigen::Ref<Eigen::VectorXd> dq) override;

 private:
  MsdlsOptions options_;
};

}  // namespace handarm::ik
