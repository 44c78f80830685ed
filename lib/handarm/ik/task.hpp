// Tasks: what the kinematic inversion drives to its goal. A task maps q to a task value x(q) and gives
// the tracking error e = x_d − x (memo eq. 5) and the task Jacobian J = ∂x/∂q (memo eq. 3), both in the
// base frame, evaluated on a Data that forwardKinematics has filled.
#pragma once

#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "handarm/model/kinematics.hpp"

namespace handarm::ik {

// The goal of a task. Position tasks read pose.translation(); pose tasks the whole pose; the
// whole-hand task (memo §4.6) also the fingertip distances.
struct Target {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  Eigen::Vector3d distances = Eigen::Vector3d::Zero();  // d12, d23, d31 (m)
  // ẋ_d for the feed-forward term of memo eq. 8 (task dimension), or empty for none.
  Eigen::VectorXd velocity;
};

class Task {
 public:
  virtual ~Task() = default;
  virtual int dimension() const = 0;
  // e = x_d − x(q) and J(q) at the configuration of the last forwardKinematics on `data`.
  // Orientation errors are rotation vectors (axis · angle, base frame), never Euler-angle differences.
  virtual void evaluate(const model::Data& data, const Target& target, Eigen::Ref<Eigen::VectorXd> error,
                        Eigen::Ref<Eigen::MatrixXd> jacobian) const = 0;
  // The task value x(q) that the error is measured from (used for ‖x_current‖, finger paper eq. 7).
  virtual double valueNorm(const model::Data& data) const = 0;
  // x(q) as a goal: the target this configuration meets with zero error (the start of a trajectory,
  // the achieved value a figure plots). Velocity untouched.
  virtual void valueAt(const model::Data& data, Target& target) const = 0;
  // Split of an error into its translational (m) and rotational (rad) size, for convergence tests.
  virtual double positionError(const Eigen::Ref<const Eigen::VectorXd>& error) const = 0;
  virtual double orientationError(const Eigen::Ref<const Eigen::VectorXd>& error) const = 0;

  // False, with the reason, when the target lies provably outside the workspace by more than `tolerance` (m,
  // the solve's position tolerance: a goal that close to the reach can still converge), so that a solve can
  // answer "unreachable" at once instead of iterating.
  virtual bool withinReach(const Target& target, double tolerance, std::string& why) const = 0;

  // The memo's K_E: one non-negative weight per task component (diagonal stiffness). Default 1.
  const Eigen::VectorXd& weights() const { return weights_; }
  void setWeights(const Eigen::VectorXd& weights);

 protected:
  explicit Task(int dimension) : weights_(Eigen::VectorXd::Ones(dimension)) {}

 private:
  Eigen::VectorXd weights_;
};

// A sphere that holds every position a point fixed in a frame can reach: centred on the first moving
// joint (whose place does not depend on q), with the radius that the triangle inequality allows
// (the lengths of the link offsets after it, the prismatic strokes and the point's offset).
class ReachSphere {
 public:
  ReachSphere(const model::Model& model, int frame, const Eigen::Vector3d& point);
  // Within the sphere grown by `tolerance` (m) and the round-off of its radius.
  bool contains(const Eigen::Vector3d& position, double tolerance, std::string& why) const;

 private:
  Eigen::Vector3d centre_ = Eigen::Vector3d::Zero();
  double radius_ = 0.0;
};

// What the position and the pose task share: a point fixed in a frame, its reach sphere, ‖x‖.
class PointTask : public Task {
 public:
  double valueNorm(const model::Data& data) const override { return (data.oMf[frame_] * point_).norm(); }
  bool withinReach(const Target& target, double tolerance, std::string& why) const override {
    return reach_.contains(target.pose.translation(), tolerance, why);
  }
  int frame() const { return frame_; }
  const Eigen::Vector3d& point() const { return point_; }

 protected:
  PointTask(int dimension, const model::Model& model, const std::string& frame, const Eigen::Vector3d& point);
  // The point in the base frame at the data.
  Eigen::Vector3d position(const model::Data& data) const { return data.oMf[frame_] * point_; }

  const model::Model& model_;
  int frame_;
  Eigen::Vector3d point_;

 private:
  ReachSphere reach_;
};

// The position of a point fixed in a frame: x ∈ R³.
class PositionTask : public PointTask {
 public:
  PositionTask(const model::Model& model, const std::string& frame,
               const Eigen::Vector3d& point = Eigen::Vector3d::Zero())
      : PointTask(3, model, frame, point) {}
  int dimension() const override { return 3; }
  void evaluate(const model::Data& data, const Target& target, Eigen::Ref<Eigen::VectorXd> error,
                Eigen::Ref<Eigen::MatrixXd> jacobian) const override;
  void valueAt(const model::Data& data, Target& target) const override;
  double positionError(const Eigen::Ref<const Eigen::VectorXd>& error) const override { return error.norm(); }
  double orientationError(const Eigen::Ref<const Eigen::VectorXd>&) const override { return 0.0; }
};

// The full pose of a frame (with a point offset): e = [p_d − p; log(R_d Rᵀ)] ∈ R⁶, linear part first,
// matching the geometric Jacobian's rows.
class PoseTask : public PointTask {
 public:
  PoseTask(const model::Model& model, const std::string& frame, const Eigen::Vector3d& point = Eigen::Vector3d::Zero())
      : PointTask(6, model, frame, point) {}
  int dimension() const override { return 6; }
  void evaluate(const model::Data& data, const Target& target, Eigen::Ref<Eigen::VectorXd> error,
                Eigen::Ref<Eigen::MatrixXd> jacobian) const override;
  void valueAt(const model::Data& data, Target& target) const override;
  double positionError(const Eigen::Ref<const Eigen::VectorXd>& error) const override { return error.head<3>().norm(); }
  double orientationError(const Eigen::Ref<const Eigen::VectorXd>& error) const override {
    return error.tail<3>().norm();
  }
};

// Rotation vector ω with exp([ω]×) = R, |ω| ≤ π; accurate near 0 and π.
Eigen::Vector3d rotationVector(const Eigen::Matrix3d& rotation);

}  // namespace handarm::ik
