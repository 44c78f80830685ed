#include "handarm/ik/velocity_controller.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace handarm::ik {

SolverController::SolverController(std::unique_ptr<Solver> solver, const Task& task, double period, std::string name)
    : solver_(std::move(solver)),
      task_(task),
      period_(period),
      name_(std::move(name)),
      q_(solver_->model().nq()),
      step_(solver_->model().nq()) {
  if (!(period > 0) || !std::isfinite(period)) {
    std::ostringstream message;
    message << "solver controller: period = " << period << " must be positive";
    throw std::invalid_argument(message.str());
  }
}

void SolverController::step(double /*time*/, const Eigen::Ref<const Eigen::VectorXd>& q, const Target& target,
                            Eigen::Ref<Eigen::VectorXd> qdot) {
  q_ = q;
  solver_->step(task_, target, q_, step_);
  qdot = step_ / period_;
}

}  // namespace handarm::ik
