// The plant's role: the ODE plant of a scenario in lockstep. Tick k's state and force go out; the
// command answering tick k steps the plant by one control period to tick k+1. The run ends with the
// state of the last tick (duration / T). Commands are checked before they touch the plant: another run
// id, arrays of another size than the robot's, NaN or inf, a tick other than the current one -> dropped
// and counted.
#pragma once

#include <cstdint>
#include <string>

#include "handarm/config/scenario.hpp"
#include "handarm/force_t.hpp"
#include "handarm/joint_command_t.hpp"
#include "handarm/joint_state_t.hpp"
#include "handarm/node/message_checks.hpp"
#include "handarm/sim/plant.hpp"

namespace handarm::node {

class PlantNode {
 public:
  PlantNode(const config::Scenario& scenario, const model::Model& model, std::string run_id);

  // Of the current tick.
  int64_t tick() const { return state_.tick; }
  const handarm::joint_state_t& state() const { return state_; }
  const handarm::force_t& force() const { return force_; }
  int64_t lastTick() const { return last_tick_; }

  // Takes the command if it answers the current tick and is sound; true when it was taken. A second
  // copy of a taken command (a re-sent reply) is ignored without counting as a rejection.
  bool accept(const handarm::joint_command_t& command);
  bool commandReady() const { return command_ready_; }

  // Steps the plant with the taken command to the next tick. Precondition: commandReady() and
  // tick() < lastTick().
  void advance();

  const RejectionCounts& rejected() const { return rejected_; }
  const sim::Plant& plant() const { return plant_; }

 private:
  void publishable(const sim::State& state);

  std::string run_id_;
  double period_;
  int64_t last_tick_;
  sim::Plant plant_;
  sim::Command command_;
  bool command_ready_ = false;
  handarm::joint_state_t state_;
  handarm::force_t force_;
  RejectionCounts rejected_;
};

}  // namespace handarm::node
