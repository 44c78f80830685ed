// The force feedback loop of the memo's Fig. 4 (§4.5): the force error e_F = F_d − F passes through the
// compliance K_F into the task reference of the Jacobian-transpose scheme, per component.
//
// The figure is lost in the scan; the text says only "a further feedback loop is added to the scheme"
// with "K_F a compliance matrix which represents a model of the manipulator-environment interaction".
// Two readings, both offered:
//   kProportional: x_ref = x_d + K_F e_F (K_F in m/N). Literal, but against a stiff environment of
//                  stiffness k it leaves a force error F_d k K_F / (1 + k K_F) ≠ F_d unless K_F → ∞, and
//                  with a one-step kinematic lag it diverges once k K_F > 1.
//   kIntegral:     x_ref = x_d + ∫ K_F e_F dt (K_F in m/(N s)), in discrete time Δx_n = Δx_{n−1} +
//                  T K_F e_F,n. Drives F to F_d exactly for any stiffness, stable for T k K_F < 2, and
//                  in free space moves towards the contact at the speed K_F F_d — the memo's force task
//                  has "no motion specifications at the task level: only the requirement to exert a
//                  force". This is the default.
//
// Sign convention (docs/models.md §4): F and F_d are the force the environment exerts on the robot (the
// fingertip sensor's reading; the memo's "force along the negative x direction" against a wall at
// x = 1.05 reached by moving +x). Pushing further into a surface makes that reaction more negative
// along the motion, so a positive compliance needs the minus sign: Δx = −K_F e_F (integrated or not).
// A robot that should press harder than it does (F_d more negative than F) therefore moves on.
#pragma once

#include <Eigen/Core>

#include "handarm/ik/task.hpp"

namespace handarm::ik {

struct ForceLoopOptions {
  enum class Law { kIntegral, kProportional };
  Law law = Law::kIntegral;
  // Diagonal of K_F, per base-frame axis; 0 leaves that component purely motion-controlled.
  Eigen::Vector3d compliance = Eigen::Vector3d::Zero();
  double period = 0.005;  // T of the integral law (s)
};

class ForceLoop {
 public:
  explicit ForceLoop(ForceLoopOptions options = {});

  // One control period: e_F = F_d − F and the new reference offset Δx (both forces on the robot).
  void update(const Eigen::Vector3d& desired_force, const Eigen::Vector3d& measured_force);
  // x_ref = x_d + Δx, on a target's position (the orientation and the distances are left alone).
  void apply(Target& target) const { target.pose.translation() += offset_; }

  const Eigen::Vector3d& offset() const { return offset_; }
  const Eigen::Vector3d& forceError() const { return force_error_; }
  void reset();

 private:
  ForceLoopOptions options_;
  Eigen::Vector3d offset_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d force_error_ = Eigen::Vector3d::Zero();
};

}  // namespace handarm::ik
