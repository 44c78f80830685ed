// The Jacobian transpose as MSDLS (finger paper §IV, Algorithm 1): the JT step split along the singular
// vectors of J, each component damped when it would overshoot, with the optimal increment of eq. 7.
#pragma once

#include <Eigen/SVD>

#include "handarm/ik/msdls.hpp"
#include "handarm/ik/solver.hpp"

namespace handarm::ik {

struct JtMsdlsOptions {
  double max_joint_step = M_PI / 4;  // Δq_max (rad): eq. 7, lines 18-20 and 29-31 (MsdlsOptions says why π/4)
  double dx_allowable = 1e-3;        // Δx_allowable (m)
  IncrementEvaluation increment_evaluation = IncrementEvaluation::kEveryIteration;  // lines 1-5: when
  double exponent = 2.0;              // n of eq. 19 (the paper gives no value: our choice)
  double singular_threshold = 1e-12;  // relative to σ_1
};

class JtMsdls : public Solver {
 public:
  JtMsdls(const model::Model& model, int task_dimension, JtMsdlsOptions options = {});
  const char* name() const override { return "jt-msdls"; }
  void computeStep(const StepInput& input, Eigen::Ref<Eigen::VectorXd> dq) override;
  void startDescent() override { increment_.reset(); }

 private:
  JtMsdlsOptions options_;
  OptimalIncrement increment_;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd_;
  Eigen::VectorXd dx_, rho_, phi_, jjt_dx_, jt_dx_;
};

}  // namespace handarm::ik
