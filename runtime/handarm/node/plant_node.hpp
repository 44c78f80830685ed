// The plant's role: the plant of a scenario (plant.type: the ODE plant or the kinematic one). Tick k's state and force
// go out; in lockstep the command answering tick k steps the plant by one control period to tick k+1. In real time the
// plant steps when the wall clock says so with the newest command it has (one answering tick k, or a late one answering
// an earlier tick), or with none: the servos keep the last set-point and the watchdog runs. The run ends with the state
// of the last tick (duration / T). Commands are checked before they touch the plant: another run id, arrays of another
// size than the robot's, NaN or inf, a tick other than the current one (in real time: a future one, or one older than
// the command in use) -> dropped and counted.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "handarm/config/scenario.hpp"
#include "handarm/force_t.hpp"
#include "handarm/joint_command_t.hpp"
#include "handarm/joint_state_t.hpp"
#include "handarm/node/message_checks.hpp"
#include "handarm/sim/plant.hpp"

namespace handarm::node {

// What the plant node uses of a run.
struct PlantPart {
  std::shared_ptr<const model::Model> model;
  sim::PlantConfig plant;
  config::RunClock clock;
  MessageShape shape;
};
PlantPart plantPart(const config::Scenario& scenario);

class PlantNode {
 public:
  PlantNode(PlantPart part, std::string run_id);

  // Of the current tick.
  int64_t tick() const { return state_.tick; }
  const handarm::joint_state_t& state() const { return state_; }
  const handarm::force_t& force() const { return force_; }
  int64_t lastTick() const { return last_tick_; }
  double period() const { return period_; }
  bool realTime() const { return real_time_mode_; }

  // Takes the command if it answers the current tick and is sound; true when it was taken. A second
  // copy of a taken command (a re-sent reply) is ignored without counting as a rejection.
  bool accept(const handarm::joint_command_t& command);
  bool commandReady() const { return command_ready_; }

  // Steps the plant with the taken command to the next tick. Precondition: commandReady() and
  // tick() < lastTick().
  void advance();

  // Real time: steps to the next tick with the newest command taken since the last step, or without
  // one. Precondition: tick() < lastTick().
  void advanceOnTime();

  struct RealTimeCounts {
    int64_t on_time = 0;  // steps with the command answering their tick
    int64_t late = 0;     // steps with a command answering an earlier tick
    int64_t missing = 0;  // steps without a new command
  };
  const RealTimeCounts& realTimeCounts() const { return real_time_; }

  const RejectionCounts& rejected() const { return rejected_; }
  const sim::PlantInterface& plant() const { return *plant_; }

 private:
  void publishable(const sim::State& state);

  std::shared_ptr<const model::Model> model_;  // the plant's
  std::string run_id_;
  MessageShape shape_;
  double period_;
  int64_t last_tick_;
  std::unique_ptr<sim::PlantInterface> plant_;
  sim::Command command_;
  bool command_ready_ = false;
  bool real_time_mode_;
  int64_t command_tick_ = -1;  // the tick the taken command answers
  RealTimeCounts real_time_;
  handarm::joint_state_t state_;
  handarm::force_t force_;
  RejectionCounts rejected_;
};

// "598 steps on time, 1 with a late command, 1 without a new one".
std::string describe(const PlantNode::RealTimeCounts& counts);
// The counts of a text that holds describe()'s (the plant's log line), nullopt if it holds none.
std::optional<PlantNode::RealTimeCounts> findRealTimeCounts(const std::string& text);

// The verdict on a real-time loop: "0.3 % of the steps without an on-time command (at most 5 %)", or with
// `failed` set, "... more than run.max_missed_share 5 %".
struct MissedSteps {
  bool failed = false;
  std::string text;
};
MissedSteps judgeMissedSteps(const PlantNode::RealTimeCounts& counts, double max_missed_share);

}  // namespace handarm::node
