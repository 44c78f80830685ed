// IK on the Puma's 6-D problem (2000 random in-limit targets, fixed seed, three starts: q = 0, the
// nominal pose qn, random) for every solver of ours with its default settings and for KDL's LMA and NR_JL;
// the finger paper's 4-DOF position problem from q = 0 with the paper's settings, and 2000 random fingertip
// positions from q = 0 with the default settings; memo §7's matrix gain against eq. 11's scalar gain, one descent
// each; and the time to give up on an unreachable target. Each benchmark
// runs its whole sweep once and reports the solve rate within the joint limits, the median and p95 µs.
#include <algorithm>
#include <chrono>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/chainiksolverpos_nr_jl.hpp>
#include <kdl/chainiksolvervel_pinv.hpp>

#include "handarm/ik/solver_factory.hpp"
#include "kdl_reference.hpp"

namespace handarm::bench {
namespace {

constexpr int kTargets = 2000;
constexpr double kTolerance = 1e-5;  // m and rad, as the acceptance test

model::Model puma() { return model::Model::fromUrdfFile(std::string(HANDARM_ROBOTS_DIR) + "/puma560.urdf"); }

struct Problem {
  Eigen::Isometry3d goal;
  Eigen::VectorXd start;
};

constexpr int kNearStart = 3;  // the starts: 0 zero, 1 nominal, 2 random, 3 near an answer

// The same problems for every solver: targets from random in-limit configurations, then the start.
std::vector<Problem> pumaProblems(const model::Model& model, int start_kind) {
  std::mt19937 rng(2000);
  model::Data data(model);
  const auto draw = [&] {
    Eigen::VectorXd q(6);
    for (int j = 0; j < 6; ++j)
      q[j] = std::uniform_real_distribution<double>(model.lowerLimits()[j], model.upperLimits()[j])(rng);
    return q;
  };
  const Eigen::VectorXd nominal = (Eigen::VectorXd(6) << 0, M_PI / 4, M_PI, 0, M_PI / 4, 0)
                                      .finished()
                                      .cwiseMax(model.lowerLimits())
                                      .cwiseMin(model.upperLimits());
  std::vector<Problem> problems;
  for (int i = 0; i < kTargets; ++i) {
    const Eigen::VectorXd answer = draw();
    model::forwardKinematics(model, data, answer);
    const Eigen::Isometry3d goal = data.oMf[model.frameIndex("flange")];
    Eigen::VectorXd start = start_kind == 0 ? Eigen::VectorXd::Zero(6) : start_kind == 1 ? nominal : draw();
    if (start_kind == kNearStart) {  // a tracking loop's start: within 0.2 rad of an answer
      for (int j = 0; j < 6; ++j) start[j] = answer[j] + std::uniform_real_distribution<double>(-0.2, 0.2)(rng);
      start = start.cwiseMax(model.lowerLimits()).cwiseMin(model.upperLimits());
    }
    problems.push_back({goal, start});
  }
  return problems;
}

void report(benchmark::State& state, std::vector<double>& times, int solved) {
  std::sort(times.begin(), times.end());
  state.counters["solve_rate_pct"] = 100.0 * solved / static_cast<double>(times.size());
  state.counters["median_us"] = times[times.size() / 2];
  state.counters["p95_us"] = times[times.size() * 95 / 100];
  state.counters["max_us"] = times.back();
}

// Our solvers as a user calls them: solve(task, target, q) with no options (restarts within the default
// 20 ms wall-time budget, each solver's own iteration cap and stall detection, tolerance 1e-6).
void ours(benchmark::State& state, const std::string& solver_name, int start_kind) {
  const model::Model model = puma();
  const auto problems = pumaProblems(model, start_kind);
  ik::PoseTask task(model, "flange");
  auto solver = ik::makeSolver(solver_name, model, 6);
  for (auto _ : state) {
    std::vector<double> times;
    int solved = 0;
    for (const Problem& problem : problems) {
      ik::Target target;
      target.pose = problem.goal;
      Eigen::VectorXd q = problem.start;
      const ik::SolveResult result = solver->solve(task, target, q);
      times.push_back(result.time_us);
      solved += result.status == ik::Status::kConverged && model.withinLimits(q);
    }
    report(state, times, solved);
  }
}

// Memo §7's matrix gain against eq. 11's scalar λ_n on the same 6-D targets (metres and radians): one descent
// each from the start (no restart, no time budget, at most kMatrixGainIterations) to the default tolerance of
// 1e-6. Per gain: the share converged, and the median iterations and time on the targets that every gain
// converged on (the same targets for each), so that the ratios compare like with like.
constexpr int kMatrixGainIterations = 20000;

void matrixGain(benchmark::State& state, int start_kind) {
  const model::Model model = puma();
  const auto problems = pumaProblems(model, start_kind);
  ik::PoseTask task(model, "flange");
  const std::vector<int> gains = {0, 2, 3, 6};  // directions; 0: eq. 11's scalar λ_n (jt)
  std::vector<std::unique_ptr<ik::Solver>> solvers;
  for (const int directions : gains) {
    ik::SolverSettings settings;
    settings.jacobian_transpose.directions = std::max(directions, 1);
    solvers.push_back(ik::makeSolver(directions == 0 ? "jt" : "jt-matrix", model, 6, settings));
  }
  ik::SolveOptions options;
  options.restarts = 0;
  options.max_iterations = kMatrixGainIterations;
  options.time_budget_us = std::numeric_limits<double>::infinity();
  for (auto _ : state) {
    std::vector<std::vector<double>> times(gains.size()), iterations(gains.size());
    std::vector<int> converged(gains.size(), 0);
    std::vector<ik::SolveResult> results(gains.size());
    for (const Problem& problem : problems) {
      ik::Target target;
      target.pose = problem.goal;
      for (size_t g = 0; g < gains.size(); ++g) {
        Eigen::VectorXd q = problem.start;
        results[g] = solvers[g]->solve(task, target, q, options);
        converged[g] += results[g].status == ik::Status::kConverged;
      }
      if (!std::all_of(results.begin(), results.end(),
                       [](const ik::SolveResult& r) { return r.status == ik::Status::kConverged; })) {
        continue;
      }
      for (size_t g = 0; g < gains.size(); ++g) {
        times[g].push_back(results[g].time_us);
        iterations[g].push_back(results[g].iterations);
      }
    }
    const auto median = [](std::vector<double>& values) {
      std::sort(values.begin(), values.end());
      return values.empty() ? 0.0 : values[values.size() / 2];
    };
    state.counters["common_targets"] = static_cast<double>(times[0].size());
    for (size_t g = 0; g < gains.size(); ++g) {
      const std::string gain = gains[g] == 0 ? "scalar" : "matrix" + std::to_string(gains[g]);
      state.counters[gain + "_converged_pct"] = 100.0 * converged[g] / static_cast<double>(problems.size());
      state.counters[gain + "_median_iterations"] = median(iterations[g]);
      state.counters[gain + "_median_us"] = median(times[g]);
    }
  }
}

// KDL, one attempt from the start (it has no restarts), counted as solved only within the limits.
template <typename MakeSolver>
void kdl(benchmark::State& state, int start_kind, MakeSolver make_solver) {
  const model::Model model = puma();
  const auto problems = pumaProblems(model, start_kind);
  const KDL::Chain chain = toKdlChain(model, "flange");
  auto solver = make_solver(chain, model);
  model::Data data(model);
  const int flange = model.frameIndex("flange");
  for (auto _ : state) {
    std::vector<double> times;
    int solved = 0;
    KDL::JntArray start(6), result(6);
    for (const Problem& problem : problems) {
      start.data = problem.start;
      const auto begin = std::chrono::steady_clock::now();
      const int code = solver->CartToJnt(start, toKdl(problem.goal), result);
      times.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - begin).count());
      if (code < 0 || !model.withinLimits(result.data)) continue;
      model::forwardKinematics(model, data, result.data);
      const Eigen::Isometry3d& reached = data.oMf[flange];
      solved += (reached.translation() - problem.goal.translation()).norm() <= kTolerance &&
                ik::rotationVector(problem.goal.linear() * reached.linear().transpose()).norm() <= kTolerance;
    }
    report(state, times, solved);
  }
}

struct KdlLma {
  std::unique_ptr<KDL::ChainIkSolverPos_LMA> solver;
  int CartToJnt(const KDL::JntArray& q, const KDL::Frame& goal, KDL::JntArray& out) {
    return solver->CartToJnt(q, goal, out);
  }
};

void kdlLma(benchmark::State& state, int start_kind) {
  kdl(state, start_kind, [](const KDL::Chain& chain, const model::Model&) {
    return std::make_unique<KDL::ChainIkSolverPos_LMA>(chain, 1e-6, 500);
  });
}

struct KdlNrJl {
  KDL::ChainFkSolverPos_recursive fk;
  KDL::ChainIkSolverVel_pinv vel;
  KDL::ChainIkSolverPos_NR_JL pos;
  KdlNrJl(const KDL::Chain& chain, const KDL::JntArray& lower, const KDL::JntArray& upper)
      : fk(chain), vel(chain), pos(chain, lower, upper, fk, vel, 100, 1e-6) {}
  int CartToJnt(const KDL::JntArray& q, const KDL::Frame& goal, KDL::JntArray& out) {
    return pos.CartToJnt(q, goal, out);
  }
};

void kdlNrJl(benchmark::State& state, int start_kind) {
  kdl(state, start_kind, [](const KDL::Chain& chain, const model::Model& model) {
    KDL::JntArray lower(6), upper(6);
    lower.data = model.lowerLimits();
    upper.data = model.upperLimits();
    return std::make_unique<KdlNrJl>(chain, lower, upper);
  });
}

// The finger paper's problem: the Shadow index finger from the singular q = 0 to a goal 181.5 mm away
// is not given exactly; a fixed reachable goal and the paper's ε = 0.08 mm and Δx_max = 1 mm.
void finger(benchmark::State& state, const std::string& solver_name) {
  const model::Model model = model::Model::fromUrdfFile(std::string(HANDARM_ROBOTS_DIR) + "/shadow_index.urdf");
  ik::PositionTask task(model, "fftip");
  model::Data data(model);
  model::forwardKinematics(model, data, Eigen::Vector4d(0.2, -0.6, -0.8, -0.4));
  ik::Target target;
  target.pose.translation() = data.oMf[model.frameIndex("fftip")].translation();
  auto solver = ik::makeSolver(solver_name, model, 3);
  ik::SolveOptions options;
  options.position_tolerance = 8e-5;
  options.respect_position_limits = false;
  options.max_iterations = 5000;
  options.restarts = 0;  // one descent, as the paper's
  options.time_budget_us = std::numeric_limits<double>::infinity();
  options.stall_iterations = 0;
  int iterations = 0, converged = 0;
  for (auto _ : state) {
    Eigen::VectorXd q = Eigen::Vector4d::Zero();
    const ik::SolveResult result = solver->solve(task, target, q, options);
    iterations = result.iterations;
    converged = result.status == ik::Status::kConverged;
  }
  state.counters["iterations"] = iterations;
  state.counters["converged"] = converged;
}

// The default call on the Shadow index finger's fingertip position: 2000 random in-limit targets from q = 0
// (the outstretched, singular finger), within the joint limits.
void fingerDefault(benchmark::State& state, const std::string& solver_name) {
  const model::Model model = model::Model::fromUrdfFile(std::string(HANDARM_ROBOTS_DIR) + "/shadow_index.urdf");
  ik::PositionTask task(model, "fftip");
  model::Data data(model);
  std::mt19937 rng(2000);
  std::vector<ik::Target> targets(kTargets);
  for (ik::Target& target : targets) {
    Eigen::VectorXd q(model.nq());
    for (int j = 0; j < model.nq(); ++j)
      q[j] = std::uniform_real_distribution<double>(model.lowerLimits()[j], model.upperLimits()[j])(rng);
    model::forwardKinematics(model, data, q);
    target.pose.translation() = data.oMf[model.frameIndex("fftip")].translation();
  }
  auto solver = ik::makeSolver(solver_name, model, 3);
  for (auto _ : state) {
    std::vector<double> times;
    int solved = 0;
    for (const ik::Target& target : targets) {
      Eigen::VectorXd q = Eigen::VectorXd::Zero(model.nq());
      const ik::SolveResult result = solver->solve(task, target, q);
      times.push_back(result.time_us);
      solved += result.status == ik::Status::kConverged && model.withinLimits(q);
    }
    report(state, times, solved);
  }
}

// The default call on a pose 2.5 m away, beyond the Puma's reach.
void unreachable(benchmark::State& state, const std::string& solver_name) {
  const model::Model model = puma();
  ik::PoseTask task(model, "flange");
  ik::Target target;
  target.pose.translation() = Eigen::Vector3d(2.5, 0, 1);
  auto solver = ik::makeSolver(solver_name, model, 6);
  for (auto _ : state) {
    Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
    const ik::SolveResult result = solver->solve(task, target, q);
    if (result.status != ik::Status::kUnreachable) state.SkipWithError("not answered unreachable");
    benchmark::DoNotOptimize(result);
  }
}

void registerAll() {
  const char* starts[] = {"zero", "nominal", "random"};
  for (int start = 0; start < 3; ++start) {
    for (const std::string& name : ik::solverNames()) {
      benchmark::RegisterBenchmark(("puma6d/" + name + "/" + starts[start]).c_str(), ours, name, start)
          ->Iterations(1)
          ->Unit(benchmark::kMillisecond);
    }
    benchmark::RegisterBenchmark((std::string("puma6d/kdl-lma/") + starts[start]).c_str(), kdlLma, start)
        ->Iterations(1)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark((std::string("puma6d/kdl-nr-jl/") + starts[start]).c_str(), kdlNrJl, start)
        ->Iterations(1)
        ->Unit(benchmark::kMillisecond);
  }
  for (const auto& [start, name] : {std::pair{0, "zero"}, std::pair{kNearStart, "near"}}) {
    benchmark::RegisterBenchmark((std::string("matrix_gain/") + name).c_str(), matrixGain, start)
        ->Iterations(1)
        ->Unit(benchmark::kMillisecond);
  }
  for (const std::string& name : ik::solverNames()) {
    benchmark::RegisterBenchmark(("finger4dof/" + name).c_str(), finger, name)->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("finger_default/" + name).c_str(), fingerDefault, name)
        ->Iterations(1)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("unreachable/" + name).c_str(), unreachable, name)->Unit(benchmark::kMicrosecond);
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
