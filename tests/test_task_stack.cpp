// A stack of tasks below the memo's scheme (lib/handarm/ik/task_stack.hpp) on the memo's 15-DOF Puma + hand
// holding an object (the whole-hand task of §4.6 as the primary): a stack of one level is the memo's scheme bit
// for bit, a lower level never moves the levels above (to first order), it reaches its goal when there is room,
// its unmet demand says when there is none, priorities decide which of two conflicting tasks wins and weights
// trade off tasks of one level; no allocation in a step.
#include "handarm/ik/task_stack.hpp"

#include <gtest/gtest.h>

#include "hand_arm_fixtures.hpp"
#include "handarm/ik/hand_arm_controller.hpp"
#include "handarm/ik/orientation_task.hpp"
#include "test_support.hpp"

namespace handarm::ik {
namespace {

class Stack : public ::testing::Test {
 protected:
  std::unique_ptr<HandArmController> memo() const {
    HandArmControllerOptions options;
    options.schedule.max_error = 0.05;
    options.redundancy.limit_velocity = true;  // as handarm-run's configs have it
    return std::make_unique<HandArmController>(grasp_.model, *grasp_.task, JointPartition(grasp_.model, "arm", "hand"),
                                               options);
  }
  StackedTask palm(int priority = 2, double weight = 1.0) const {
    StackedTask task;
    task.task = std::make_unique<OrientationTask>(grasp_.model, "palm");
    task.priority = priority;
    task.weight = weight;
    return task;
  }
  // The arm's joints 4-6 held at q0 + offset.
  StackedTask wrist(int priority, double offset, double weight = 1.0) const {
    StackedTask task;
    task.posture_joints = {3, 4, 5};
    task.posture = grasp_.q.segment(3, 3).array() + offset;
    task.priority = priority;
    task.weight = weight;
    return task;
  }
  // The palm turned by `angle` about the base's z from where it is at q0.
  Target turnedPalm(double angle) const {
    model::Data data(grasp_.model);
    model::forwardKinematics(grasp_.model, data, grasp_.q);
    Target goal;
    goal.pose.linear() = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()) *
                         data.oMf[static_cast<size_t>(grasp_.model.frameIndex("palm"))].linear();
    return goal;
  }
  // `steps` periods of the kinematic loop q += T q̇ from q0 towards the grasp's target; the last q.
  Eigen::VectorXd run(VelocityController& controller, int steps) const {
    Eigen::VectorXd q = grasp_.q, qdot(15);
    for (int n = 0; n < steps; ++n) {
      controller.step(n * controller.period(), q, grasp_.target, qdot);
      q += controller.period() * qdot;
    }
    return q;
  }
  // `steps` periods of the stack's loop; how far, at most, the grasp after a step is from where the memo's scheme
  // alone takes it from the same q (its error after the step, the two compared). The last q in `q`.
  double disturbance(TaskStack& stack, int steps, Eigen::VectorXd& q) const {
    std::unique_ptr<HandArmController> alone = memo();
    Eigen::VectorXd from_stack(15), from_memo(15);
    double worst = 0.0;
    q = grasp_.q;
    for (int n = 0; n < steps; ++n) {
      stack.step(0.005 * n, q, grasp_.target, from_stack);
      alone->step(0.005 * n, q, grasp_.target, from_memo);
      worst =
          std::max(worst, (graspErrorVector(q + 0.005 * from_stack) - graspErrorVector(q + 0.005 * from_memo)).norm());
      q += 0.005 * from_stack;
    }
    return worst;
  }
  Eigen::VectorXd graspErrorVector(const Eigen::VectorXd& q) const {
    model::Data data(grasp_.model);
    model::forwardKinematics(grasp_.model, data, q);
    Eigen::VectorXd error(9);
    Eigen::MatrixXd jacobian(9, 15);
    grasp_.task->evaluate(data, grasp_.target, error, jacobian);
    return error;
  }
  double graspError(const Eigen::VectorXd& q) const {
    model::Data data(grasp_.model);
    model::forwardKinematics(grasp_.model, data, q);
    Eigen::VectorXd error(9);
    Eigen::MatrixXd jacobian(9, 15);
    grasp_.task->evaluate(data, grasp_.target, error, jacobian);
    return error.norm();
  }

  const test::WholeHandGrasp grasp_;
};

TEST_F(Stack, WithNoLowerLevelItIsTheMemosSchemeBitForBit) {
  TaskStack stack(memo(), {});
  std::unique_ptr<HandArmController> alone = memo();
  Eigen::VectorXd q = grasp_.q, from_stack(15), from_memo(15);
  for (int n = 0; n < 300; ++n) {
    stack.step(0.005 * n, q, grasp_.target, from_stack);
    alone->step(0.005 * n, q, grasp_.target, from_memo);
    ASSERT_EQ(from_stack, from_memo) << "step " << n;
    q += 0.005 * from_stack;
  }
}

// The grasp after each step is where the memo's scheme alone takes it (the palm's share lies in the null space
// of J_1, its second-order drift cancelled: without that cancellation 6.6e-6 here), and the palm turns.
TEST_F(Stack, ALowerLevelLeavesThePrimaryTaskAsItWasAndReachesItsGoalWhenThereIsRoom) {
  std::vector<StackedTask> lower;
  lower.push_back(palm());
  TaskStack stack(memo(), std::move(lower));
  stack.setGoal(0, turnedPalm(0.05));
  Eigen::VectorXd q, qdot(15);
  stack.step(0.0, grasp_.q, grasp_.target, qdot);
  EXPECT_NEAR(stack.taskError(0), 0.05, 1e-12) << "the palm's goal is 0.05 rad away";
  stack.reset();
  EXPECT_LE(disturbance(stack, 400, q), 2e-7);
  EXPECT_LE(stack.taskError(0), 1e-4) << "the palm turned by 0.05 rad with the grasp held";
  EXPECT_LE(stack.unmetDemand(0), 1e-3);
  EXPECT_LE(graspError(q), graspError(run(*memo(), 400)) + 1e-5);
}

// The palm turned by 0.05 rad against the wrist held where it was: whichever has the higher priority gets its
// goal, the other is told what it did not get (its unmet demand, gain · its error); within one level the weights
// share the conflict. The grasp after each step stays where the memo's scheme alone takes it.
TEST_F(Stack, PrioritiesDecideWhichOfTwoConflictingTasksWinsAndWeightsShareIt) {
  struct Outcome {
    double palm, wrist, palm_unmet, wrist_unmet, grasp_disturbed;
  };
  const auto outcome = [&](std::vector<StackedTask> lower) {
    TaskStack stack(memo(), std::move(lower));
    stack.setGoal(0, turnedPalm(0.05));
    Eigen::VectorXd q;
    const double disturbed = disturbance(stack, 600, q);
    return Outcome{stack.taskError(0), stack.taskError(1), stack.unmetDemand(0), stack.unmetDemand(1), disturbed};
  };
  std::vector<StackedTask> lower;
  lower.push_back(palm(2));
  lower.push_back(wrist(3, 0.0));
  const Outcome palm_first = outcome(std::move(lower));
  EXPECT_LE(palm_first.palm, 1e-4);
  EXPECT_LE(palm_first.palm_unmet, 1e-3);
  EXPECT_GE(palm_first.wrist, 0.05) << "the wrist turns for the palm";
  EXPECT_NEAR(palm_first.wrist_unmet, 10 * palm_first.wrist, 0.05 * palm_first.wrist_unmet);
  EXPECT_LE(palm_first.grasp_disturbed, 1e-6);

  lower.clear();
  lower.push_back(palm(3));
  lower.push_back(wrist(2, 0.0));
  const Outcome wrist_first = outcome(std::move(lower));
  EXPECT_LE(wrist_first.wrist, 1e-4);
  EXPECT_GE(wrist_first.palm, 0.03) << "the palm cannot turn with the wrist held";
  EXPECT_NEAR(wrist_first.palm_unmet, 10 * wrist_first.palm, 0.05 * wrist_first.palm_unmet);
  EXPECT_LE(wrist_first.grasp_disturbed, 1e-6);

  lower.clear();
  lower.push_back(palm(2, 100.0));
  lower.push_back(wrist(2, 0.0, 1.0));
  const Outcome heavy_palm = outcome(std::move(lower));
  lower.clear();
  lower.push_back(palm(2, 1.0));
  lower.push_back(wrist(2, 0.0, 100.0));
  const Outcome heavy_wrist = outcome(std::move(lower));
  EXPECT_LT(heavy_palm.palm, 0.2 * heavy_wrist.palm);
  EXPECT_LT(heavy_wrist.wrist, 0.2 * heavy_palm.wrist);
}

TEST_F(Stack, AStepAllocatesNothing) {
  std::vector<StackedTask> lower;
  lower.push_back(palm(2));
  lower.push_back(wrist(3, 0.1));
  TaskStack stack(memo(), std::move(lower));
  Eigen::VectorXd q = grasp_.q, qdot(15);
  stack.step(0.0, q, grasp_.target, qdot);  // the goals taken
  const std::size_t before = test::allocationCount();
  for (int n = 1; n < 200; ++n) {
    stack.step(0.005 * n, q, grasp_.target, qdot);
    q += 0.005 * qdot;
  }
  EXPECT_EQ(test::allocationCount() - before, 0u);
  EXPECT_TRUE(qdot.allFinite());
}

TEST_F(Stack, BadTasksAreRefusedWithTheTaskNamed) {
  const auto message = [&](StackedTask task) {
    std::vector<StackedTask> lower;
    lower.push_back(std::move(task));
    try {
      TaskStack(memo(), std::move(lower));
    } catch (const std::invalid_argument& error) {
      return std::string(error.what());
    }
    return std::string("no exception");
  };
  EXPECT_EQ(message(palm(1)), "task stack: task 1 below the primary: priority 1 (1 is the primary's)");
  EXPECT_EQ(message(palm(2, 0.0)), "task stack: task 1 below the primary: its weight must be positive");
  StackedTask posture = wrist(2, 0.0);
  posture.posture_joints = {3, 15};
  EXPECT_EQ(message(std::move(posture)),
            "task stack: task 1 below the primary: posture joint index 15 not in the model");
  posture = wrist(2, 0.0);
  posture.posture = Eigen::VectorXd::Zero(2);
  EXPECT_EQ(message(std::move(posture)), "task stack: task 1 below the primary: 2 posture values for 3 joints");
}

}  // namespace
}  // namespace handarm::ik
