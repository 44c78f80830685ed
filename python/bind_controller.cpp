// handarm.HandArmController: the velocity-level controller the IK node runs (node::makeTask, node::makeController
// on the scenario of a run config), one step at a time from Python. step(t, q) is what the IK node does at
// tick k (t = t_k): q̇ at q towards the supervisor's x_d(t + T), the goal packed into a set-point and unpacked
// as it travels between them, so that the same q gives the same q̇ bit for bit.
#include <cmath>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "handarm/config/scenario.hpp"
#include "handarm/node/scenario_task.hpp"
#include "handarm/node/supervisor_node.hpp"

namespace py = pybind11;

namespace handarm::python {
namespace {

// What one step did: the phase of the memo's schedule ("hand" or "arm"; "step" for a solver) and α1, α2, α3.
struct StepStatus {
  std::string phase;
  double alpha1 = 0, alpha2 = 0, alpha3 = 0;
};

class ScenarioController {
 public:
  explicit ScenarioController(config::Scenario scenario)
      : scenario_(std::move(scenario)),
        model_(scenario_.model),
        task_(node::makeTask(scenario_.task, scenario_.controller.arm_group, *model_)),
        controller_(node::makeController(scenario_.controller, *model_, *task_)),
        supervisor_(node::supervisorPart(scenario_)),
        qdot_(Eigen::VectorXd::Zero(model_->nq())) {}

  std::tuple<Eigen::VectorXd, StepStatus> step(double time, const Eigen::Ref<const Eigen::VectorXd>& q) {
    if (!std::isfinite(time)) throw py::value_error("t: not finite (NaN or inf)");
    model_->checkConfiguration(q, "q");
    goalAt(nextTickTime(time), goal_);
    controller_->step(time, q, goal_, qdot_);
    const ik::ControlStatus status = controller_->status();
    return {qdot_, {status.name, status.gains.alpha1, status.gains.alpha2, status.gains.alpha3}};
  }

  // t + T; at a tick's time t = k T, (k + 1) T as the IK node computes it (which can differ from k T + T in the
  // last bit).
  double nextTickTime(double time) const {
    const double tick = std::round(time / period());
    return std::abs(tick * period() - time) <= 1e-9 * period() ? (tick + 1) * period() : time + period();
  }

  // x_d(t) as the IK node receives it: sampled by the supervisor, through a set-point.
  void goalAt(double time, ik::Target& goal) const {
    supervisor_.trajectory.sample(time - supervisor_.trajectory_start, sampled_);
    node::packGoal(sampled_, task_->dimension(), setpoint_);
    node::unpackGoal(setpoint_, goal);
  }

  const config::Scenario& scenario() const { return scenario_; }
  const ik::VelocityController& controller() const { return *controller_; }
  ik::VelocityController& controller() { return *controller_; }
  double period() const { return controller_->period(); }
  int taskDimension() const { return task_->dimension(); }

 private:
  config::Scenario scenario_;
  std::shared_ptr<const model::Model> model_;
  std::unique_ptr<ik::Task> task_;
  std::unique_ptr<ik::VelocityController> controller_;  // on *task_
  node::SupervisorPart supervisor_;
  mutable ik::Target sampled_;
  mutable handarm::setpoint_t setpoint_;
  ik::Target goal_;
  Eigen::VectorXd qdot_;
};

std::unique_ptr<ScenarioController> fromConfig(const std::string& config, const py::object& overrides) {
  return std::make_unique<ScenarioController>(
      config::loadScenario(pathOf(config, "config"), "", overridesOf(overrides)));
}

}  // namespace

void bindController(py::module_& module) {
  py::class_<StepStatus>(module, "ControlStatus", "What one controller step did.")
      .def_readonly("phase", &StepStatus::phase,
                    "The hand-arm schedule's phase after the step: 'hand' or 'arm' ('step' for a solver scheme).")
      .def_readonly("alpha1", &StepStatus::alpha1, "α1 of Fig. 3: the weight of q̇_N1 (finger only).")
      .def_readonly("alpha2", &StepStatus::alpha2, "α2: the weight of q̇_N2 (arm only).")
      .def_readonly("alpha3", &StepStatus::alpha3, "α3: the weight of q̇_N3 (restoring the finger).")
      .def_property_readonly(
          "alphas", [](const StepStatus& s) { return std::make_tuple(s.alpha1, s.alpha2, s.alpha3); }, "(α1, α2, α3).")
      .def("__repr__", [](const StepStatus& s) {
        return "ControlStatus(phase='" + s.phase + "', alphas=(" + floatRepr(s.alpha1) + ", " + floatRepr(s.alpha2) +
               ", " + floatRepr(s.alpha3) + "))";
      });

  py::class_<ScenarioController>(
      module, "HandArmController",
      "The velocity-level controller of a run config (the memo's hand-arm scheme of Fig. 3, or one solver step per\n"
      "period), the one its IK node runs, with the config's goal x_d(t). Without the force loop of Fig. 4.\n"
      "Integrating q += period * qdot (clamped into the limits) from initial_q at t = 0, period, ... gives the\n"
      "run's commanded q (its command table).")
      .def(py::init(&fromConfig), py::arg("config"), py::arg("overrides") = py::none(), "As from_config.")
      .def_static("from_config", &fromConfig, py::arg("config"), py::arg("overrides") = py::none(),
                  "The controller of a run config (YAML), loaded and checked as for a run (ConfigError otherwise).\n"
                  "overrides: {'key.path': value} or ['key.path=value', ...], as handarm-run --set.")
      .def("step", &ScenarioController::step, py::arg("t"), py::arg("q"),
           "(qdot, status) at time t (s) for the configuration q: q̇ towards x_d(t + period), as the IK node at tick\n"
           "t / period. Raises ModelError for a q of the wrong size or not finite.")
      .def(
          "goal",
          [](const ScenarioController& c, double t) {
            ik::Target goal;
            c.goalAt(t, goal);
            return Eigen::Matrix4d(goal.pose.matrix());
          },
          py::arg("t"), "x_d(t) as a 4 x 4 pose (a position task's orientation is the identity).")
      .def(
          "reset", [](ScenarioController& c) { c.controller().reset(); },
          "Back to the start of the task (the schedule's first phase; q_Fd taken again at the next step).")
      .def_property_readonly("period", &ScenarioController::period, "T (s): the step qdot is meant for.")
      .def_property_readonly(
          "behaviour", [](const ScenarioController& c) { return c.controller().behaviour(); },
          "The scheme in words, as the gains table's behaviour column: 'hand_first_then_arm', 'solver dls', ...")
      .def_property_readonly("task_dimension", &ScenarioController::taskDimension,
                             "3 (position), 6 (pose) or 9 (whole hand).")
      .def_property_readonly(
          "nq", [](const ScenarioController& c) { return c.scenario().model->nq(); }, "The number of joints.")
      .def_property_readonly(
          "joint_names",
          [](const ScenarioController& c) {
            std::vector<std::string> names;
            for (int j = 0; j < c.scenario().model->nq(); ++j) names.push_back(c.scenario().model->jointName(j));
            return names;
          },
          "The joints in q's order.")
      .def_property_readonly(
          "initial_q", [](const ScenarioController& c) { return c.scenario().plant.initial_q; },
          "plant.initial_q: the run's start.")
      .def_property_readonly(
          "duration", [](const ScenarioController& c) { return c.scenario().run.duration; }, "run.duration (s).");
}

}  // namespace handarm::python
