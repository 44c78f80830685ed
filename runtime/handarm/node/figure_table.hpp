// The figure-shaped table of a run (figure.csv): one row per tick with what the memo's figures plot,
// units in the header - time, the goal x_d(t) and the task value x(q) at the measured q (Fig. 6; for
// the whole hand the object pose and the fingertip distances), the position error |x_d - x|, every
// joint (Figs. 7, 8, 11-13), α1..α3 of the schedule and, with a force loop, the
// desired and the measured force at the sensor (Figs. 9, 10). A row is written once its tick's state,
// set-point and gains (and force) have all come, in tick order; a tick that can no longer complete
// (a lost message) is skipped and counted.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include <Eigen/Core>

#include "handarm/config/scenario.hpp"
#include "handarm/force_t.hpp"
#include "handarm/gains_t.hpp"
#include "handarm/ik/task.hpp"
#include "handarm/ik/task_stack.hpp"
#include "handarm/io/csv.hpp"
#include "handarm/joint_state_t.hpp"
#include "handarm/model/kinematics.hpp"
#include "handarm/setpoint_t.hpp"

namespace handarm::node {

class FigureTable {
 public:
  // Writes the header at once.
  FigureTable(const config::Scenario& scenario, std::string run_id, std::unique_ptr<io::LineSink> sink);

  // Messages of other runs, of another size or too far from the rows being gathered are ignored.
  void onState(const handarm::joint_state_t& state);
  void onSetpoint(const handarm::setpoint_t& setpoint);
  void onGains(const handarm::gains_t& gains);
  void onForce(const handarm::force_t& force);

  // The run is at tick `reached` (an observer that lost messages caught up): the rows too old to be
  // gathered beside it are given up (skipped).
  void moveOn(int64_t reached);

  int64_t rowsWritten() const { return next_tick_ - skipped_; }
  int64_t skippedTicks() const { return skipped_; }

 private:
  // Ticks gathered at once: the supervisor's set-points run two ticks ahead of the state.
  static constexpr int kSlots = 8;
  struct Slot {
    int64_t tick = -1;
    bool state = false, setpoint = false, gains = false, force = false;
    Eigen::VectorXd q, x_d, f_d, f;
    Eigen::Vector3d alpha = Eigen::Vector3d::Zero();
  };

  Slot* slotFor(const std::string& run_id, int64_t tick);
  void writeReadyRows();
  void writeRow(const Slot& slot);
  void addStackErrors(const Eigen::VectorXd& q);

  std::shared_ptr<const model::Model> model_;
  std::string run_id_;
  std::unique_ptr<io::LineSink> sink_;
  double period_;
  std::unique_ptr<ik::Task> task_;
  int task_dimension_;
  int force_sensor_;  // index in force_t.sensors, -1 without a force loop
  std::string force_sensor_name_;
  std::array<Slot, kSlots> slots_;
  int64_t next_tick_ = 0;
  int64_t skipped_ = 0;
  model::Data data_;
  ik::Target value_;
  Eigen::VectorXd x_;  // x(q) packed as x_d
  std::vector<ik::StackedTask> stack_;
  std::vector<config::StackTaskConfig::Kind> stack_kinds_;
  std::vector<ik::Target> stack_goals_;
  bool stack_goals_taken_ = false;
  Eigen::VectorXd stack_error_;
  Eigen::MatrixXd stack_jacobian_;
  io::CsvLine line_;
};

}  // namespace handarm::node
