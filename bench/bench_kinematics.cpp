// Forward kinematics + the 6 x N Jacobian of one frame, ours against KDL on the same kinematics and the
// same configurations, in the same binary (compare the ratio: the machine is shared and noisy).
#include <random>
#include <stdexcept>

#include <benchmark/benchmark.h>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/treefksolverpos_recursive.hpp>
#include <kdl/treejnttojacsolver.hpp>

#include "handarm/model/kinematics.hpp"
#include "kdl_reference.hpp"

namespace handarm::bench {
namespace {

constexpr int kConfigurations = 1024;

struct Robot {
  const char* urdf;
  const char* tip;
};
const Robot kPuma{"puma560.urdf", "link6"};
const Robot kPumaHand{"puma560_salisbury.urdf", "f1_tip"};

model::Model load(const Robot& robot) {
  return model::Model::fromUrdfFile(std::string(HANDARM_ROBOTS_DIR) + "/" + robot.urdf);
}

std::vector<Eigen::VectorXd> configurations(const model::Model& model) {
  std::mt19937 rng(7);
  std::vector<Eigen::VectorXd> qs;
  for (int i = 0; i < kConfigurations; ++i) {
    Eigen::VectorXd q(model.nq());
    for (int j = 0; j < model.nq(); ++j) {
      q[j] = std::uniform_real_distribution<double>(model.lowerLimits()[j], model.upperLimits()[j])(rng);
    }
    qs.push_back(q);
  }
  return qs;
}

void ours(benchmark::State& state, const Robot& robot) {
  const model::Model model = load(robot);
  model::Data data(model);
  model::Matrix6Xd jacobian(6, model.nq());
  const int tip = model.frameIndex(robot.tip);
  const auto qs = configurations(model);
  size_t i = 0;
  for (auto _ : state) {
    model::forwardKinematics(model, data, qs[i++ % qs.size()], tip);  // the chain to the tip, as KDL's solvers
    model::frameJacobian(model, data, tip, jacobian);
    benchmark::DoNotOptimize(jacobian.data());
    benchmark::DoNotOptimize(data.oMf[tip]);
  }
  state.counters["nq"] = model.nq();
}

// KDL's q order is the tree's (segment order of its std::map), so map ours onto it by joint name.
Eigen::VectorXi kdlOrder(const model::Model& model, const KDL::Tree& tree) {
  Eigen::VectorXi order(model.nq());
  for (const auto& [name, element] : tree.getSegments()) {
    const KDL::Segment& segment = GetTreeElementSegment(element);
    if (segment.getJoint().getType() != KDL::Joint::Fixed)
      order[model.jointIndex(segment.getJoint().getName())] = GetTreeElementQNr(element);
  }
  return order;
}

void kdl(benchmark::State& state, const Robot& robot) {
  const model::Model model = load(robot);
  const KDL::Tree tree = toKdlTree(model);
  const Eigen::VectorXi order = kdlOrder(model, tree);
  std::vector<KDL::JntArray> qs;
  for (const Eigen::VectorXd& q : configurations(model)) {
    KDL::JntArray kq(model.nq());
    for (int j = 0; j < model.nq(); ++j) kq(order[j]) = q[j];
    qs.push_back(kq);
  }
  KDL::TreeFkSolverPos_recursive fk(tree);
  KDL::TreeJntToJacSolver jac(tree);
  KDL::Frame pose;
  KDL::Jacobian jacobian(model.nq());
  // The two libraries must agree before their times mean anything.
  model::Data data(model);
  model::forwardKinematics(model, data, configurations(model)[3]);
  fk.JntToCart(qs[3], pose, robot.tip);
  if ((Eigen::Vector3d(pose.p.x(), pose.p.y(), pose.p.z()) - data.oMf[model.frameIndex(robot.tip)].translation())
          .norm() > 1e-12) {
    state.SkipWithError("KDL and handarm disagree on the forward kinematics");
    return;
  }
  size_t i = 0;
  for (auto _ : state) {
    const KDL::JntArray& q = qs[i++ % qs.size()];
    fk.JntToCart(q, pose, robot.tip);
    jac.JntToJac(q, jacobian, robot.tip);
    benchmark::DoNotOptimize(jacobian.data.data());
    benchmark::DoNotOptimize(pose);
  }
  state.counters["nq"] = model.nq();
}

// A serial chain is KDL's fast path: the Puma also through ChainFkSolverPos_recursive + ChainJntToJacSolver.
void kdlChain(benchmark::State& state, const Robot& robot) {
  const model::Model model = load(robot);
  const KDL::Chain chain = toKdlChain(model, robot.tip);
  std::vector<KDL::JntArray> qs;
  for (const Eigen::VectorXd& q : configurations(model)) {
    KDL::JntArray kq(model.nq());
    kq.data = q;
    qs.push_back(kq);
  }
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainJntToJacSolver jac(chain);
  KDL::Frame pose;
  KDL::Jacobian jacobian(chain.getNrOfJoints());
  size_t i = 0;
  for (auto _ : state) {
    const KDL::JntArray& q = qs[i++ % qs.size()];
    fk.JntToCart(q, pose);
    jac.JntToJac(q, jacobian);
    benchmark::DoNotOptimize(jacobian.data.data());
    benchmark::DoNotOptimize(pose);
  }
}

BENCHMARK_CAPTURE(ours, puma560, kPuma);
BENCHMARK_CAPTURE(kdlChain, puma560, kPuma);
BENCHMARK_CAPTURE(kdl, puma560, kPuma);
BENCHMARK_CAPTURE(ours, puma560_salisbury, kPumaHand);
BENCHMARK_CAPTURE(kdl, puma560_salisbury, kPumaHand);

}  // namespace
}  // namespace handarm::bench

BENCHMARK_MAIN();
