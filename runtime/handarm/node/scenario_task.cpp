#include "handarm/node/scenario_task.hpp"

#include <Eigen/Geometry>

#include "handarm/ik/hand_arm_controller.hpp"
#include "handarm/ik/orientation_task.hpp"
#include "handarm/ik/solver_factory.hpp"
#include "handarm/ik/whole_hand_task.hpp"

namespace handarm::node {

std::unique_ptr<ik::Task> makeTask(const config::TaskConfig& configured, const std::string& arm_group,
                                   const model::Model& model) {
  std::unique_ptr<ik::Task> task;
  if (configured.kind == config::TaskKind::kWholeHand) {
    task = std::make_unique<ik::WholeHandTask>(model, arm_group, configured.hand_frame, configured.fingers);
  } else if (configured.kind == config::TaskKind::kPose) {
    task = std::make_unique<ik::PoseTask>(model, configured.frame, configured.point);
  } else {
    task = std::make_unique<ik::PositionTask>(model, configured.frame, configured.point);
  }
  if (configured.weights.size() != 0) task->setWeights(configured.weights);
  return task;
}

std::vector<ik::StackedTask> makeStackedTasks(const std::vector<config::StackTaskConfig>& stack,
                                              const model::Model& model) {
  std::vector<ik::StackedTask> tasks;
  for (const config::StackTaskConfig& config : stack) {
    ik::StackedTask task;
    switch (config.kind) {
      case config::StackTaskConfig::Kind::kPosition:
        task.task = std::make_unique<ik::PositionTask>(model, config.frame, config.point);
        break;
      case config::StackTaskConfig::Kind::kOrientation:
        task.task = std::make_unique<ik::OrientationTask>(model, config.frame);
        break;
      case config::StackTaskConfig::Kind::kPose:
        task.task = std::make_unique<ik::PoseTask>(model, config.frame, config.point);
        break;
      case config::StackTaskConfig::Kind::kPosture:
        for (const std::string& joint : config.joints) task.posture_joints.push_back(model.jointIndex(joint));
        task.posture = config.posture;
        break;
    }
    task.priority = config.priority;
    task.weight = config.weight;
    task.gain = config.gain;
    tasks.push_back(std::move(task));
  }
  return tasks;
}

std::unique_ptr<ik::VelocityController> makeController(const config::ControllerConfig& controller,
                                                       const model::Model& model, const ik::Task& task) {
  std::unique_ptr<ik::VelocityController> primary;
  if (controller.scheme == config::ControlScheme::kHandArm) {
    primary = std::make_unique<ik::HandArmController>(
        model, task, ik::JointPartition(model, controller.arm_group, controller.hand_group), controller.hand_arm);
  } else {
    primary = std::make_unique<ik::SolverController>(
        ik::makeSolver(controller.solver, model, task.dimension(), controller.solver_settings), task, controller.period,
        controller.solver);
  }
  if (controller.stack.empty()) return primary;
  return std::make_unique<ik::TaskStack>(std::move(primary), makeStackedTasks(controller.stack, model),
                                         controller.stack_options);
}

void taskVector(const ik::Target& target, int task_dimension, Eigen::Ref<Eigen::VectorXd> x) {
  x.head<3>() = target.pose.translation();
  if (task_dimension >= 6) x.segment<3>(3) = ik::rotationVector(target.pose.linear());
  if (task_dimension == 9) x.tail<3>() = target.distances;
}

void packGoal(const ik::Target& target, int task_dimension, handarm::setpoint_t& setpoint) {
  setpoint.task_dim = task_dimension;
  setpoint.x_d.resize(static_cast<size_t>(task_dimension));
  setpoint.xdot_d.resize(static_cast<size_t>(task_dimension));
  taskVector(target, task_dimension, Eigen::Map<Eigen::VectorXd>(setpoint.x_d.data(), task_dimension));
  for (int i = 0; i < task_dimension; ++i) {
    setpoint.xdot_d[static_cast<size_t>(i)] = i < target.velocity.size() ? target.velocity[i] : 0.0;
  }
}

void unpackGoal(const handarm::setpoint_t& setpoint, ik::Target& target) {
  target.pose.setIdentity();
  target.pose.translation() = Eigen::Vector3d(setpoint.x_d[0], setpoint.x_d[1], setpoint.x_d[2]);
  if (setpoint.task_dim >= 6) {
    const Eigen::Vector3d rotation(setpoint.x_d[3], setpoint.x_d[4], setpoint.x_d[5]);
    const double angle = rotation.norm();
    if (angle > 0) target.pose.linear() = Eigen::AngleAxisd(angle, rotation / angle).toRotationMatrix();
  }
  target.distances.setZero();
  if (setpoint.task_dim == 9) target.distances = Eigen::Vector3d(setpoint.x_d[6], setpoint.x_d[7], setpoint.x_d[8]);
  target.velocity.resize(setpoint.task_dim);
  for (int i = 0; i < setpoint.task_dim; ++i) target.velocity[i] = setpoint.xdot_d[static_cast<size_t>(i)];
}

}  // namespace handarm::node
