// The node classes without a bus: the plant in lockstep and in real time (late and missing commands),
// the supervisor making good a lost state or set-point, the IK skipping to the newest state in real
// time - each as its messages would come.
#include <cmath>

#include <gtest/gtest.h>

#include "handarm/config/robot_config.hpp"
#include "handarm/config/scenario.hpp"
#include "handarm/node/ik_node.hpp"
#include "handarm/node/plant_node.hpp"
#include "handarm/node/scenario_task.hpp"
#include "handarm/node/supervisor_node.hpp"
#include "handarm/node/tick_window.hpp"
#include "lcm_samples.hpp"

namespace handarm::test {
namespace {

config::Scenario planar(config::ClockMode clock) {
  config::Scenario scenario = config::loadScenario(std::string(HANDARM_CONFIGS_DIR) + "/planar_line.yaml");
  scenario.run.clock = clock;
  return scenario;
}

class Nodes : public ::testing::Test {
 protected:
  Nodes() : lockstep_(planar(config::ClockMode::kLockstep)), real_time_(planar(config::ClockMode::kRealTime)) {}
  const config::Scenario lockstep_, real_time_;
};

TEST_F(Nodes, LockstepPlantTakesOnlyTheCommandOfItsTick) {
  node::PlantNode plant(node::plantPart(lockstep_), "run");
  handarm::joint_command_t command = holdingCommandFor(plant.state());
  command.tick = 1;
  EXPECT_FALSE(plant.accept(command));
  EXPECT_EQ(plant.rejected().future_tick, 1);
  command.tick = 0;
  command.run_id = "other";
  EXPECT_FALSE(plant.accept(command));
  command.run_id = "run";
  command.position[2] = std::nan("");
  EXPECT_FALSE(plant.accept(command));
  EXPECT_EQ(plant.rejected().not_finite, 1);
  command = holdingCommandFor(plant.state());
  EXPECT_TRUE(plant.accept(command));
  EXPECT_FALSE(plant.accept(command));  // the same reply again is no second command
  EXPECT_EQ(plant.rejected().total(), 3);
  plant.advance();
  EXPECT_EQ(plant.tick(), 1);
  EXPECT_FALSE(plant.accept(command));  // tick 0's command is past
  EXPECT_EQ(plant.rejected().past_tick, 1);
}

TEST_F(Nodes, RealTimePlantStepsWithTheNewestCommandLateOrNone) {
  node::PlantNode plant(node::plantPart(real_time_), "run");
  const handarm::joint_command_t first = holdingCommandFor(plant.state());
  EXPECT_TRUE(plant.accept(first));
  plant.advanceOnTime();              // on time
  plant.advanceOnTime();              // nothing new: the servos hold
  EXPECT_FALSE(plant.accept(first));  // older than the command in use
  handarm::joint_command_t late = first;
  late.tick = 1;  // answers tick 1, the plant is at tick 2
  EXPECT_TRUE(plant.accept(late));
  plant.advanceOnTime();
  const node::PlantNode::RealTimeCounts& counts = plant.realTimeCounts();
  EXPECT_EQ(counts.on_time, 1);
  EXPECT_EQ(counts.missing, 1);
  EXPECT_EQ(counts.late, 1);
  EXPECT_EQ(plant.tick(), 3);
}

// The window follows the run: a lone far-ahead tick, or ahead ticks between the run's own, never move it;
// ever newer ticks ahead with nothing taken in the window (an observer that lost messages) do.
TEST(TickWindow, FollowsTheRunButNoStrayTick) {
  using Verdict = node::TickWindow::Verdict;
  node::TickWindow window;
  for (int64_t tick = 0; tick < 100; ++tick) {
    ASSERT_EQ(window.check(tick), Verdict::kInside);
    window.take(tick);
    EXPECT_EQ(window.check(5000), Verdict::kAhead);        // a fixed forged tick
    EXPECT_EQ(window.check(tick + 200), Verdict::kAhead);  // one moving with the run
  }
  EXPECT_EQ(window.check(99 - 257), Verdict::kBehind);
  EXPECT_EQ(window.reached(), 99);
  EXPECT_EQ(window.catchUps(), 0);
  // The run is at 1000 now: its messages come for ticks 1000, 1000, 1002, 1001, 1001, 1003, ...
  std::vector<Verdict> verdicts;
  for (int64_t tick = 1000; tick < 1006; ++tick) {
    for (const int64_t message : {tick, tick + 2}) {
      verdicts.push_back(window.check(message));
      if (verdicts.back() == Verdict::kInside) window.take(message);
    }
  }
  EXPECT_EQ(window.catchUps(), 1);
  EXPECT_EQ(verdicts.back(), Verdict::kInside);
  EXPECT_GE(window.reached(), 1007);
  node::TickWindow fixed(false);  // without the run's last tick to bound them, it stays
  for (int64_t tick = 1000; tick < 1100; ++tick) EXPECT_EQ(fixed.check(tick), Verdict::kAhead);
}

// Late and missing commands count as missed; above run.max_missed_share the loop fails, and says so.
TEST(MissedSteps, AboveTheMaxMissedShareTheRealTimeLoopFails) {
  node::PlantNode::RealTimeCounts counts;
  counts.on_time = 380;
  counts.late = 10;
  counts.missing = 10;
  const node::MissedSteps within = node::judgeMissedSteps(counts, 0.05);
  EXPECT_FALSE(within.failed);
  EXPECT_EQ(within.text, "5.0 % of the steps without an on-time command (run.max_missed_share 5.0 %)");
  counts.missing = 11;
  const node::MissedSteps over = node::judgeMissedSteps(counts, 0.05);
  EXPECT_TRUE(over.failed);
  EXPECT_EQ(over.text, "5.2 % of the steps without an on-time command - more than run.max_missed_share 5.0 %");
  EXPECT_FALSE(node::judgeMissedSteps(node::PlantNode::RealTimeCounts{}, 0.0).failed);
}

TEST_F(Nodes, SupervisorSendsTheSetpointsOfALostStateAndAgainForARepeatedOne) {
  node::SupervisorNode supervisor(node::supervisorPart(lockstep_), "run");
  handarm::joint_state_t state = node::PlantNode(node::plantPart(lockstep_), "run").state();
  auto ticks = [&] {
    std::vector<int64_t> sent;
    for (const handarm::setpoint_t& setpoint : supervisor.onState(state)) sent.push_back(setpoint.tick);
    return sent;
  };
  EXPECT_EQ(ticks(), (std::vector<int64_t>{0, 1, 2}));
  state.tick = 2;  // tick 1's state was lost
  EXPECT_EQ(ticks(), (std::vector<int64_t>{3, 4}));
  EXPECT_EQ(ticks(), (std::vector<int64_t>{2, 3, 4}));  // re-sent: a set-point may have been lost too
  state.tick = 9;
  EXPECT_TRUE(ticks().empty());
  EXPECT_EQ(supervisor.rejected().future_tick, 1);
  node::SupervisorNode real_time(node::supervisorPart(real_time_), "run");
  state.tick = 40;  // in real time a gap is no error: the newest ticks' set-points go out
  std::vector<int64_t> sent;
  for (const handarm::setpoint_t& setpoint : real_time.onState(state)) sent.push_back(setpoint.tick);
  EXPECT_EQ(sent, (std::vector<int64_t>{40, 41, 42}));
}

// A state of another size, with NaN or before tick 0 (one before the start would move the supervisor past
// tick 0's set-points), and an IK status for the last tick that has NaN or comes before the state that
// asks for its set-points (which would end the run at once): none of them changes anything.
TEST_F(Nodes, SupervisorActsOnlyOnSoundStatesAndOnTheRealEndOfTheRun) {
  node::SupervisorNode supervisor(node::supervisorPart(lockstep_), "run");
  const handarm::joint_state_t real = node::PlantNode(node::plantPart(lockstep_), "run").state();
  handarm::joint_state_t state = real;
  state.num_joints = 1;
  state.position = state.velocity = state.effort = {0.1};
  EXPECT_TRUE(supervisor.onState(state).empty());
  state = real;
  state.position[1] = std::nan("");
  EXPECT_TRUE(supervisor.onState(state).empty());
  state = real;
  state.tick = -1;
  EXPECT_TRUE(supervisor.onState(state).empty());
  EXPECT_EQ(supervisor.rejected().wrong_size, 1);
  EXPECT_EQ(supervisor.rejected().not_finite, 1);
  EXPECT_EQ(supervisor.rejected().past_tick, 1);

  handarm::ik_status_t status;
  status.run_id = "run";
  status.tick = supervisor.lastTick();
  status.tracking_error = 0.001;
  status.solver_us = 2.0;
  EXPECT_FALSE(supervisor.onIkStatus(status));  // before the run has come near its end
  status.tracking_error = std::nan("");
  EXPECT_FALSE(supervisor.onIkStatus(status));

  state = real;
  std::vector<int64_t> sent;
  for (; state.tick < supervisor.lastTick(); ++state.tick) {
    for (const handarm::setpoint_t& setpoint : supervisor.onState(state)) sent.push_back(setpoint.tick);
  }
  ASSERT_EQ(sent.size(), static_cast<size_t>(supervisor.lastTick() + 2));  // ticks 0 .. last + 1, in order
  for (size_t k = 0; k < sent.size(); ++k) EXPECT_EQ(sent[k], static_cast<int64_t>(k));
  EXPECT_FALSE(supervisor.onIkStatus(status));  // NaN
  status.tracking_error = 0.001;
  EXPECT_TRUE(supervisor.onIkStatus(status));
}

// In real time a newer state moves the IK on; one of another size or with NaN must not.
TEST_F(Nodes, RealTimeIkIsNotMovedOnByAMalformedState) {
  node::IkNode ik(node::ikPart(real_time_), "run");
  handarm::joint_state_t state = node::PlantNode(node::plantPart(real_time_), "run").state();
  state.tick = 500;
  state.num_joints = 1;
  state.position = state.velocity = state.effort = {0.1};
  EXPECT_EQ(ik.onState(state), node::IkNode::StateResult::kRejected);
  state = node::PlantNode(node::plantPart(real_time_), "run").state();
  state.tick = 600;
  state.velocity[0] = std::nan("");
  EXPECT_EQ(ik.onState(state), node::IkNode::StateResult::kRejected);
  EXPECT_EQ(ik.nextTick(), 0);
  EXPECT_EQ(ik.skippedTicks(), 0);
  EXPECT_EQ(ik.rejected().wrong_size, 1);
  EXPECT_EQ(ik.rejected().not_finite, 1);
}

TEST_F(Nodes, RealTimeIkAnswersTheNewestStateAndCountsTheTicksItSkipped) {
  for (const config::Scenario* scenario : {&lockstep_, &real_time_}) {
    node::IkNode ik(node::ikPart(*scenario), "run");
    node::SupervisorNode supervisor(node::supervisorPart(*scenario), "run");
    node::PlantNode plant(node::plantPart(*scenario), "run");
    handarm::joint_state_t state = plant.state();
    state.tick = 5;
    const bool real_time = scenario == &real_time_;
    // The supervisor answers the same state after it: its set-points come after the state.
    EXPECT_EQ(ik.onState(state), real_time ? node::IkNode::StateResult::kNew : node::IkNode::StateResult::kRejected);
    for (const handarm::setpoint_t& setpoint : supervisor.onState(state)) ik.onSetpoint(setpoint);
    EXPECT_EQ(ik.ready(), real_time);
    if (!real_time) continue;
    ik.answer();
    EXPECT_EQ(ik.command().tick, 5);
    EXPECT_EQ(ik.skippedTicks(), 5);
    // The first command starts at the measured q, though tick 0 was never answered: one period of q̇ away.
    for (size_t j = 0; j < state.position.size(); ++j) {
      EXPECT_NEAR(ik.command().position[j], state.position[j] + scenario->controller.period * ik.command().velocity[j],
                  1e-12)
          << j;
    }
  }
}

// The whole hand (memo §4.6): the supervisor starts at x(initial_q) = [object pose; d] and moves d by
// the config's change with the object asked to stay; the IK takes the nine values and answers.
TEST(WholeHandNodes, SupervisorMovesTheDistancesFromTheGraspAndTheIkAnswersTheNineValues) {
  const config::Scenario scenario =
      config::loadScenario(std::string(HANDARM_CONFIGS_DIR) + "/whole_hand_case3_hand.yaml");
  const model::Model& model = *scenario.model;
  model::Data data(model);
  model::forwardKinematics(model, data, scenario.plant.initial_q);
  ik::Target grasp;
  node::makeTask(scenario.task, scenario.controller.arm_group, model)->valueAt(data, grasp);
  Eigen::VectorXd x(9);
  node::taskVector(grasp, 9, x);

  node::SupervisorNode supervisor(node::supervisorPart(scenario), "run");
  handarm::setpoint_t start, end;
  supervisor.setpointFor(0, start);
  supervisor.setpointFor(supervisor.lastTick(), end);
  ASSERT_EQ(start.task_dim, 9);
  ASSERT_EQ(end.x_d.size(), 9u);
  for (int i = 0; i < 9; ++i) {
    EXPECT_NEAR(start.x_d[static_cast<size_t>(i)], x[i], 1e-12) << i;
    const double change = i < 6 ? 0.0 : scenario.trajectory.distance_change[i - 6];
    EXPECT_NEAR(end.x_d[static_cast<size_t>(i)], x[i] + change, 1e-12) << i;
  }

  node::PlantNode plant(node::plantPart(scenario), "run");
  node::IkNode ik(node::ikPart(scenario), "run");
  EXPECT_EQ(ik.onState(plant.state()), node::IkNode::StateResult::kNew);
  for (const handarm::setpoint_t& setpoint : supervisor.onState(plant.state())) ik.onSetpoint(setpoint);
  ASSERT_TRUE(ik.ready());
  ik.answer();
  EXPECT_EQ(ik.rejected().total(), 0);
  EXPECT_EQ(ik.command().tick, 0);
  EXPECT_EQ(ik.command().position.size(), 15u);
}

// A trajectory of duration 0 is a step: the finger paper's goal (the tip at q = (-0.38467, 0, 0, 0))
// from the first tick on, at rest.
TEST(StepGoal, SupervisorSendsTheFingerPapersGoalFromTheFirstTick) {
  const config::Scenario scenario = config::loadScenario(std::string(HANDARM_CONFIGS_DIR) + "/finger_fig3.yaml");
  const model::Model& model = *scenario.model;
  model::Data data(model);
  model::forwardKinematics(model, data, Eigen::Vector4d(-0.38467, 0, 0, 0));
  const Eigen::Vector3d goal = data.oMf[static_cast<size_t>(model.frameIndex("fftip"))].translation();
  const node::SupervisorNode supervisor(node::supervisorPart(scenario), "run");
  for (const int64_t tick : {int64_t{0}, supervisor.lastTick()}) {
    handarm::setpoint_t setpoint;
    supervisor.setpointFor(tick, setpoint);
    for (size_t i = 0; i < 3; ++i) {
      EXPECT_NEAR(setpoint.x_d[i], goal[static_cast<Eigen::Index>(i)], 1e-12) << tick;
      EXPECT_EQ(setpoint.xdot_d[i], 0.0) << tick;
    }
  }
}

}  // namespace
}  // namespace handarm::test
