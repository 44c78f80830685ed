// One lower task of a stack (task_stack.hpp) at a configuration: its goal where it is, its error and Jacobian.
// What TaskStack steers by, and what the figure table (runtime/handarm/node/figure_table.cpp) reports.
#pragma once

#include "handarm/ik/task_stack.hpp"

namespace handarm::ik {

// The rows of the task (a frame task's dimension, a posture's joints).
int dimensionOf(const StackedTask& task);

// Its goal where it is at q (`data`: forwardKinematics at q): a frame task's into `goal`, a posture without a
// reference of its own takes q's values.
void holdWhereItIs(StackedTask& task, const model::Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                   Target& goal);

// e and J at q (`data`: forwardKinematics at q), `dimensionOf(task)` rows each; a posture ignores `goal`.
void evaluateStackedTask(const StackedTask& task, const model::Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                         const Target& goal, Eigen::Ref<Eigen::VectorXd> error, Eigen::Ref<Eigen::MatrixXd> jacobian);

}  // namespace handarm::ik
