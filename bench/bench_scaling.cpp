// How cost grows with the number of joints: one control period (ik::ControlStep with the dls controller on
// the 6-D pose of the chain's tip: forward kinematics, error, Jacobian, step, integration) and one default
// IK solve of a random reachable pose from a random start, for the Puma (6 joints), the Puma + finger (9),
// the Puma + Salisbury hand (15) and synthetic 30- and 60-joint chains (tools/gen_robots.py --chain, made
// at build time). tools/scaling.py puts them in a table and a log-log plot.
#include <algorithm>
#include <filesystem>
#include <random>

#include <benchmark/benchmark.h>

#include "handarm/ik/control_step.hpp"
#include "handarm/ik/solver_factory.hpp"
#include "handarm/ik/velocity_controller.hpp"

namespace handarm::bench {
namespace {

struct Robot {
  std::string path, frame;
};

const std::vector<Robot>& robots() {
  static const std::vector<Robot> list = {
      {std::string(HANDARM_ROBOTS_DIR) + "/puma560.urdf", "flange"},
      {std::string(HANDARM_ROBOTS_DIR) + "/puma560_finger.urdf", "f1_tip"},
      {std::string(HANDARM_ROBOTS_DIR) + "/puma560_salisbury.urdf", "f1_tip"},
      {std::string(HANDARM_SCALING_CHAINS_DIR) + "/chain30.urdf", "tip"},
      {std::string(HANDARM_SCALING_CHAINS_DIR) + "/chain60.urdf", "tip"},
  };
  return list;
}

Eigen::VectorXd draw(const model::Model& model, std::mt19937& rng) {
  Eigen::VectorXd q(model.nq());
  for (int j = 0; j < model.nq(); ++j)
    q[j] = std::uniform_real_distribution<double>(model.lowerLimits()[j], model.upperLimits()[j])(rng);
  return q;
}

ik::Target poseAt(const model::Model& model, const std::string& frame, const Eigen::VectorXd& q) {
  model::Data data(model);
  model::forwardKinematics(model, data, q);
  ik::Target target;
  target.pose = data.oMf[model.frameIndex(frame)];
  return target;
}

void controlStep(benchmark::State& state, const Robot& robot) {
  const model::Model model = model::Model::fromUrdfFile(robot.path);
  ik::PoseTask task(model, robot.frame);
  ik::SolverController controller(ik::makeSolver("dls", model, 6), task, 0.001, "dls");
  ik::ControlStep step(controller);
  std::mt19937 rng(30);
  Eigen::VectorXd q = draw(model, rng);
  ik::Target target = poseAt(model, robot.frame, draw(model, rng));
  Eigen::VectorXd q_command = q;
  double time = 0.0;
  for (auto _ : state) {
    step.measure(q, target);
    step.command(time += 0.001, target, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), q_command);
    benchmark::DoNotOptimize(q_command.data());
  }
  state.counters["joints"] = model.nq();
}

// 200 random in-limit targets, each from a random start; wall time per solve.
void solve(benchmark::State& state, const Robot& robot) {
  const model::Model model = model::Model::fromUrdfFile(robot.path);
  ik::PoseTask task(model, robot.frame);
  auto solver = ik::makeSolver("dls", model, 6);
  std::mt19937 rng(31);
  std::vector<std::pair<ik::Target, Eigen::VectorXd>> problems;
  for (int i = 0; i < 200; ++i) {
    const ik::Target target = poseAt(model, robot.frame, draw(model, rng));
    problems.emplace_back(target, draw(model, rng));
  }
  for (auto _ : state) {
    std::vector<double> times;
    int solved = 0;
    for (const auto& [target, start] : problems) {
      Eigen::VectorXd q = start;
      const ik::SolveResult result = solver->solve(task, target, q);
      times.push_back(result.time_us);
      solved += result.status == ik::Status::kConverged && model.withinLimits(q);
    }
    std::sort(times.begin(), times.end());
    state.counters["solve_rate_pct"] = 100.0 * solved / static_cast<double>(times.size());
    state.counters["median_us"] = times[times.size() / 2];
    state.counters["p95_us"] = times[times.size() * 95 / 100];
  }
  state.counters["joints"] = model.nq();
}

void registerAll() {
  for (const Robot& robot : robots()) {
    const std::string name = std::filesystem::path(robot.path).stem().string();
    benchmark::RegisterBenchmark(("scaling/control_step/" + name).c_str(), controlStep, robot);
    benchmark::RegisterBenchmark(("scaling/solve/" + name).c_str(), solve, robot)
        ->Iterations(1)
        ->Unit(benchmark::kMillisecond);
  }
}

}  // namespace
}  // namespace handarm::bench

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  handarm::bench::registerAll();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
