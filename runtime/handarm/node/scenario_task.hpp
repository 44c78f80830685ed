// The task of a scenario and how its goal travels in a setpoint_t: x_d is the position (3), the
// position followed by the orientation as a rotation vector, axis · angle in the base frame (6), or for
// the whole hand the object's pose and the fingertip distances d12, d23, d31 (9, memo eq. 23); ẋ_d
// is the linear (angular, distance) velocity. The supervisor packs, the IK unpacks.
#pragma once

#include <memory>

#include "handarm/config/scenario.hpp"
#include "handarm/ik/task.hpp"
#include "handarm/ik/task_stack.hpp"
#include "handarm/ik/velocity_controller.hpp"
#include "handarm/setpoint_t.hpp"

namespace handarm::node {

// The configured position, pose or whole-hand task on `model` (the whole hand's arm: `arm_group`), with its
// weights K_E.
std::unique_ptr<ik::Task> makeTask(const config::TaskConfig& task, const std::string& arm_group,
                                   const model::Model& model);

// The tasks of the config's stack below its task (ik::TaskStack's), each on `model`.
std::vector<ik::StackedTask> makeStackedTasks(const std::vector<config::StackTaskConfig>& stack,
                                              const model::Model& model);

// The configured controller on `task` (which must outlive it): the memo's hand-arm scheme or one step of
// a solver per period, under the config's stack of lower tasks if it has one.
std::unique_ptr<ik::VelocityController> makeController(const config::ControllerConfig& controller,
                                                       const model::Model& model, const ik::Task& task);

// target -> x as packed in a set-point: position (3), rotation vector (3), distances (3), the first
// task_dimension of them.
void taskVector(const ik::Target& target, int task_dimension, Eigen::Ref<Eigen::VectorXd> x);

// target -> setpoint.x_d, xdot_d (sized to the task's dimension); force fields untouched.
void packGoal(const ik::Target& target, int task_dimension, handarm::setpoint_t& setpoint);

// setpoint.x_d, xdot_d -> target (pose, distances and velocity); sizes as packGoal wrote them.
void unpackGoal(const handarm::setpoint_t& setpoint, ik::Target& target);

}  // namespace handarm::node
