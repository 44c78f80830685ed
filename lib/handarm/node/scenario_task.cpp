#include "handarm/node/scenario_task.hpp"

#include <Eigen/Geometry>

namespace handarm::node {

std::unique_ptr<ik::Task> makeTask(const config::Scenario& scenario, const model::Model& model) {
  std::unique_ptr<ik::Task> task;
  if (scenario.task.kind == config::TaskKind::kPose) {
    task = std::make_unique<ik::PoseTask>(model, scenario.task.frame, scenario.task.point);
  } else {
    task = std::make_unique<ik::PositionTask>(model, scenario.task.frame, scenario.task.point);
  }
  if (scenario.task.weights.size() != 0) task->setWeights(scenario.task.weights);
  return task;
}

void packGoal(const ik::Target& target, int task_dimension, handarm::setpoint_t& setpoint) {
  setpoint.task_dim = task_dimension;
  setpoint.x_d.resize(static_cast<size_t>(task_dimension));
  setpoint.xdot_d.resize(static_cast<size_t>(task_dimension));
  const Eigen::Vector3d position = target.pose.translation();
  for (int i = 0; i < 3; ++i) setpoint.x_d[static_cast<size_t>(i)] = position[i];
  if (task_dimension == 6) {
    const Eigen::Vector3d rotation = ik::rotationVector(target.pose.linear());
    for (int i = 0; i < 3; ++i) setpoint.x_d[static_cast<size_t>(3 + i)] = rotation[i];
  }
  for (int i = 0; i < task_dimension; ++i) {
    setpoint.xdot_d[static_cast<size_t>(i)] = i < target.velocity.size() ? target.velocity[i] : 0.0;
  }
}

void unpackGoal(const handarm::setpoint_t& setpoint, ik::Target& target) {
  target.pose.setIdentity();
  target.pose.translation() = Eigen::Vector3d(setpoint.x_d[0], setpoint.x_d[1], setpoint.x_d[2]);
  if (setpoint.task_dim == 6) {
    const Eigen::Vector3d rotation(setpoint.x_d[3], setpoint.x_d[4], setpoint.x_d[5]);
    const double angle = rotation.norm();
    if (angle > 0) target.pose.linear() = Eigen::AngleAxisd(angle, rotation / angle).toRotationMatrix();
  }
  target.velocity.resize(setpoint.task_dim);
  for (int i = 0; i < setpoint.task_dim; ++i) target.velocity[i] = setpoint.xdot_d[static_cast<size_t>(i)];
}

}  // namespace handarm::node
