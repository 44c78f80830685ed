// One control step of the memo's modified Jacobian-transpose scheme (Fig. 3), a VelocityController:
// forward kinematics, the task's error and Jacobian, q̇_A = λ_n J_Sᵀ K_E e (eqs. 10, 11), the three null-space terms
// (eqs. 15, 18, 19), the gains (eqs. 20-22 or a fixed behaviour) and their combination q̇_S. Everything is allocated at
// construction; a step allocates nothing (tests/test_hand_arm.cpp counts).
#pragma once

#include "handarm/ik/gain_schedule.hpp"
#include "handarm/ik/hand_arm.hpp"
#include "handarm/ik/jacobian_transpose.hpp"
#include "handarm/ik/task.hpp"
#include "handarm/ik/velocity_controller.hpp"
#include "handarm/ik/weighted_task.hpp"

namespace handarm::ik {

struct HandArmControllerOptions {
  double period = 0.005;                        // T (s); also the T of eq. 11 (overrides jacobian_transpose.period)
  JacobianTransposeOptions jacobian_transpose;  // K_E comes from the task's weights
  HandArmOptions redundancy;                    // an empty hand_reference means: q_Fd = the hand's q at the first step
  GainScheduleOptions schedule;
};

class HandArmController : public VelocityController {
 public:
  HandArmController(const model::Model& model, const Task& task, const JointPartition& partition,
                    HandArmControllerOptions options = {});

  // q̇_S at time t for the configuration q and the goal. Throws std::invalid_argument on a bad q.
  void step(double time, const Eigen::Ref<const Eigen::VectorXd>& q, const Target& target,
            Eigen::Ref<Eigen::VectorXd> qdot) override;
  // The schedule's phase and gains.
  ControlStatus status() const override;
  std::string behaviour() const override { return behaviourName(schedule_.options().behaviour); }
  void measureForce(const Eigen::Vector3d& force) override { schedule_.measureForce(force.norm()); }

  const Eigen::VectorXd& error() const { return weighted_.error(); }            // e = x_d − x(q) of the last step
  const Eigen::MatrixXd& taskJacobian() const { return weighted_.jacobian(); }  // J_S of the last step
  double velocityScale() const { return velocity_scale_; }                      // of the last step (1: no limit hit)
  bool phaseSwitched() const { return phase_switched_; }  // in the last step (see schedule().lastSwitch())
  const HandArmRedundancy& redundancy() const { return redundancy_; }
  HandArmRedundancy& redundancy() { return redundancy_; }
  const GainSchedule& schedule() const { return schedule_; }
  const Task& task() const override { return task_; }
  const model::Model& model() const override { return model_; }
  double period() const override { return period_; }
  // Back to the start of a task: hand phase, q_Fd taken again at the next step unless it was given.
  void reset() override;

 private:
  const model::Model& model_;
  const Task& task_;
  double period_;
  bool hand_reference_given_;
  bool hand_reference_set_ = false;
  model::Data data_;
  JacobianTranspose jacobian_transpose_;
  HandArmRedundancy redundancy_;
  GainSchedule schedule_;
  WeightedTask weighted_;
  Eigen::VectorXd q_, step_, hand_q_, hand_demand_;
  double velocity_scale_ = 1.0;
  bool phase_switched_ = false;
};

}  // namespace handarm::ik
