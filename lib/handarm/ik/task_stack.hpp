// A stack of tasks with strict priorities (ours, beyond the memo's one task; what users of pink, mink and TSID
// expect): the memo's scheme on its task, the primary (level 1, a HandArmController or any VelocityController),
// and below it levels of lower priority, each solved in the null space of every level above. A stack with no
// lower level is its primary, bit for bit.
//
// The recursive formulation of Siciliano & Slotine (1991), with the augmented null space of Baerlocher & Boulic
// (2004) and each level's inverse damped as in Chiaverini (1997):
//   q̇ ← q̇_1                                   the primary's answer (memo Fig. 3)
//   for each level k = 2, 3, ...:
//     B_k = A_k N_{k−1}                          A_k: the level's tasks' Jacobians stacked, rows times √weight
//     q̇ ← q̇ + B_k^#(v_k − A_k q̇)                v_k = √weight · gain · e_k, the level's task velocity
//     N_k = N_{k−1} − B_k⁺ B_k                   N_1 = I − J_1⁺ J_1 of the primary's task
// B^# = Σ σ_i / (σ_i² + λ²) v_i u_iᵀ over B's singular values: a direction the levels above leave (nearly) no
// room for is not forced. B^#'s range lies in N_{k−1}'s, so a level never disturbs the levels above it (to first
// order); what it cannot get is its conflict, reported as unmetDemand() (‖v_k − A_k q̇‖ after the step, m/s and
// rad/s as the tasks' units) beside each task's error. Within a level the weights trade the tasks off (weighted
// least squares). What the levels add is scaled down where the sum would pass a joint's URDF velocity limit
// (the primary's answer is the memo's, limited by its own rule). Moving in the tangent null space of the primary's
// task still moves it at second order; the stack cancels that (the primary's error after the step with and
// without the lower levels, through J_1⁺), so that the levels below cost the primary nothing. The goal of a lower task
// is held where the task was at the first step (the palm's orientation, a posture), or set (setGoal). A step allocates
// nothing.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SVD>

#include "handarm/ik/velocity_controller.hpp"

namespace handarm::ik {

// One task below the primary: a frame's position, orientation or pose (task.hpp, orientation_task.hpp), or a
// posture of some joints (`task` null, `posture_joints` and `posture` given).
struct StackedTask {
  std::unique_ptr<Task> task;
  std::vector<int> posture_joints;  // q indices
  Eigen::VectorXd posture;          // their reference; empty: q at the first step
  int priority = 2;                 // 2, 3, ...: the level; 1 is the primary's
  double weight = 1.0;              // within its level
  double gain = 10.0;               // 1/s: v = gain · e
};

struct TaskStackOptions {
  double damping = 0.2;          // λ of each level's damped inverse (the level's units per rad)
  double rank_tolerance = 1e-9;  // singular values below this share of the largest span no direction
};

class TaskStack : public VelocityController {
 public:
  // Throws std::invalid_argument for a priority below 2, a non-positive weight or gain, a posture joint outside
  // the model, a posture reference of another size.
  TaskStack(std::unique_ptr<VelocityController> primary, std::vector<StackedTask> lower, TaskStackOptions options = {});

  void step(double time, const Eigen::Ref<const Eigen::VectorXd>& q, const Target& target,
            Eigen::Ref<Eigen::VectorXd> qdot) override;
  ControlStatus status() const override { return primary_->status(); }
  std::string behaviour() const override { return primary_->behaviour(); }
  double period() const override { return primary_->period(); }
  const Task& task() const override { return primary_->task(); }
  const model::Model& model() const override { return primary_->model(); }
  void measureForce(const Eigen::Vector3d& force) override { primary_->measureForce(force); }
  void reset() override;

  const VelocityController& primary() const { return *primary_; }
  int lowerTasks() const { return static_cast<int>(tasks_.size()); }
  // Of lower task k (in the order given), at the last step: its error's norm before the step (position tasks m,
  // orientation rad, posture rad), and its level's demand the step could not meet.
  double taskError(int k) const { return task_errors_[static_cast<size_t>(k)]; }
  double unmetDemand(int k) const { return unmet_[static_cast<size_t>(levelOf(k))]; }
  // The share of the lower levels' q̇ the last step kept (< 1 where it would pass a joint's velocity limit).
  double lowerScale() const { return lower_scale_; }
  // A lower frame task's goal from now on, instead of where the task was at the first step.
  void setGoal(int k, const Target& goal);

 private:
  struct Level {
    std::vector<int> tasks;  // indices into tasks_
    int rows = 0;
    Eigen::MatrixXd a, b;  // A_k, B_k = A_k N
    Eigen::VectorXd v, demand, step;
    Eigen::JacobiSVD<Eigen::MatrixXd> svd;
  };
  int levelOf(int k) const;
  void takeGoals(const Eigen::Ref<const Eigen::VectorXd>& q);
  void fillLevel(Level& level, const Eigen::Ref<const Eigen::VectorXd>& q);
  // The largest share in [0, 1] of lower_qdot_ that keeps qdot + share · lower_qdot_ within the velocity limits.
  double limitLowerLevels(const Eigen::Ref<const Eigen::VectorXd>& qdot) const;
  // Adds to lower_qdot_ the step that cancels the primary task's second-order drift the lower levels cause.
  void correctSecondOrder(const Eigen::Ref<const Eigen::VectorXd>& q, const Target& target,
                          const Eigen::Ref<const Eigen::VectorXd>& primary_qdot);
  // N ← N − (the row space of `svd`'s matrix), its directions above the rank tolerance.
  void removeRowSpace(const Eigen::JacobiSVD<Eigen::MatrixXd>& svd);

  std::unique_ptr<VelocityController> primary_;
  std::vector<StackedTask> tasks_;
  TaskStackOptions options_;
  std::vector<Target> goals_;
  std::vector<char> goal_given_;  // by setGoal: kept over the first step and reset()
  bool goals_taken_ = false;
  std::vector<Level> levels_;
  model::Data data_;
  Eigen::VectorXd primary_error_, task_error_;
  Eigen::VectorXd lower_qdot_;  // what the levels below the primary add to its q̇
  Eigen::VectorXd predicted_q_, drift_;
  double lower_scale_ = 1.0;
  Eigen::MatrixXd primary_jacobian_, task_jacobian_, null_space_;
  Eigen::JacobiSVD<Eigen::MatrixXd> primary_svd_;
  std::vector<double> task_errors_, unmet_;
};

}  // namespace handarm::ik
