// The roles of the node classes on a memq:// bus, as the processes and handarm-run --inproc run them:
// the lockstep loop of the three, the plant asking again for a command that did not come (and giving
// up naming the tick), the IK answering a repeated state from the command it already computed, the
// supervisor's set-points and its one STOP.
#include <chrono>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "handarm/config/robot_config.hpp"
#include "handarm/config/scenario.hpp"
#include "handarm/node/run_description.hpp"
#include "handarm/run_control_t.hpp"
#include "handarm/runtime/ik_role.hpp"
#include "handarm/runtime/plant_role.hpp"
#include "handarm/runtime/supervisor_role.hpp"
#include "lcm_samples.hpp"

namespace handarm::test {
namespace {

using namespace std::chrono_literals;

constexpr const char* kRun = "run";

config::Scenario planar() {
  config::Scenario scenario = config::loadScenario(std::string(HANDARM_CONFIGS_DIR) + "/planar_line.yaml");
  scenario.run.duration = 0.1;  // 20 ticks
  return scenario;
}

class Roles : public ::testing::Test {
 protected:
  Roles() : scenario_(planar()), bus_("memq://", "RUN1_") {}

  // Every message of type M on the bus, in order.
  template <class M>
  transport::Subscription record(std::vector<M>& messages) {
    return bus_.subscribe<M>([&messages](const M& message) { messages.push_back(message); },
                             transport::kUnboundedQueue);
  }

  handarm::run_description_t description() const { return node::describeRun(scenario_, kRun, std::string(64, '0')); }

  const config::Scenario scenario_;
  transport::Bus bus_;
  const std::function<bool()> always_ = [] { return true; };
};

TEST_F(Roles, TheThreeRolesRunEveryTickOnceAndTheSupervisorStopsOnce) {
  std::vector<handarm::joint_command_t> commands;
  std::vector<handarm::run_control_t> controls;
  std::vector<handarm::run_description_t> descriptions;
  const transport::Subscription command_log = record(commands);
  const transport::Subscription control_log = record(controls);
  const transport::Subscription description_log = record(descriptions);
  node::SupervisorNode supervisor_node(node::supervisorPart(scenario_), kRun);
  const runtime::SupervisorRole supervisor(bus_, supervisor_node, description());
  node::IkNode ik_node(node::ikPart(scenario_), kRun);
  const runtime::IkRole ik(bus_, ik_node);
  node::PlantNode plant_node(node::plantPart(scenario_), kRun);
  runtime::PlantRole plant(bus_, plant_node, 1000ms, 1);

  ASSERT_TRUE(plant.run(always_));
  while (!supervisor.complete() && bus_.handle(1000ms)) {
  }
  bus_.handlePending();  // the STOP it sent
  EXPECT_TRUE(supervisor.complete());
  EXPECT_EQ(plant_node.tick(), 20);
  ASSERT_EQ(commands.size(), 21u);  // ticks 0 to 20: the last tick's state is answered too
  for (size_t k = 0; k < commands.size(); ++k) EXPECT_EQ(commands[k].tick, static_cast<int64_t>(k));
  ASSERT_EQ(controls.size(), 1u);
  EXPECT_EQ(controls[0].command, int8_t{handarm::run_control_t::STOP});
  // The run's description once, at its first state.
  ASSERT_EQ(descriptions.size(), 1u);
  EXPECT_EQ(descriptions[0].tick, 0);
  EXPECT_EQ(descriptions[0].run_id, kRun);
  EXPECT_EQ(descriptions[0].joint_names.size(), static_cast<size_t>(scenario_.model->nq()));
  EXPECT_EQ(descriptions[0].joint_names[0], scenario_.model->jointName(0));
  EXPECT_EQ(plant.resentStates(), 0);
  EXPECT_EQ(ik.resentCommands(), 0);
  EXPECT_EQ(ik_node.rejected().total(), 0);
}

// The IK's reply to tick 0 is lost on the way: the plant asks again by re-sending its state, and
// the IK sends the same command again without a second control step (which would integrate twice).
TEST_F(Roles, ARepeatedStateGetsTheSameCommandAgainComputedOnce) {
  std::vector<handarm::joint_command_t> commands;
  const transport::Subscription command_log = record(commands);
  node::SupervisorNode supervisor_node(node::supervisorPart(scenario_), kRun);
  const runtime::SupervisorRole supervisor(bus_, supervisor_node, description());
  node::IkNode ik_node(node::ikPart(scenario_), kRun);
  const runtime::IkRole ik(bus_, ik_node);
  const node::PlantNode plant_node(node::plantPart(scenario_), kRun);

  bus_.publish(plant_node.state());
  bus_.handlePending();
  ASSERT_EQ(commands.size(), 1u);
  EXPECT_EQ(ik_node.nextTick(), 1);
  bus_.publish(plant_node.state());  // as PlantRole re-sends it after its reply timeout
  bus_.handlePending();
  ASSERT_EQ(commands.size(), 2u);
  EXPECT_EQ(ik.resentCommands(), 1);
  EXPECT_EQ(ik_node.nextTick(), 1);
  EXPECT_EQ(commands[1].tick, 0);
  EXPECT_EQ(commands[1].position, commands[0].position);
  EXPECT_EQ(commands[1].velocity, commands[0].velocity);
}

// Stands in for an IK whose first reply is lost: it answers only the second copy of each state.
TEST_F(Roles, ThePlantAsksAgainForACommandThatDidNotCome) {
  int states_seen = 0;
  const transport::Subscription lossy = bus_.subscribe<handarm::joint_state_t>(
      [&](const handarm::joint_state_t& state) {
        if (++states_seen % 2 == 1) return;
        bus_.publish(holdingCommandFor(state));
      },
      transport::kUnboundedQueue);
  node::PlantNode plant_node(node::plantPart(scenario_), kRun);
  runtime::PlantRole plant(bus_, plant_node, 20ms, 3);
  ASSERT_TRUE(plant.run(always_));
  bus_.handlePending();
  EXPECT_EQ(plant_node.tick(), 20);
  EXPECT_EQ(plant.resentStates(), 21);
  EXPECT_EQ(states_seen, 42);  // two per tick: the last tick's state is answered too
}

// The answer to the last state is lost: the plant asks again, or the run's end (the IK's status of the last
// tick, which the supervisor waits for) would never come.
TEST_F(Roles, TheLastStateIsAskedForAgainWhenItsAnswerIsLost) {
  int64_t last_tick_states = 0;
  const transport::Subscription lossy = bus_.subscribe<handarm::joint_state_t>(
      [&](const handarm::joint_state_t& state) {
        if (state.tick == 20 && ++last_tick_states == 1) return;
        bus_.publish(holdingCommandFor(state));
      },
      transport::kUnboundedQueue);
  node::PlantNode plant_node(node::plantPart(scenario_), kRun);
  runtime::PlantRole plant(bus_, plant_node, 20ms, 3);
  ASSERT_TRUE(plant.run(always_));
  EXPECT_EQ(last_tick_states, 2);
  EXPECT_EQ(plant.resentStates(), 1);
}

// A loaded machine: the plant was not scheduled until after its reply timeout, and the command came
// meanwhile. It is read, not taken for lost (in process, with one attempt, that failed the run).
TEST_F(Roles, ACommandWaitingWhenTheReplyTimeoutPassesIsTakenNotLost) {
  const transport::Subscription slow = bus_.subscribe<handarm::joint_state_t>(
      [&](const handarm::joint_state_t& state) {
        bus_.publish(holdingCommandFor(state));
        std::this_thread::sleep_for(40ms);  // the plant's timeout passes before it reads the command
      },
      transport::kUnboundedQueue);
  node::PlantNode plant_node(node::plantPart(scenario_), kRun);
  runtime::PlantRole plant(bus_, plant_node, 10ms, 1);
  ASSERT_TRUE(plant.run(always_));
  EXPECT_EQ(plant_node.tick(), 20);
  EXPECT_EQ(plant.resentStates(), 0);
}

TEST_F(Roles, NoCommandAtAllFailsNamingTheTickAfterEveryAttempt) {
  std::vector<handarm::joint_state_t> states;
  const transport::Subscription state_log = record(states);
  node::PlantNode plant_node(node::plantPart(scenario_), kRun);
  runtime::PlantRole plant(bus_, plant_node, 30ms, 3);
  try {
    plant.run(always_);
    FAIL() << "no error";
  } catch (const transport::TransportError& e) {
    EXPECT_STREQ(e.what(), "no RUN1_COMMAND for tick 0 after 3 x 30 ms");
  }
  EXPECT_EQ(states.size(), 3u);
  EXPECT_EQ(plant.resentStates(), 2);
}

TEST_F(Roles, ThePlantStopsWhenToldWhileWaiting) {
  node::PlantNode plant_node(node::plantPart(scenario_), kRun);
  runtime::PlantRole plant(bus_, plant_node, 1000ms, 3);
  int turns = 0;
  EXPECT_FALSE(plant.run([&] { return ++turns < 3; }));
  EXPECT_EQ(plant_node.tick(), 0);
}

// Tick k's state brings the set-point for tick k+2, tick 0's also those for ticks 0 and 1; a state of
// another run brings none.
TEST_F(Roles, TheSupervisorAnswersAStateWithTheSetpointsAhead) {
  std::vector<handarm::setpoint_t> setpoints;
  const transport::Subscription setpoint_log = record(setpoints);
  node::SupervisorNode supervisor_node(node::supervisorPart(scenario_), kRun);
  const runtime::SupervisorRole supervisor(bus_, supervisor_node, description());
  const node::PlantNode plant_node(node::plantPart(scenario_), kRun);
  handarm::joint_state_t state = plant_node.state();
  state.run_id = "other";
  bus_.publish(state);
  bus_.handlePending();
  EXPECT_TRUE(setpoints.empty());
  bus_.publish(plant_node.state());
  bus_.handlePending();
  ASSERT_FALSE(setpoints.empty());
  std::vector<int64_t> ticks;
  for (const handarm::setpoint_t& setpoint : setpoints) ticks.push_back(setpoint.tick);
  EXPECT_EQ(ticks, (std::vector<int64_t>{0, 1, 2}));
  handarm::joint_state_t next = plant_node.state();
  next.tick = 1;
  bus_.publish(next);
  bus_.handlePending();
  ASSERT_EQ(setpoints.size(), 4u);
  EXPECT_EQ(setpoints[3].tick, 3);
  EXPECT_FALSE(supervisor.complete());
}

}  // namespace
}  // namespace handarm::test
