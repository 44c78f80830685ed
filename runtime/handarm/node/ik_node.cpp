#include "handarm/node/ik_node.hpp"

#include <algorithm>
#include <cassert>

#include "handarm/node/scenario_task.hpp"

namespace handarm::node {
namespace {

size_t slotOf(int64_t tick, int slots) { return static_cast<size_t>(tick % slots); }

}  // namespace

IkPart ikPart(const config::Scenario& scenario) {
  IkPart part{scenario.model, scenario.task, scenario.controller, {}, -1, scenario.clock(), messageShape(scenario)};
  if (scenario.force.enabled) {
    part.force_loop = scenario.force.loop;
    const auto& sensors = part.shape.sensors;
    part.force_sensor =
        static_cast<int>(std::find(sensors.begin(), sensors.end(), scenario.force.sensor) - sensors.begin());
    assert(part.force_sensor < static_cast<int>(sensors.size()));  // loadScenario checks that it is a plant sensor
  }
  return part;
}

IkNode::IkNode(IkPart part, std::string run_id)
    : model_(std::move(part.model)),
      run_id_(std::move(run_id)),
      period_(part.clock.period),
      last_tick_(part.shape.last_tick),
      real_time_(part.clock.real_time),
      task_(makeTask(part.task, part.controller.arm_group, *model_)),
      controller_(makeController(part.controller, *model_, *task_)),
      force_loop_(part.force_loop ? std::make_unique<ik::ForceLoop>(*part.force_loop) : nullptr),
      control_(*controller_, force_loop_.get()),
      force_sensor_(part.force_sensor),
      shape_(std::move(part.shape)),
      q_measured_(model_->nq()),
      q_command_(model_->nq()) {
  gains_.behaviour = controller_->behaviour();
  const auto nq = static_cast<size_t>(model_->nq());
  command_.run_id = status_.run_id = gains_.run_id = run_id_;
  command_.num_joints = model_->nq();
  command_.position.resize(nq);
  command_.velocity.resize(nq);
  for (handarm::setpoint_t& slot : setpoints_) {  // room for every set-point, so that storing one never allocates
    slot.x_d.reserve(9);
    slot.xdot_d.reserve(9);
    slot.f_d.reserve(3);
    slot.run_id.reserve(run_id_.size());
  }
  now_.velocity.resize(task_->dimension());
  next_.velocity.resize(task_->dimension());
  status_.status.reserve(16);
}

bool IkNode::fromThisRun(const std::string& run_id) {
  if (run_id == run_id_) return true;
  ++rejected_.other_run;
  return false;
}

bool IkNode::inWindow(int64_t tick, int64_t first, int64_t last) {
  if (tick < first) {
    ++rejected_.past_tick;
    return false;
  }
  if (tick > last) {
    ++rejected_.future_tick;
    return false;
  }
  return true;
}

bool IkNode::admitTick(int64_t tick) {
  if (real_time_ && tick > next_tick_ && tick <= last_tick_) {
    // Behind the wall clock: the ticks in between are gone, answer the newest (state and force come
    // in either order, so either may move us on).
    skipped_ticks_ += tick - next_tick_;
    next_tick_ = tick;
    state_ready_ = force_ready_ = false;
  }
  return inWindow(tick, next_tick_, next_tick_);
}

IkNode::StateResult IkNode::onState(const handarm::joint_state_t& state) {
  if (!fromThisRun(state.run_id)) return StateResult::kRejected;
  // Checked before its tick can move the node on (in real time).
  if (!isSound(shape_, state, rejected_)) return StateResult::kRejected;
  if (state.tick == next_tick_ - 1) return StateResult::kRepeat;                // our reply was lost
  if (state.tick == next_tick_ && state_ready_) return StateResult::kRejected;  // already waiting on it
  if (!admitTick(state.tick)) return StateResult::kRejected;
  for (size_t j = 0; j < state.position.size(); ++j) q_measured_[static_cast<Eigen::Index>(j)] = state.position[j];
  state_ready_ = true;
  return StateResult::kNew;
}

void IkNode::onSetpoint(const handarm::setpoint_t& setpoint) {
  if (!fromThisRun(setpoint.run_id)) return;
  if (!inWindow(setpoint.tick, next_tick_, next_tick_ + kSetpointSlots - 1)) return;
  if (!isSound(shape_, setpoint, rejected_)) return;
  const size_t slot = slotOf(setpoint.tick, kSetpointSlots);
  setpoints_[slot] = setpoint;
  setpoint_valid_[slot] = true;
}

void IkNode::onForce(const handarm::force_t& force) {
  if (!force_loop_ || !fromThisRun(force.run_id)) return;
  if (!fitsShape(shape_, force)) {
    ++rejected_.wrong_size;
    return;
  }
  const handarm::force_sensor_t& sensor = force.sensors[static_cast<size_t>(force_sensor_)];
  if (!allFinite(sensor.force_base)) {
    ++rejected_.not_finite;
    return;
  }
  if (force.tick == next_tick_ - 1) return;  // re-sent with a repeated state
  if (!admitTick(force.tick)) return;
  measured_force_ = Eigen::Vector3d(sensor.force_base[0], sensor.force_base[1], sensor.force_base[2]);
  force_ready_ = true;
}

const handarm::setpoint_t* IkNode::setpoint(int64_t tick) const {
  const size_t slot = slotOf(tick, kSetpointSlots);
  return setpoint_valid_[slot] && setpoints_[slot].tick == tick ? &setpoints_[slot] : nullptr;
}

bool IkNode::ready() const {
  return state_ready_ && (!force_loop_ || force_ready_) && setpoint(next_tick_) != nullptr &&
         setpoint(next_tick_ + 1) != nullptr;
}

void IkNode::answer() {
  assert(ready());
  const int64_t tick = next_tick_;
  const double time = static_cast<double>(tick) * period_;
  const handarm::setpoint_t& current = *setpoint(tick);
  // The command starts where the arm is; in real time the first tick answered may come after tick 0.
  if (!commanding_) q_command_ = q_measured_;
  commanding_ = true;

  // The tracking error: x_d(t_k) (with the force loop's offset, which q_cmd,k was sent to) at the measured q.
  unpackGoal(current, now_);
  control_.measure(q_measured_, now_);

  unpackGoal(*setpoint(tick + 1), next_);
  const Eigen::Vector3d desired_force =
      force_loop_ ? Eigen::Vector3d(current.f_d[0], current.f_d[1], current.f_d[2]) : Eigen::Vector3d::Zero();
  const auto start = std::chrono::steady_clock::now();
  control_.command(time, next_, desired_force, measured_force_, q_command_);
  const double solver_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();

  const int64_t utime = tickUtime(tick, period_);
  command_.utime = status_.utime = gains_.utime = utime;
  command_.tick = status_.tick = gains_.tick = tick;
  const Eigen::VectorXd& qdot = control_.qdot();
  for (int j = 0; j < model_->nq(); ++j) {
    command_.position[static_cast<size_t>(j)] = q_command_[j];
    command_.velocity[static_cast<size_t>(j)] = qdot[j];
  }
  const ik::ControlStatus control_status = controller_->status();
  status_.tracking_error = task_->positionError(control_.error());
  status_.iterations = 1;
  status_.solver_us = solver_us;
  status_.status = control_status.name;
  status_.dropped_messages = rejected_.total();
  gains_.alpha1 = control_status.gains.alpha1;
  gains_.alpha2 = control_status.gains.alpha2;
  gains_.alpha3 = control_status.gains.alpha3;

  setpoint_valid_[slotOf(tick, kSetpointSlots)] = false;
  state_ready_ = force_ready_ = false;
  next_tick_ = tick + 1;
}

}  // namespace handarm::node
