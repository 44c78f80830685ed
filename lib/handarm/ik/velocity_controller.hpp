// The velocity-level controller, as KDL separates velocity solvers from position solvers: q, the task's
// goal x_d and feed-forward ẋ_d at time t -> q̇ and a status. The memo's hand-arm scheme (Fig. 3,
// HandArmController) implements it, and SolverController makes one of any one-step Solver. A step
// allocates nothing.
#pragma once

#include <memory>
#include <string>

#include <Eigen/Core>

#include "handarm/ik/hand_arm.hpp"
#include "handarm/ik/solver.hpp"
#include "handarm/ik/task.hpp"

namespace handarm::ik {

// What the last step did.
struct ControlStatus {
  const char* name = "step";  // the hand-arm scheme's phase (phaseName); "step" for a solver
  HandArmGains gains;         // α1, α2, α3 of Fig. 3; all 0 for a solver
};

class VelocityController {
 public:
  virtual ~VelocityController() = default;

  // q̇ at time t for the configuration q and the goal (the target's pose, distances and velocity).
  virtual void step(double time, const Eigen::Ref<const Eigen::VectorXd>& q, const Target& target,
                    Eigen::Ref<Eigen::VectorXd> qdot) = 0;
  virtual ControlStatus status() const = 0;
  // The scheme in words, as the gains table's behaviour column names it.
  virtual std::string behaviour() const = 0;
  virtual double period() const = 0;  // T (s) the q̇ is meant to be integrated over
  virtual const Task& task() const = 0;
  virtual const model::Model& model() const = 0;
  // The force the sensor measured in this period, before step() (a force task; the hand-arm scheme may
  // wait for contact before restoring the hand). Ignored by default.
  virtual void measureForce(const Eigen::Vector3d& /*force*/) {}
  // Back to the start of a task.
  virtual void reset() = 0;
};

// One step of a Solver per period: q̇ = Δq / T, where Δq is the solver's increment at q.
class SolverController : public VelocityController {
 public:
  // `name` is the solver's name in the configuration (behaviour() says "solver <name>"). Throws
  // std::invalid_argument for a period that is not positive.
  SolverController(std::unique_ptr<Solver> solver, const Task& task, double period, std::string name);

  void step(double time, const Eigen::Ref<const Eigen::VectorXd>& q, const Target& target,
            Eigen::Ref<Eigen::VectorXd> qdot) override;
  ControlStatus status() const override { return {}; }
  std::string behaviour() const override { return "solver " + name_; }
  double period() const override { return period_; }
  const Task& task() const override { return task_; }
  const model::Model& model() const override { return solver_->model(); }
  void reset() override {}

 private:
  std::unique_ptr<Solver> solver_;
  const Task& task_;
  double period_;
  std::string name_;
  Eigen::VectorXd q_, step_;
};

}  // namespace handarm::ik
