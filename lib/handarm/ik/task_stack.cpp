#include "handarm/ik/task_stack.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "handarm/ik/stacked_task.hpp"

namespace handarm::ik {
namespace {

[[noreturn]] void fail(const std::string& message) { throw std::invalid_argument("task stack: " + message); }

constexpr unsigned kThinSvd = Eigen::ComputeThinU | Eigen::ComputeThinV;

}  // namespace

int dimensionOf(const StackedTask& task) {
  return task.task ? task.task->dimension() : static_cast<int>(task.posture_joints.size());
}

void holdWhereItIs(StackedTask& task, const model::Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                   Target& goal) {
  if (task.task) {
    task.task->valueAt(data, goal);
  } else if (task.posture.size() == 0) {
    task.posture.resize(static_cast<Eigen::Index>(task.posture_joints.size()));
    for (size_t i = 0; i < task.posture_joints.size(); ++i)
      task.posture[static_cast<Eigen::Index>(i)] = q[task.posture_joints[i]];
  }
}

void evaluateStackedTask(const StackedTask& task, const model::Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                         const Target& goal, Eigen::Ref<Eigen::VectorXd> error, Eigen::Ref<Eigen::MatrixXd> jacobian) {
  if (task.task) {
    task.task->evaluate(data, goal, error, jacobian);
    return;
  }
  jacobian.setZero();
  for (Eigen::Index i = 0; i < error.size(); ++i) {
    const int joint = task.posture_joints[static_cast<size_t>(i)];
    error[i] = task.posture[i] - q[joint];
    jacobian(i, joint) = 1.0;
  }
}

TaskStack::TaskStack(std::unique_ptr<VelocityController> primary, std::vector<StackedTask> lower,
                     TaskStackOptions options)
    : primary_(std::move(primary)),
      tasks_(std::move(lower)),
      options_(options),
      goals_(tasks_.size()),
      goal_given_(tasks_.size(), 0),
      data_(primary_->model()),
      task_errors_(tasks_.size(), 0.0) {
  const model::Model& model = primary_->model();
  const int nq = model.nq();
  if (!(options_.damping >= 0) || !(options_.rank_tolerance > 0 && options_.rank_tolerance < 1)) {
    fail("damping must be >= 0 and rank_tolerance in (0, 1)");
  }
  std::map<int, std::vector<int>> by_priority;
  int widest = 1;
  for (size_t k = 0; k < tasks_.size(); ++k) {
    const StackedTask& task = tasks_[k];
    const std::string which = "task " + std::to_string(k + 1) + " below the primary";
    if (task.priority < 2) fail(which + ": priority " + std::to_string(task.priority) + " (1 is the primary's)");
    if (!(task.weight > 0) || !std::isfinite(task.weight)) fail(which + ": its weight must be positive");
    if (!(task.gain > 0) || !std::isfinite(task.gain)) fail(which + ": its gain must be positive");
    if (!task.task) {
      if (task.posture_joints.empty()) fail(which + ": neither a frame task nor posture joints");
      for (const int joint : task.posture_joints) {
        if (joint < 0 || joint >= nq)
          fail(which + ": posture joint index " + std::to_string(joint) + " not in the model");
      }
      if (task.posture.size() != 0 && task.posture.size() != static_cast<Eigen::Index>(task.posture_joints.size())) {
        fail(which + ": " + std::to_string(task.posture.size()) + " posture values for " +
             std::to_string(task.posture_joints.size()) + " joints");
      }
    }
    widest = std::max(widest, dimensionOf(task));
    by_priority[task.priority].push_back(static_cast<int>(k));
  }
  for (const auto& [priority, members] : by_priority) {
    Level level;
    level.tasks = members;
    for (const int k : members) level.rows += dimensionOf(tasks_[static_cast<size_t>(k)]);
    level.a.resize(level.rows, nq);
    level.b.resize(level.rows, nq);
    level.v.resize(level.rows);
    level.demand.resize(level.rows);
    level.step.resize(nq);
    level.svd = Eigen::JacobiSVD<Eigen::MatrixXd>(level.rows, nq, kThinSvd);
    levels_.push_back(std::move(level));
  }
  unmet_.assign(levels_.size(), 0.0);
  const int primary_rows = primary_->task().dimension();
  primary_error_.resize(primary_rows);
  primary_jacobian_.resize(primary_rows, nq);
  primary_svd_ = Eigen::JacobiSVD<Eigen::MatrixXd>(primary_rows, nq, kThinSvd);
  task_error_.resize(widest);
  task_jacobian_.resize(widest, nq);
  null_space_.resize(nq, nq);
  lower_qdot_.resize(nq);
  predicted_q_.resize(nq);
  drift_.resize(primary_rows);
}

int TaskStack::levelOf(int k) const {
  for (size_t l = 0; l < levels_.size(); ++l) {
    const std::vector<int>& members = levels_[l].tasks;
    if (std::find(members.begin(), members.end(), k) != members.end()) return static_cast<int>(l);
  }
  throw std::out_of_range("task stack: no lower task " + std::to_string(k));
}

void TaskStack::reset() {
  primary_->reset();
  goals_taken_ = false;
}

void TaskStack::setGoal(int k, const Target& goal) {
  if (k < 0 || k >= lowerTasks() || !tasks_[static_cast<size_t>(k)].task) {
    throw std::out_of_range("task stack: no frame task " + std::to_string(k) + " below the primary");
  }
  goals_[static_cast<size_t>(k)] = goal;
  goal_given_[static_cast<size_t>(k)] = 1;
}

void TaskStack::takeGoals(const Eigen::Ref<const Eigen::VectorXd>& q) {
  for (size_t k = 0; k < tasks_.size(); ++k) {
    if (!goal_given_[k]) holdWhereItIs(tasks_[k], data_, q, goals_[k]);
  }
  goals_taken_ = true;
}

void TaskStack::fillLevel(Level& level, const Eigen::Ref<const Eigen::VectorXd>& q) {
  Eigen::Index row = 0;
  for (const int k : level.tasks) {
    const StackedTask& task = tasks_[static_cast<size_t>(k)];
    const Eigen::Index rows = dimensionOf(task);
    auto error = task_error_.head(rows);
    auto jacobian = task_jacobian_.topRows(rows);
    evaluateStackedTask(task, data_, q, goals_[static_cast<size_t>(k)], error, jacobian);
    task_errors_[static_cast<size_t>(k)] = error.norm();
    for (Eigen::Index i = 0; i < rows; ++i) {
      const double scale = std::sqrt(task.weight * (task.task ? task.task->weights()[i] : 1.0));
      level.a.row(row + i) = scale * jacobian.row(i);
      level.v[row + i] = scale * task.gain * error[i];
    }
    row += rows;
  }
}

void TaskStack::removeRowSpace(const Eigen::JacobiSVD<Eigen::MatrixXd>& svd) {
  const Eigen::VectorXd& sigma = svd.singularValues();
  if (sigma.size() == 0 || sigma[0] <= 0) return;
  Eigen::Index rank = 0;
  while (rank < sigma.size() && sigma[rank] > options_.rank_tolerance * sigma[0]) ++rank;
  const auto directions = svd.matrixV().leftCols(rank);
  null_space_.noalias() -= directions * directions.transpose();
}

double TaskStack::limitLowerLevels(const Eigen::Ref<const Eigen::VectorXd>& qdot) const {
  const Eigen::VectorXd& limits = primary_->model().velocityLimits();
  double scale = 1.0;
  for (Eigen::Index i = 0; i < qdot.size(); ++i) {
    const double added = lower_qdot_[i];
    if (std::abs(qdot[i] + added) <= limits[i] || added == 0.0) continue;
    // The share s of what the levels add that brings joint i to its limit: |q̇_1,i + s Δ_i| = q̇_max,i.
    scale = std::min(scale, std::clamp((std::copysign(limits[i], added) - qdot[i]) / added, 0.0, 1.0));
  }
  return scale;
}

void TaskStack::step(double time, const Eigen::Ref<const Eigen::VectorXd>& q, const Target& target,
                     Eigen::Ref<Eigen::VectorXd> qdot) {
  primary_->step(time, q, target, qdot);
  if (levels_.empty()) return;
  lower_qdot_.setZero();
  const model::Model& model = primary_->model();
  model::forwardKinematics(model, data_, q);
  if (!goals_taken_) takeGoals(q);
  // N_1 = I − J_1⁺ J_1: the room the primary's task leaves.
  primary_->task().evaluate(data_, target, primary_error_, primary_jacobian_);
  primary_svd_.compute(primary_jacobian_);
  null_space_.setIdentity();
  removeRowSpace(primary_svd_);
  for (size_t l = 0; l < levels_.size(); ++l) {
    Level& level = levels_[l];
    fillLevel(level, q);
    level.b.noalias() = level.a * null_space_;
    level.demand = level.v;
    level.demand.noalias() -= level.a * qdot;
    level.demand.noalias() -= level.a * lower_qdot_;
    level.svd.compute(level.b);
    // q̇ += B^# (v − A q̇), damped: Σ σ/(σ² + λ²) v_i u_iᵀ.
    const Eigen::VectorXd& sigma = level.svd.singularValues();
    level.step.setZero();
    const double damping2 = options_.damping * options_.damping;
    for (Eigen::Index i = 0; i < sigma.size(); ++i) {
      if (!(sigma[i] > 0)) continue;
      const double along = level.svd.matrixU().col(i).dot(level.demand) * sigma[i] / (sigma[i] * sigma[i] + damping2);
      level.step.noalias() += along * level.svd.matrixV().col(i);
    }
    lower_qdot_ += level.step;
    level.demand.noalias() -= level.b * level.step;
    unmet_[l] = level.demand.norm();
    removeRowSpace(level.svd);
  }
  // Within the joints' velocity limits: what the lower levels add is scaled down, the primary's answer kept.
  lower_scale_ = limitLowerLevels(qdot);
  lower_qdot_ *= lower_scale_;
  correctSecondOrder(q, target, qdot);
  qdot += lower_qdot_;
}

void TaskStack::correctSecondOrder(const Eigen::Ref<const Eigen::VectorXd>& q, const Target& target,
                                   const Eigen::Ref<const Eigen::VectorXd>& primary_qdot) {
  // The lower levels move in the tangent null space of the primary's task, which on its curved manifold still moves
  // the task by O(|Δq|² T²): the primary's error after the step with them and without them (the primary's own, its
  // lag included, untouched), the difference set right through J_1⁺ (at q, its rank as N_1's).
  const model::Model& model = primary_->model();
  const double period = primary_->period();
  predicted_q_ = q + period * primary_qdot;
  model::forwardKinematics(model, data_, predicted_q_);
  primary_->task().evaluate(data_, target, primary_error_, primary_jacobian_);
  predicted_q_ += period * lower_qdot_;
  model::forwardKinematics(model, data_, predicted_q_);
  primary_->task().evaluate(data_, target, drift_, primary_jacobian_);
  drift_ -= primary_error_;
  const Eigen::VectorXd& sigma = primary_svd_.singularValues();
  for (Eigen::Index i = 0; i < sigma.size() && sigma[i] > options_.rank_tolerance * sigma[0]; ++i) {
    lower_qdot_.noalias() +=
        (primary_svd_.matrixU().col(i).dot(drift_) / (sigma[i] * period)) * primary_svd_.matrixV().col(i);
  }
}

}  // namespace handarm::ik
