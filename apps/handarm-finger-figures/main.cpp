// handarm-finger-figures: the computation-time figures of the finger paper (Bensalah et al., §V,
// Figs. 4-6) on the Shadow index finger of Table I. The solve of Figs. 2-3 from q = (−3, 0, 0, 0),
// timed for MSDLS and the switched method:
//   finger_fig4_5.csv  against Δx_max at ε = 0.08 mm (Fig. 4: both times; Fig. 5: ρ)
//   finger_fig6.csv    against ε at Δx_max = 0.1 mm
// (with --suffix S: finger_fig4_5S.csv, finger_fig6S.csv), for one Δq_max and reading of eq. 7.
// with ρ = (t_MSDLS − t_switched) / t_MSDLS · 100 (§V). A time is the CPU time of the solving thread, so that
// the time slices other processes take on a loaded machine do not count. The paper does not print its goal; two goals
// 181.5291 mm from the start are timed: the end of the singular arc (columns without a goal name) and a
// point the bent finger reaches (columns with "_inside"). A time is the median of repeated solves, the
// methods, goals and points interleaved so that load on the machine falls on all alike.
#include <algorithm>
#include <ctime>
#include <filesystem>
#include <functional>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "handarm/config/robot_config.hpp"
#include "handarm/ik/msdls.hpp"
#include "handarm/ik/switched.hpp"
#include "handarm/io/csv.hpp"
#include "handarm/launch/exit_codes.hpp"
#include "handarm/runtime/command_line.hpp"

namespace handarm::apps {
namespace {

struct Setup {
  std::string robot_path;
  std::string frame = "fftip";
  std::string out_dir = "out/figures";
  int repeats = 31;
  double switch_distance = ik::SwitchedOptions{}.switch_distance;
  double max_joint_step = ik::MsdlsOptions{}.max_joint_step;  // Δq_max of eq. 7 (rad)
  ik::IncrementEvaluation increment_evaluation = ik::MsdlsOptions{}.increment_evaluation;
  std::string suffix;  // of the CSV files' names
};

double median(std::vector<double> values) {
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

// One point of a sweep: both methods towards a goal with the increment Δx_max (the Δx_allowable of
// eq. 7) and the convergence threshold ε, and the times of their solves so far.
struct Case {
  Case(const model::Model& model, const Setup& setup, const Eigen::Vector3d& goal, double dx_max, double epsilon)
      : msdls(model, 3, msdlsOptions(setup, dx_max)), switched(model, 3, switchedOptions(setup, dx_max)) {
    target.pose.translation() = goal;
    options.position_tolerance = epsilon;
    options.max_iterations = 1000000;
    options.respect_position_limits = false;  // q1 = −3 lies outside the knuckle's limits, as in the paper
    // One descent, as the paper times it: no restarts, no time budget, no stall detection.
    options.restarts = 0;
    options.time_budget_us = std::numeric_limits<double>::infinity();
    options.stall_iterations = 0;
  }
  static ik::MsdlsOptions msdlsOptions(const Setup& setup, double dx_max) {
    ik::MsdlsOptions options;
    options.dx_allowable = dx_max;
    options.max_joint_step = setup.max_joint_step;
    options.increment_evaluation = setup.increment_evaluation;
    return options;
  }
  static ik::SwitchedOptions switchedOptions(const Setup& setup, double dx_max) {
    ik::SwitchedOptions options;
    options.near.dx_allowable = dx_max;
    options.near.max_joint_step = setup.max_joint_step;
    options.near.increment_evaluation = setup.increment_evaluation;
    options.switch_distance = setup.switch_distance;
    return options;
  }

  ik::Msdls msdls;
  ik::Switched switched;
  ik::Target target;
  ik::SolveOptions options;
  std::vector<double> t_msdls_us, t_switched_us;
  int iterations_msdls = 0, iterations_switched = 0, near_iterations_switched = 0;
  bool converged = true;
};

// The solve of Figs. 2-3 for every case of every figure, in rounds: one solve per method and case in
// each round, so that a burst of load on the machine falls on all points alike, not on one.
class FingerTimer {
 public:
  FingerTimer(const model::Model& model, const Setup& setup) : task_(model, setup.frame), seed_(4) {
    seed_ << -3, 0, 0, 0;  // §V: the initial configuration of Figs. 2-3
  }

  void measure(const std::vector<Case*>& cases, int repeats) {
    for (int round = 0; round < repeats; ++round) {
      for (Case* c : cases) {
        const auto [a, a_us] = timedSolve(c->msdls, *c);
        const auto [b, b_us] = timedSolve(c->switched, *c);
        c->t_msdls_us.push_back(a_us);
        c->t_switched_us.push_back(b_us);
        c->iterations_msdls = a.iterations;
        c->iterations_switched = b.iterations;
        c->converged = c->converged && a.status == ik::Status::kConverged && b.status == ik::Status::kConverged;
      }
    }
    // Untimed: how many of the switched method's iterations JT-MSDLS took (the observer costs time).
    for (Case* c : cases) {
      const std::function<void(int, const Eigen::VectorXd&, const Eigen::VectorXd&)> count =
          [&](int, const Eigen::VectorXd&, const Eigen::VectorXd&) {
            c->near_iterations_switched += c->switched.nearPhase();
          };
      ik::SolveOptions options = c->options;
      options.observer = &count;
      solve(c->switched, *c, options);
    }
  }

 private:
  // The solve and the CPU time (µs) the thread spent in it.
  std::pair<ik::SolveResult, double> timedSolve(ik::Solver& solver, const Case& c) {
    const double start = threadCpuMicroseconds();
    const ik::SolveResult result = solve(solver, c, c.options);
    return {result, threadCpuMicroseconds() - start};
  }
  static double threadCpuMicroseconds() {
    timespec now{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
    return now.tv_sec * 1e6 + now.tv_nsec * 1e-3;
  }
  ik::SolveResult solve(ik::Solver& solver, const Case& c, const ik::SolveOptions& options) {
    Eigen::VectorXd q = seed_;
    return solver.solve(task_, c.target, q, options);
  }

  ik::PositionTask task_;
  Eigen::VectorXd seed_;
};

// A goal of the solve and the suffix of its columns.
struct Goal {
  std::string suffix;
  Eigen::Vector3d position;
};

struct Figure {
  std::string path;
  std::string sweep_column;  // the swept quantity in mm, as the paper's axes
  std::vector<double> sweep_mm;
  std::vector<std::vector<std::unique_ptr<Case>>> cases;  // [point][goal]
};

// One figure's CSV: the swept quantity and per goal both median times, ρ in percent, and the iteration
// counts behind them.
void writeFigure(const Figure& figure, const std::vector<Goal>& goals) {
  io::FileLineSink file(figure.path);
  io::CsvLine line;
  line.addText(figure.sweep_column);
  for (const Goal& goal : goals) {
    for (const char* column : {"t_msdls%_us", "t_switched%_us", "rho%_pct", "iterations_msdls%", "iterations_switched%",
                               "near_iterations_switched%", "converged%"}) {
      std::string name = column;
      line.addText(name.replace(name.find('%'), 1, goal.suffix));
    }
  }
  file.writeLine(line.finish());
  for (size_t k = 0; k < figure.sweep_mm.size(); ++k) {
    line.clear();
    line.addNumber(figure.sweep_mm[k]);
    for (const auto& c : figure.cases[k]) {
      const double t_msdls = median(c->t_msdls_us), t_switched = median(c->t_switched_us);
      line.addNumber(t_msdls);
      line.addNumber(t_switched);
      line.addNumber((t_msdls - t_switched) / t_msdls * 100);  // §V: ρ
      line.addInteger(c->iterations_msdls);
      line.addInteger(c->iterations_switched);
      line.addInteger(c->near_iterations_switched);
      line.addInteger(c->converged);
    }
    file.writeLine(line.finish());
  }
}

int run(int argc, char** argv) {
  CLI::App app{"handarm-finger-figures: the finger paper's computation-time figures (Figs. 4-6) as CSV files"};
  Setup setup;
  app.add_option("--urdf", setup.robot_path, "The Shadow index finger (configs/robots/shadow_index.urdf)")->required();
  app.add_option("--frame", setup.frame, "Fingertip frame")->capture_default_str();
  app.add_option("--out", setup.out_dir, "Directory for finger_fig4_5.csv and finger_fig6.csv")->capture_default_str();
  app.add_option("--repeats", setup.repeats, "Solves per method and point; the time is their median")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  app.add_option("--switch-distance", setup.switch_distance,
                 "Switched: JT-MSDLS within this distance of the goal (m); the paper gives none")
      ->capture_default_str()
      ->check(CLI::Range(1e-9, 1.0));
  app.add_option("--max-joint-step", setup.max_joint_step, "Dq_max of eq. 7 (rad)")
      ->capture_default_str()
      ->check(CLI::Range(1e-9, 10.0));
  std::string evaluation = ik::incrementEvaluationName(setup.increment_evaluation);
  app.add_option("--increment-evaluation", evaluation,
                 "When eq. 7 is evaluated: every_iteration, or once per solve (Algorithm 1 lines 1-5)")
      ->capture_default_str()
      ->check(CLI::IsMember({"every_iteration", "once"}));
  app.add_option("--suffix", setup.suffix, "Appended to the CSV files' names (finger_fig4_5SUFFIX.csv, ...)");
  if (const std::optional<int> code = runtime::parseCommandLine(app, argc, argv, "handarm-finger-figures"))
    return *code;
  try {
    setup.increment_evaluation = ik::parseIncrementEvaluation(evaluation, "--increment-evaluation");
    const model::Model model = config::loadRobotOrUrdf(setup.robot_path);
    std::filesystem::create_directories(setup.out_dir);
    model::Data data(model);
    model::forwardKinematics(model, data, Eigen::Vector4d(-0.38467, 0, 0, 0));
    const std::vector<Goal> goals = {
        // Issue 6: the end of the singular arc on which only q1 changes (Fig. 3).
        {"", data.oMf[model.frameIndex(setup.frame)].translation()},
        // As far from the start, 90 mm from the knuckle: the finger must bend, MSDLS leaves the arc.
        {"_inside", Eigen::Vector3d(0.0802491, 0.0407441, 0)}};
    // Fig. 4's axis runs past the paper's crossover at ≈ 15 mm; Fig. 6 brackets its ε ≈ 0.08 mm.
    Figure fig4_5{setup.out_dir + "/finger_fig4_5" + setup.suffix + ".csv",
                  "dx_max_mm",
                  {0.1, 0.2, 0.5, 1, 2, 3, 4, 5, 6, 8, 10, 12, 14, 15, 16, 18, 20, 25, 30, 40, 50},
                  {}};
    Figure fig6{setup.out_dir + "/finger_fig6" + setup.suffix + ".csv",
                "epsilon_mm",
                {0.001, 0.002, 0.005, 0.01, 0.02, 0.04, 0.06, 0.08, 0.1, 0.15, 0.2, 0.3, 0.5, 1},
                {}};
    std::vector<Case*> cases;
    const auto addCases = [&](Figure& figure, double dx_max, double epsilon) {
      figure.cases.emplace_back();
      for (const Goal& goal : goals) {
        figure.cases.back().push_back(std::make_unique<Case>(model, setup, goal.position, dx_max, epsilon));
        cases.push_back(figure.cases.back().back().get());
      }
    };
    for (const double dx_max : fig4_5.sweep_mm) addCases(fig4_5, dx_max * 1e-3, 0.08e-3);
    for (const double epsilon : fig6.sweep_mm) addCases(fig6, 0.1e-3, epsilon * 1e-3);
    FingerTimer(model, setup).measure(cases, setup.repeats);
    writeFigure(fig4_5, goals);
    writeFigure(fig6, goals);
  } catch (const std::exception& e) {
    std::cerr << "handarm-finger-figures: " << e.what() << '\n';
    return kExitBadInput;
  }
  return 0;
}

}  // namespace
}  // namespace handarm::apps

int main(int argc, char** argv) { return handarm::apps::run(argc, argv); }
