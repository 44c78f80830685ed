#include "handarm/node/figure_table.hpp"

#include <algorithm>

#include "handarm/ik/stacked_task.hpp"
#include "handarm/node/message_checks.hpp"
#include "handarm/node/message_columns.hpp"
#include "handarm/node/scenario_task.hpp"

namespace handarm::node {

FigureTable::FigureTable(const config::Scenario& scenario, std::string run_id, std::unique_ptr<io::LineSink> sink)
    : model_(scenario.model),
      run_id_(std::move(run_id)),
      sink_(std::move(sink)),
      period_(scenario.controller.period),
      task_(makeTask(scenario.task, scenario.controller.arm_group, *model_)),
      task_dimension_(task_->dimension()),
      force_sensor_(-1),
      data_(*model_),
      stack_(makeStackedTasks(scenario.controller.stack, *model_)),
      stack_goals_(stack_.size()) {
  for (size_t s = 0; s < scenario.plant.sensors.size(); ++s) {
    if (scenario.force.enabled && scenario.plant.sensors[s].link == scenario.force.sensor)
      force_sensor_ = static_cast<int>(s);
  }
  force_sensor_name_ = scenario.force.sensor;
  x_.resize(task_dimension_);
  for (Slot& slot : slots_) {
    slot.q.resize(model_->nq());
    slot.x_d.resize(task_dimension_);
    slot.f_d.resize(3);
    slot.f.resize(3);
  }
  line_.addText("t_s");
  line_.addText("tick");
  // The set-point table's names (node::messageColumns), with the logger's joint names.
  struct HeaderWriter {
    io::CsvLine& line;
    void number(const ColumnName& name, double) { line.addText(name.text()); }
  } header{line_};
  detail::taskVector("xd", false, std::vector<double>(static_cast<size_t>(task_dimension_)), header);
  detail::taskVector("x", false, std::vector<double>(static_cast<size_t>(task_dimension_)), header);
  line_.addText("error_mm");
  detail::joints("q", "rad", "m", std::vector<double>(static_cast<size_t>(model_->nq())),
                 TableLabels::of(*model_, period_), header);
  for (const char* alpha : {"alpha1_ratio", "alpha2_ratio", "alpha3_ratio"}) line_.addText(alpha);
  if (force_sensor_ >= 0) {
    for (const char* axis : detail::kAxes) line_.addText(std::string("fd_") + axis + "_n");
    for (const char* axis : detail::kAxes) line_.addText(std::string("f_") + axis + "_n");
  }
  int widest = 1;
  for (size_t k = 0; k < stack_.size(); ++k) {
    const config::StackTaskConfig& config = scenario.controller.stack[k];
    stack_kinds_.push_back(config.kind);
    const std::string name = "stack" + std::to_string(k + 1) + "_" + config::stackTaskKindName(config.kind) + "_" +
                             (config.kind == config::StackTaskConfig::Kind::kPosture ? config.group : config.frame);
    switch (config.kind) {
      case config::StackTaskConfig::Kind::kPosition: line_.addText(name + "_error_mm"); break;
      case config::StackTaskConfig::Kind::kPose:
        line_.addText(name + "_position_error_mm");
        line_.addText(name + "_orientation_error_rad");
        break;
      default: line_.addText(name + "_error_rad");
    }
    widest = std::max(widest, ik::dimensionOf(stack_[k]));
  }
  stack_error_.resize(widest);
  stack_jacobian_.resize(widest, model_->nq());
  sink_->writeLine(line_.finish());
}

void FigureTable::addStackErrors(const Eigen::VectorXd& q) {
  for (size_t k = 0; k < stack_.size(); ++k) {
    ik::StackedTask& stacked = stack_[k];
    // Held where the task was at the first row, as the IK holds it from its first step.
    if (!stack_goals_taken_) ik::holdWhereItIs(stacked, data_, q, stack_goals_[k]);
    const int rows = ik::dimensionOf(stacked);
    auto error = stack_error_.head(rows);
    auto jacobian = stack_jacobian_.topRows(rows);
    ik::evaluateStackedTask(stacked, data_, q, stack_goals_[k], error, jacobian);
    const config::StackTaskConfig::Kind kind = stack_kinds_[k];
    if (kind == config::StackTaskConfig::Kind::kPosture) {
      line_.addNumber(error.norm());
      continue;
    }
    if (kind != config::StackTaskConfig::Kind::kOrientation) line_.addNumber(stacked.task->positionError(error) * 1e3);
    if (kind != config::StackTaskConfig::Kind::kPosition) line_.addNumber(stacked.task->orientationError(error));
  }
  stack_goals_taken_ = true;
}

FigureTable::Slot* FigureTable::slotFor(const std::string& run_id, int64_t tick) {
  if (run_id != run_id_ || tick < next_tick_ || tick >= next_tick_ + kSlots) return nullptr;
  Slot& slot = slots_[static_cast<size_t>(tick % kSlots)];
  if (slot.tick != tick) {
    slot.tick = tick;
    slot.state = slot.setpoint = slot.gains = slot.force = false;
  }
  return &slot;
}

void FigureTable::onState(const handarm::joint_state_t& state) {
  Slot* slot = slotFor(state.run_id, state.tick);
  if (slot == nullptr || state.position.size() != static_cast<size_t>(model_->nq()) || !allFinite(state.position))
    return;
  for (int j = 0; j < model_->nq(); ++j) slot->q[j] = state.position[static_cast<size_t>(j)];
  slot->state = true;
  writeReadyRows();
}

void FigureTable::onSetpoint(const handarm::setpoint_t& setpoint) {
  Slot* slot = slotFor(setpoint.run_id, setpoint.tick);
  if (slot == nullptr || setpoint.x_d.size() != static_cast<size_t>(task_dimension_)) return;
  for (int i = 0; i < task_dimension_; ++i) slot->x_d[i] = setpoint.x_d[static_cast<size_t>(i)];
  const bool with_force = setpoint.f_d.size() == 3;
  for (int i = 0; i < 3; ++i) slot->f_d[i] = with_force ? setpoint.f_d[static_cast<size_t>(i)] : 0.0;
  slot->setpoint = true;
  writeReadyRows();
}

void FigureTable::onGains(const handarm::gains_t& gains) {
  Slot* slot = slotFor(gains.run_id, gains.tick);
  if (slot == nullptr) return;
  slot->alpha = Eigen::Vector3d(gains.alpha1, gains.alpha2, gains.alpha3);
  slot->gains = true;
  writeReadyRows();
}

void FigureTable::onForce(const handarm::force_t& force) {
  if (force_sensor_ < 0) return;
  Slot* slot = slotFor(force.run_id, force.tick);
  if (slot == nullptr || force.sensors.size() <= static_cast<size_t>(force_sensor_)) return;
  const handarm::force_sensor_t& sensor = force.sensors[static_cast<size_t>(force_sensor_)];
  if (sensor.name != force_sensor_name_) return;
  for (int i = 0; i < 3; ++i) slot->f[i] = sensor.force_base[i];
  slot->force = true;
  writeReadyRows();
}

void FigureTable::moveOn(int64_t reached) {
  const int64_t first = reached - kSlots + 1;
  if (first <= next_tick_) return;
  skipped_ += first - next_tick_;
  next_tick_ = first;
  writeReadyRows();
}

void FigureTable::writeReadyRows() {
  for (;;) {
    Slot& next = slots_[static_cast<size_t>(next_tick_ % kSlots)];
    const bool complete =
        next.tick == next_tick_ && next.state && next.setpoint && next.gains && (force_sensor_ < 0 || next.force);
    if (complete) {
      writeRow(next);
    } else {
      // A tick whose messages can no longer all come: the newest slot is a full window ahead.
      const Slot& newest = slots_[static_cast<size_t>((next_tick_ + kSlots - 1) % kSlots)];
      if (newest.tick != next_tick_ + kSlots - 1) return;
      ++skipped_;
    }
    ++next_tick_;
  }
}

void FigureTable::writeRow(const Slot& slot) {
  model::forwardKinematics(*model_, data_, slot.q);
  task_->valueAt(data_, value_);
  taskVector(value_, task_dimension_, x_);
  line_.clear();
  line_.addNumber(static_cast<double>(tickUtime(slot.tick, period_)) / 1e6);
  line_.addInteger(slot.tick);
  for (int i = 0; i < task_dimension_; ++i) line_.addNumber(slot.x_d[i]);
  for (int i = 0; i < task_dimension_; ++i) line_.addNumber(x_[i]);
  line_.addNumber((slot.x_d.head<3>() - x_.head<3>()).norm() * 1e3);
  for (int j = 0; j < model_->nq(); ++j) line_.addNumber(slot.q[j]);
  for (int i = 0; i < 3; ++i) line_.addNumber(slot.alpha[i]);
  if (force_sensor_ >= 0) {
    for (int i = 0; i < 3; ++i) line_.addNumber(slot.f_d[i]);
    for (int i = 0; i < 3; ++i) line_.addNumber(slot.f[i]);
  }
  addStackErrors(slot.q);
  sink_->writeLine(line_.finish());
}

}  // namespace handarm::node
