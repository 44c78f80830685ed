// One control step on the memo's 15-DOF Puma + Salisbury hand holding an object (the whole-hand task of
// §4.6, 9 × 15): the full hand-arm scheme (forward kinematics, task, q̇_A, projectors, schedule) and one
// step of each solver on the same task. Counts the heap allocations per step (they must be 0).
#include <benchmark/benchmark.h>

#include "hand_arm_fixtures.hpp"
#include "handarm/ik/hand_arm_controller.hpp"
#include "handarm/ik/solver_factory.hpp"

namespace handarm::bench {
namespace {

// Allocations over the timed loop, reported per step.
void countAllocations(benchmark::State& state, std::size_t before) {
  state.counters["allocs_per_step"] =
      benchmark::Counter(static_cast<double>(test::allocationCount() - before), benchmark::Counter::kAvgIterations);
}

// `dynamic_rule`: with memo §7's dynamic rule watching the hand's demand (fractions near 1: it never switches here).
void controlStep(benchmark::State& state, bool dynamic_rule) {
  const test::WholeHandGrasp grasp;
  ik::HandArmControllerOptions options;
  options.schedule.max_error = 0.05;
  if (dynamic_rule) options.schedule.velocity_fraction = options.schedule.acceleration_fraction = 0.999;
  ik::HandArmController controller(grasp.model, *grasp.task, ik::JointPartition(grasp.model, "arm", "hand"), options);
  Eigen::VectorXd qdot(15);
  controller.step(0.0, grasp.q, grasp.target, qdot);  // the first step takes q_Fd
  double time = 0.0;
  const std::size_t before = test::allocationCount();
  for (auto _ : state) {
    controller.step(time += options.period, grasp.q, grasp.target, qdot);
    benchmark::DoNotOptimize(qdot.data());
  }
  countAllocations(state, before);
}

void solverStep(benchmark::State& state, const std::string& name) {
  const test::WholeHandGrasp grasp;
  auto solver = ik::makeSolver(name, grasp.model, grasp.task->dimension());
  Eigen::VectorXd dq(15);
  solver->step(*grasp.task, grasp.target, grasp.q, dq);
  const std::size_t before = test::allocationCount();
  for (auto _ : state) {
    solver->step(*grasp.task, grasp.target, grasp.q, dq);
    benchmark::DoNotOptimize(dq.data());
  }
  countAllocations(state, before);
}

void registerAll() {
  benchmark::RegisterBenchmark("control/hand_arm", controlStep, false);
  benchmark::RegisterBenchmark("control/hand_arm_dynamic_rule", controlStep, true);
  for (const std::string& name : ik::solverNames()) {
    benchmark::RegisterBenchmark(("control/step/" + name).c_str(), solverStep, name);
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
