// handarm-finger-figures: the computation-time figures of the finger paper (Bensalah et al., §V,
// Figs. 4-6) on the Shadow index finger of Table I. The solve of Figs. 2-3 (q = (−3, 0, 0, 0) to the
// fingertip at q = (−0.38467, 0, 0, 0), 181.5291 mm away), timed for MSDLS and the switched method:
//   finger_fig4_5.csv  against Δx_max at ε = 0.08 mm (Fig. 4: both times; Fig. 5: ρ)
//   finger_fig6.csv    against ε at Δx_max = 0.1 mm
// with ρ = (t_MSDLS − t_switched) / t_MSDLS · 100 (§V). A time is the median of repeated solves,
// the two methods interleaved so that load on the machine falls on both alike.
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "handarm/config/robot_config.hpp"
#include "handarm/ik/msdls.hpp"
#include "handarm/ik/switched.hpp"
#include "handarm/io/csv.hpp"

namespace handarm::apps {
namespace {

constexpr int kExitBadInput = 2;

struct Setup {
  std::string robot_path;
  std::string frame = "fftip";
  std::string out_dir = "out/figures";
  int repeats = 31;
  double switch_distance = ik::SwitchedOptions{}.switch_distance;
};

struct Point {
  double t_msdls_us = 0, t_switched_us = 0;
  int iterations_msdls = 0, iterations_switched = 0, near_iterations_switched = 0;
  bool converged = true;
};

double median(std::vector<double> values) {
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

class FingerTimer {
 public:
  FingerTimer(const model::Model& model, const Setup& setup)
      : model_(model), setup_(setup), task_(model, setup.frame), seed_(4), goal_q_(4) {
    seed_ << -3, 0, 0, 0;        // §V: the initial configuration of Figs. 2-3
    goal_q_ << -0.38467, 0, 0, 0;  // issue 6: the end of the singular arc, 181.5291 mm from the seed
    model::Data data(model);
    model::forwardKinematics(model, data, goal_q_);
    target_.pose.translation() = data.oMf[model.frameIndex(setup.frame)].translation();
  }

  // Both methods with the increment Δx_max (the Δx_allowable of eq. 7) and the convergence threshold ε.
  Point measure(double dx_max, double epsilon) {
    ik::MsdlsOptions msdls_options;
    msdls_options.dx_allowable = dx_max;
    ik::SwitchedOptions switched_options;
    switched_options.near.dx_allowable = dx_max;
    switched_options.switch_distance = setup_.switch_distance;
    ik::Msdls msdls(model_, 3, msdls_options);
    ik::Switched switched(model_, 3, switched_options);
    ik::SolveOptions options;
    options.position_tolerance = epsilon;
    options.max_iterations = 1000000;
    options.respect_position_limits = false;  // q1 = −3 lies outside the knuckle's limits, as in the paper

    Point point;
    std::vector<double> t_msdls, t_switched;
    for (int k = 0; k < setup_.repeats; ++k) {
      const ik::SolveResult a = solve(msdls, options), b = solve(switched, options);
      t_msdls.push_back(a.time_us);
      t_switched.push_back(b.time_us);
      point.iterations_msdls = a.iterations;
      point.iterations_switched = b.iterations;
      point.converged = point.converged && a.status == ik::Status::kConverged && b.status == ik::Status::kConverged;
    }
    point.t_msdls_us = median(t_msdls);
    point.t_switched_us = median(t_switched);
    // Untimed: how many of the switched method's iterations JT-MSDLS took (the observer costs time).
    const std::function<void(int, const Eigen::VectorXd&, const Eigen::VectorXd&)> count =
        [&](int, const Eigen::VectorXd&, const Eigen::VectorXd&) { point.near_iterations_switched += switched.nearPhase(); };
    options.observer = &count;
    solve(switched, options);
    return point;
  }

 private:
  ik::SolveResult solve(ik::Solver& solver, const ik::SolveOptions& options) {
    Eigen::VectorXd q = seed_;
    return solver.solve(task_, target_, q, options);
  }

  const model::Model& model_;
  const Setup& setup_;
  ik::PositionTask task_;
  ik::Target target_;
  Eigen::VectorXd seed_, goal_q_;
};

// One figure's CSV: the swept quantity (mm, as the paper's axes), both times, ρ in percent, and the
// iteration counts behind the times.
void writeFigure(const std::string& path, const std::string& sweep_column, const std::vector<double>& sweep_mm,
                 const std::function<Point(double)>& measure) {
  io::FileLineSink file(path);
  io::CsvLine line;
  for (const char* column : {sweep_column.c_str(), "t_msdls_us", "t_switched_us", "rho_pct", "iterations_msdls",
                             "iterations_switched", "near_iterations_switched", "converged"}) {
    line.addText(column);
  }
  file.writeLine(line.finish());
  for (const double value : sweep_mm) {
    const Point p = measure(value * 1e-3);
    line.clear();
    line.addNumber(value);
    line.addNumber(p.t_msdls_us);
    line.addNumber(p.t_switched_us);
    line.addNumber((p.t_msdls_us - p.t_switched_us) / p.t_msdls_us * 100);  // §V: ρ
    line.addInteger(p.iterations_msdls);
    line.addInteger(p.iterations_switched);
    line.addInteger(p.near_iterations_switched);
    line.addInteger(p.converged);
    file.writeLine(line.finish());
    std::cerr << path << ": " << sweep_column << " = " << value << ": MSDLS " << p.t_msdls_us << " us, switched "
              << p.t_switched_us << " us\n";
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
      ->check(CLI::PositiveNumber);
  app.add_option("--switch-distance", setup.switch_distance,
                 "Switched: JT-MSDLS within this distance of the goal (m); the paper gives none")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    const model::Model model = config::loadRobotOrUrdf(setup.robot_path);
    FingerTimer timer(model, setup);
    std::filesystem::create_directories(setup.out_dir);
    // Fig. 4's axis runs past the paper's crossover at ≈ 15 mm.
    writeFigure(setup.out_dir + "/finger_fig4_5.csv", "dx_max_mm",
                {0.1, 0.2, 0.5, 1, 2, 3, 4, 5, 6, 8, 10, 12, 14, 15, 16, 18, 20, 25, 30, 40, 50},
                [&](double dx_max) { return timer.measure(dx_max, 0.08e-3); });
    writeFigure(setup.out_dir + "/finger_fig6.csv", "epsilon_mm",
                {0.001, 0.002, 0.005, 0.01, 0.02, 0.04, 0.06, 0.08, 0.1, 0.15, 0.2, 0.3, 0.5, 1},
                [&](double epsilon) { return timer.measure(0.1e-3, epsilon); });
  } catch (const std::exception& e) {
    std::cerr << "handarm-finger-figures: " << e.what() << '\n';
    return kExitBadInput;
  }
  return 0;
}

}  // namespace
}  // namespace handarm::apps

int main(int argc, char** argv) { return handarm::apps::run(argc, argv); }
