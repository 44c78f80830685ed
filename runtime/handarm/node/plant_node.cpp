#include "handarm/node/plant_node.hpp"

#include <cassert>
#include <cstdio>
#include <regex>

namespace handarm::node {

PlantPart plantPart(const config::Scenario& scenario) {
  return {scenario.model, scenario.plant, scenario.clock(), messageShape(scenario)};
}

PlantNode::PlantNode(PlantPart part, std::string run_id)
    : model_(std::move(part.model)),
      run_id_(std::move(run_id)),
      shape_(std::move(part.shape)),
      period_(part.clock.period),
      last_tick_(shape_.last_tick),
      plant_(sim::makePlant(*model_, part.plant)),
      real_time_mode_(part.clock.real_time) {
  const int nq = model_->nq();
  command_.q.resize(nq);
  command_.velocity.resize(nq);
  state_.run_id = run_id_;
  state_.num_joints = nq;
  state_.position.resize(static_cast<size_t>(nq));
  state_.velocity.resize(static_cast<size_t>(nq));
  state_.effort.resize(static_cast<size_t>(nq));
  force_.run_id = run_id_;
  force_.num_sensors = static_cast<int32_t>(shape_.sensors.size());
  force_.sensors.resize(shape_.sensors.size());
  for (size_t i = 0; i < force_.sensors.size(); ++i) force_.sensors[i].name = shape_.sensors[i];
  state_.tick = 0;
  publishable(plant_->state());
}

void PlantNode::publishable(const sim::State& state) {
  state_.utime = tickUtime(state_.tick, period_);
  for (int i = 0; i < state_.num_joints; ++i) {
    const auto j = static_cast<size_t>(i);
    state_.position[j] = state.q[i];
    state_.velocity[j] = state.velocity[i];
    state_.effort[j] = state.torque[i];
  }
  force_.utime = state_.utime;
  force_.tick = state_.tick;
  for (size_t s = 0; s < force_.sensors.size(); ++s) {
    const sim::SensorReading& reading = state.sensors[s];
    handarm::force_sensor_t& sensor = force_.sensors[s];
    for (int a = 0; a < 3; ++a) {
      sensor.force_sensor[a] = reading.force_sensor[a];
      sensor.torque_sensor[a] = reading.torque_sensor[a];
      sensor.force_base[a] = reading.force_base[a];
      sensor.torque_base[a] = reading.torque_base[a];
    }
    sensor.contact = reading.contact;
  }
}

bool PlantNode::accept(const handarm::joint_command_t& command) {
  if (command.run_id != run_id_) {
    ++rejected_.other_run;
    return false;
  }
  // In real time a late answer to an earlier tick is still the newest command, unless a newer one came.
  const int64_t oldest = real_time_mode_ ? command_tick_ + 1 : state_.tick;
  if (command.tick < oldest || (command.tick == state_.tick && command_ready_)) {
    if (command.tick < oldest) ++rejected_.past_tick;
    return false;
  }
  if (command.tick > state_.tick) {
    ++rejected_.future_tick;
    return false;
  }
  if (!isSound(shape_, command, rejected_)) return false;
  for (size_t j = 0; j < command.position.size(); ++j) {
    command_.q[static_cast<Eigen::Index>(j)] = command.position[j];
    command_.velocity[static_cast<Eigen::Index>(j)] = command.velocity[j];
  }
  command_ready_ = true;
  command_tick_ = command.tick;
  return true;
}

void PlantNode::advance() {
  assert(command_ready_ && state_.tick < last_tick_);
  const sim::State& state = plant_->step(command_);
  command_ready_ = false;
  ++state_.tick;
  publishable(state);
}

void PlantNode::advanceOnTime() {
  assert(state_.tick < last_tick_);
  if (!command_ready_) {
    ++real_time_.missing;
  } else if (command_tick_ == state_.tick) {
    ++real_time_.on_time;
  } else {
    ++real_time_.late;
  }
  const sim::State& state = command_ready_ ? plant_->step(command_) : plant_->step();
  command_ready_ = false;
  ++state_.tick;
  publishable(state);
}

std::string describe(const PlantNode::RealTimeCounts& counts) {
  return std::to_string(counts.on_time) + " steps on time, " + std::to_string(counts.late) + " with a late command, " +
         std::to_string(counts.missing) + " without a new one";
}

std::optional<PlantNode::RealTimeCounts> findRealTimeCounts(const std::string& text) {
  static const std::regex counts("(\\d+) steps on time, (\\d+) with a late command, (\\d+) without a new one");
  std::smatch found;
  if (!std::regex_search(text, found, counts)) return std::nullopt;
  return PlantNode::RealTimeCounts{std::stoll(found[1]), std::stoll(found[2]), std::stoll(found[3])};
}

MissedSteps judgeMissedSteps(const PlantNode::RealTimeCounts& counts, double max_missed_share) {
  const int64_t steps = counts.on_time + counts.late + counts.missing;
  const double share =
      steps == 0 ? 0.0 : static_cast<double>(counts.late + counts.missing) / static_cast<double>(steps);
  const auto percent = [](double fraction) {
    char text[32];
    std::snprintf(text, sizeof text, "%.1f %%", 100 * fraction);
    return std::string(text);
  };
  MissedSteps verdict;
  verdict.failed = share > max_missed_share;
  verdict.text = percent(share) + " of the steps without an on-time command " +
                 (verdict.failed ? "- more than run.max_missed_share " : "(run.max_missed_share ") +
                 percent(max_missed_share) + (verdict.failed ? "" : ")");
  return verdict;
}

}  // namespace handarm::node
