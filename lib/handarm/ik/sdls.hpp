// Selectively damped least squares (Buss & Kim 2005, "Selectively Damped Least Squares for Inverse
// Kinematics", J. Graphics Tools 10(3)): each singular direction of J gets its own bound on the joint
// motion, from how far that direction would move the end effectors.
#pragma once

#include <Eigen/SVD>

#include "handarm/ik/solver.hpp"

namespace handarm::ik {

struct SdlsOptions {
  double gamma_max = M_PI / 4;  // γ_max: the largest joint change of one step (rad), Buss & Kim's π/4
  // Clamp of the task error to this norm before the step (Buss & Kim clamp each target's Δs); infinity: none.
  double max_error_norm = std::numeric_limits<double>::infinity();
  double singular_threshold = 1e-12;  // relative to σ_1: smaller singular values are dropped
};

class Sdls : public Solver {
 public:
  Sdls(const model::Model& model, int task_dimension, SdlsOptions options = {});
  const char* name() const override { return "sdls"; }
  void computeStep(const StepInput& input, Eigen::Ref<Eigen::VectorXd> dq) override;

 protected:
  // The SVD of J, which selectivelyDampedStep then uses.
  void decompose(const Eigen::MatrixXd& jacobian) { svd_.compute(jacobian); }
  // The SDLS step for an (already clamped) error with the bound γ_max, from the last decompose(J).
  void selectivelyDampedStep(const Eigen::MatrixXd& jacobian, const Eigen::VectorXd& error, double gamma_max,
                             Eigen::Ref<Eigen::VectorXd> dq);
  const Eigen::JacobiSVD<Eigen::MatrixXd>& svd() const { return svd_; }
  const SdlsOptions& sdlsOptions() const { return options_; }
  Eigen::VectorXd clamped_error_;

 private:
  SdlsOptions options_;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd_;
  Eigen::VectorXd rho_, phi_;
};

// Scales v so that its largest absolute component is at most `bound` (Buss & Kim's ClampMaxAbs).
void clampMaxAbs(Eigen::Ref<Eigen::VectorXd> v, double bound);
// Scales v so that its norm is at most `bound` (ClampMag).
void clampNorm(Eigen::Ref<Eigen::VectorXd> v, double bound);
// Σ over the 3-vector blocks of v of their norms: a task of dimension 3k is k "end effectors" (a
// position, an orientation, a fingertip distance triple), as Buss & Kim sum over end effectors.
double blockNormSum(const Eigen::Ref<const Eigen::VectorXd>& v);

}  // namespace handarm::ik
