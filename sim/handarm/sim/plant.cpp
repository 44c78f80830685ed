#include "handarm/sim/plant.hpp"

#include <algorithm>

#include "handarm/sim/kinematic_plant.hpp"
#include "handarm/sim/plant_checks.hpp"
#include "handarm/sim/plant_world.hpp"

namespace handarm::sim {

using detail::checkJointVector;

Plant::Plant(const model::Model& model, const PlantConfig& config) : world_(std::make_unique<World>(model, config)) {}
Plant::~Plant() = default;
Plant::Plant(Plant&&) noexcept = default;
Plant& Plant::operator=(Plant&&) noexcept = default;

const State& Plant::step(const Command& command) {
  World& w = *world_;
  checkJointVector(w.model, command.q, "Command.q");
  if (command.velocity.size() != 0) checkJointVector(w.model, command.velocity, "Command.velocity");
  for (int i = 0; i < w.model.nq(); ++i) {
    const double clamped = std::clamp(command.q[i], w.model.limits(i).lower, w.model.limits(i).upper);
    if (clamped != command.q[i]) ++w.state.clamped_setpoints;
    w.state.setpoint[i] = clamped;
    w.velocity_feedforward[i] = command.velocity.size() != 0 ? command.velocity[i] : 0.0;
  }
  w.steps_since_command = 0;
  return w.advance();
}

const State& Plant::step() { return world_->advance(); }

const State& Plant::state() const { return world_->state; }
const model::Model& Plant::model() const { return world_->model; }
const PlantConfig& Plant::config() const { return world_->config; }
const ServoGains& Plant::gains() const { return world_->gains; }
const std::vector<std::string>& Plant::objectNames() const { return world_->object_names; }

std::unique_ptr<PlantInterface> makePlant(const model::Model& model, const PlantConfig& config) {
  if (config.type == PlantType::kKinematic) return std::make_unique<KinematicPlant>(model, config);
  return std::make_unique<Plant>(model, config);
}

}  // namespace handarm::sim
