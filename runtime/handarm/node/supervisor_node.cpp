#include "handarm/node/supervisor_node.hpp"

#include <algorithm>

#include <Eigen/Geometry>

#include "handarm/node/scenario_task.hpp"

namespace handarm::node {
namespace {

// x_d(t): from the task's value at initial_q (a pose; and distances for the whole hand) by the
// trajectory's displacement, rotation and distance change.
ik::QuinticTrajectory scenarioTrajectory(const config::Scenario& scenario) {
  const model::Model& model = *scenario.model;
  model::Data data(model);
  model::forwardKinematics(model, data, scenario.plant.initial_q);
  ik::Target start;
  makeTask(scenario.task, scenario.controller.arm_group, model)->valueAt(data, start);
  const config::TrajectoryConfig& move = scenario.trajectory;
  Eigen::Isometry3d end = start.pose;
  end.translation() += move.displacement;
  const double angle = move.rotation.norm();
  if (angle > 0)
    end.linear() = Eigen::AngleAxisd(angle, move.rotation / angle).toRotationMatrix() * start.pose.linear();
  return ik::QuinticTrajectory(start.pose, end, move.duration, scenario.task.dimension(), start.distances,
                               start.distances + move.distance_change);
}

}  // namespace

SupervisorPart supervisorPart(const config::Scenario& scenario) {
  return {scenarioTrajectory(scenario), scenario.trajectory.start_time, scenario.force, scenario.clock(),
          messageShape(scenario)};
}

SupervisorNode::SupervisorNode(SupervisorPart part, std::string run_id)
    : run_id_(std::move(run_id)),
      shape_(std::move(part.shape)),
      period_(part.clock.period),
      last_tick_(shape_.last_tick),
      real_time_(part.clock.real_time),
      trajectory_start_(part.trajectory_start),
      task_dimension_(shape_.task_dimension),
      trajectory_(std::move(part.trajectory)),
      force_(std::move(part.force)) {
  outbox_.reserve(kCatchUpTicks + 3);
}

void SupervisorNode::setpointFor(int64_t tick, handarm::setpoint_t& setpoint) const {
  const double time = static_cast<double>(tick) * period_;
  trajectory_.sample(time - trajectory_start_, target_);
  setpoint.utime = tickUtime(tick, period_);
  setpoint.run_id = run_id_;
  setpoint.tick = tick;
  packGoal(target_, task_dimension_, setpoint);
  if (force_.enabled) {
    const double since = time - force_.start_time;
    const double ramp = since < 0 ? 0.0 : force_.ramp_time > 0 ? std::min(1.0, since / force_.ramp_time) : 1.0;
    setpoint.force_dim = 3;
    setpoint.f_d.assign({ramp * force_.desired.x(), ramp * force_.desired.y(), ramp * force_.desired.z()});
  } else {
    setpoint.force_dim = 0;
    setpoint.f_d.clear();
  }
}

bool SupervisorNode::fromThisRun(const std::string& run_id) {
  if (run_id == run_id_) return true;
  ++rejected_.other_run;
  return false;
}

const std::vector<handarm::setpoint_t>& SupervisorNode::onState(const handarm::joint_state_t& state) {
  outbox_.clear();
  if (!fromThisRun(state.run_id)) return outbox_;
  if (!isSound(shape_, state, rejected_)) return outbox_;
  if (state.tick < 0) {
    ++rejected_.past_tick;
    return outbox_;
  }
  const auto add = [this](int64_t tick) {
    if (tick > last_tick_ + 1) return;  // the IK's last answer (tick last_tick_) uses last_tick_ + 1
    outbox_.emplace_back();
    setpointFor(tick, outbox_.back());
  };
  if (state.tick == next_state_tick_ - 1) {
    // The plant re-sent its state: a message of the tick was lost, perhaps one of the set-points the IK
    // needs now (ticks k and k+1). Set-points depend on the tick alone, so sending them again is safe.
    for (int64_t tick = state.tick; tick <= state.tick + 2; ++tick) add(tick);
    return outbox_;
  }
  if (state.tick < next_state_tick_) return outbox_;  // an older repeat: nothing is waiting for it
  // In real time the plant does not wait: after a gap only the newest ticks' set-points matter.
  if (state.tick > last_tick_ || (!real_time_ && state.tick > next_state_tick_ + kCatchUpTicks)) {
    ++rejected_.future_tick;
    return outbox_;
  }
  // A state we missed (lost) is caught up: the set-points it would have brought go out now.
  for (int64_t tick = std::max(next_state_tick_, state.tick - kCatchUpTicks); tick <= state.tick; ++tick) {
    if (tick == 0) {
      add(0);
      add(1);
    }
    add(tick + 2);
  }
  next_state_tick_ = state.tick + 1;
  return outbox_;
}

bool SupervisorNode::onIkStatus(const handarm::ik_status_t& status) {
  if (!fromThisRun(status.run_id)) return complete_;
  if (!allFinite(status)) {
    ++rejected_.not_finite;
    return complete_;
  }
  // The IK answers the last tick with the set-point for last + 1, which goes out for the state of last - 1.
  if (status.tick == last_tick_ && next_state_tick_ >= last_tick_) complete_ = true;
  return complete_;
}

handarm::run_control_t SupervisorNode::stopMessage(int64_t wall_utime) const {
  handarm::run_control_t message;
  message.utime = wall_utime;
  message.run_id = run_id_;
  message.tick = last_tick_;
  message.command = handarm::run_control_t::STOP;
  message.reason = "scenario complete";
  return message;
}

}  // namespace handarm::node
