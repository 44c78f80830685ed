// Forward kinematics + the 6 x N Jacobian of one frame, ours against KDL and Pinocchio on the same kinematics
// and the same 1,024 configurations, in one binary and one loop: each round times one batch of every library
// in turn (the order rotating), and each library's time is its median over the rounds, so that the load of
// this shared machine falls on all of them alike. Pinocchio is measured when the build found its headers
// (HANDARM_PINOCCHIO_PREFIX, set by tools/bench.sh); otherwise the benchmark says it was skipped.
#include <algorithm>
#include <chrono>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <benchmark/benchmark.h>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/treefksolverpos_recursive.hpp>
#include <kdl/treejnttojacsolver.hpp>

#include "handarm/model/kinematics.hpp"
#include "kdl_reference.hpp"
#ifdef HANDARM_WITH_PINOCCHIO
#include "pinocchio_reference.hpp"
#endif

namespace handarm::bench {
namespace {

constexpr int kConfigurations = 1024;
// Agreement required of the peers' tip pose and Jacobian before their times mean anything.
constexpr double kAgreement = 1e-10;

struct Robot {
  const char* urdf;
  const char* tip;
  bool serial;  // a serial chain to the tip: KDL's chain solvers are its fast path
};
const Robot kPuma{"puma560.urdf", "link6", true};
const Robot kPumaHand{"puma560_salisbury.urdf", "f1_tip", false};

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

// One library: `batch` runs FK + Jacobian once per configuration; `tip(i)` gives the tip pose (4 x 4) and the
// Jacobian (6 x nq, our q order) at configuration i, to check it against ours.
struct Peer {
  std::string name;
  std::function<void()> batch;
  std::function<std::pair<Eigen::Matrix4d, model::Matrix6Xd>(size_t)> tip;
  std::vector<double> ns_per_call;
};

Peer ours(const model::Model& model, const Robot& robot, const std::vector<Eigen::VectorXd>& qs) {
  auto data = std::make_shared<model::Data>(model);
  auto jacobian = std::make_shared<model::Matrix6Xd>(6, model.nq());
  const int tip = model.frameIndex(robot.tip);
  const auto run = [&model, &qs, data, jacobian, tip](size_t i) {
    model::forwardKinematics(model, *data, qs[i], tip);  // the chain to the tip, as the peers' solvers
    model::frameJacobian(model, *data, tip, *jacobian);
  };
  return {"ours",
          [run, data, jacobian, tip, n = qs.size()] {
            for (size_t i = 0; i < n; ++i) {
              run(i);
              benchmark::DoNotOptimize(jacobian->data());
              benchmark::DoNotOptimize(data->oMf[tip]);
            }
          },
          [run, data, jacobian, tip](size_t i) {
            run(i);
            return std::make_pair(Eigen::Matrix4d(data->oMf[tip].matrix()), *jacobian);
          },
          {}};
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

Eigen::Matrix4d toMatrix(const KDL::Frame& frame) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 3; ++r) {
    m(r, 3) = frame.p[r];
    for (int c = 0; c < 3; ++c) m(r, c) = frame.M(r, c);
  }
  return m;
}

// KDL's tree solvers (TreeFkSolverPos_recursive + TreeJntToJacSolver), or on a serial chain its chain solvers.
template <typename Fk, typename Jac>
Peer kdl(const char* name, const model::Model& model, const std::vector<Eigen::VectorXd>& qs,
         const Eigen::VectorXi& order, std::shared_ptr<Fk> fk, std::shared_ptr<Jac> jac,
         const std::function<void(Fk&, Jac&, const KDL::JntArray&, KDL::Frame&, KDL::Jacobian&)>& solve) {
  auto kqs = std::make_shared<std::vector<KDL::JntArray>>();
  for (const Eigen::VectorXd& q : qs) {
    KDL::JntArray kq(model.nq());
    for (int j = 0; j < model.nq(); ++j) kq(order[j]) = q[j];
    kqs->push_back(kq);
  }
  auto pose = std::make_shared<KDL::Frame>();
  auto jacobian = std::make_shared<KDL::Jacobian>(model.nq());
  return {name,
          [=] {
            for (const KDL::JntArray& q : *kqs) {
              solve(*fk, *jac, q, *pose, *jacobian);
              benchmark::DoNotOptimize(jacobian->data.data());
              benchmark::DoNotOptimize(*pose);
            }
          },
          [=, nq = model.nq()](size_t i) {
            solve(*fk, *jac, (*kqs)[i], *pose, *jacobian);
            model::Matrix6Xd j(6, nq);
            for (int c = 0; c < nq; ++c) j.col(c) = jacobian->data.col(order[c]);
            return std::make_pair(toMatrix(*pose), j);
          },
          {}};
}

Peer kdlTree(const model::Model& model, const Robot& robot, const std::vector<Eigen::VectorXd>& qs) {
  const KDL::Tree tree = toKdlTree(model);
  using Fk = KDL::TreeFkSolverPos_recursive;
  using Jac = KDL::TreeJntToJacSolver;
  const std::string tip = robot.tip;
  return kdl<Fk, Jac>("kdl_tree", model, qs, kdlOrder(model, tree), std::make_shared<Fk>(tree),
                      std::make_shared<Jac>(tree),
                      [tip](Fk& fk, Jac& jac, const KDL::JntArray& q, KDL::Frame& pose, KDL::Jacobian& jacobian) {
                        fk.JntToCart(q, pose, tip);
                        jac.JntToJac(q, jacobian, tip);
                      });
}

Peer kdlChain(const model::Model& model, const Robot& robot, const std::vector<Eigen::VectorXd>& qs) {
  auto chain = std::make_shared<KDL::Chain>(toKdlChain(model, robot.tip));
  using Fk = KDL::ChainFkSolverPos_recursive;
  using Jac = KDL::ChainJntToJacSolver;
  Eigen::VectorXi order(model.nq());
  for (int j = 0; j < model.nq(); ++j) order[j] = j;
  return kdl<Fk, Jac>("kdl_chain", model, qs, order, std::make_shared<Fk>(*chain), std::make_shared<Jac>(*chain),
                      [chain](Fk& fk, Jac& jac, const KDL::JntArray& q, KDL::Frame& pose, KDL::Jacobian& jacobian) {
                        fk.JntToCart(q, pose);
                        jac.JntToJac(q, jacobian);
                      });
}

#ifdef HANDARM_WITH_PINOCCHIO
// computeFrameJacobian: the placements of the tip's supporting joints, the tip's pose (data.oMf) and its
// Jacobian at the tip point in base axes (LOCAL_WORLD_ALIGNED, as ours and KDL's).
Peer pinocchioPeer(const model::Model& model, const Robot& robot, const std::vector<Eigen::VectorXd>& qs) {
  auto pin = std::make_shared<PinocchioRobot>(toPinocchio(model, robot.tip));
  auto data = std::make_shared<pinocchio::Data>(pin->model);
  auto jacobian = std::make_shared<pinocchio::Data::Matrix6x>(6, pin->model.nv);
  jacobian->setZero();
  auto pqs = std::make_shared<std::vector<Eigen::VectorXd>>();
  for (const Eigen::VectorXd& q : qs) {
    Eigen::VectorXd pq(pin->model.nq);
    for (int j = 0; j < model.nq(); ++j) pq[pin->q_index[static_cast<size_t>(j)]] = q[j];
    pqs->push_back(pq);
  }
  const auto run = [pin, data, jacobian, pqs](size_t i) {
    pinocchio::computeFrameJacobian(pin->model, *data, (*pqs)[i], pin->tip, pinocchio::LOCAL_WORLD_ALIGNED, *jacobian);
  };
  return {"pinocchio",
          [run, data, jacobian, pin, n = qs.size()] {
            for (size_t i = 0; i < n; ++i) {
              run(i);
              benchmark::DoNotOptimize(jacobian->data());
              benchmark::DoNotOptimize(data->oMf[pin->tip]);
            }
          },
          [run, data, jacobian, pin, nq = model.nq()](size_t i) {
            run(i);
            model::Matrix6Xd j(6, nq);
            for (int c = 0; c < nq; ++c) j.col(c) = jacobian->col(pin->q_index[static_cast<size_t>(c)]);
            return std::make_pair(Eigen::Matrix4d(data->oMf[pin->tip].toHomogeneousMatrix()), j);
          },
          {}};
}
#endif

double median(std::vector<double> values) {
  std::nth_element(values.begin(), values.begin() + static_cast<long>(values.size() / 2), values.end());
  return values[values.size() / 2];
}

void peers(benchmark::State& state, const Robot& robot) {
  const model::Model model = load(robot);
  const auto qs = configurations(model);
  std::vector<Peer> peers{ours(model, robot, qs), kdlTree(model, robot, qs)};
  if (robot.serial) peers.push_back(kdlChain(model, robot, qs));
#ifdef HANDARM_WITH_PINOCCHIO
  peers.push_back(pinocchioPeer(model, robot, qs));
#endif
  for (size_t i = 0; i < qs.size(); i += 97) {
    const auto [pose, jacobian] = peers[0].tip(i);
    for (size_t p = 1; p < peers.size(); ++p) {
      const auto [peer_pose, peer_jacobian] = peers[p].tip(i);
      if (!pose.isApprox(peer_pose, kAgreement) || !jacobian.isApprox(peer_jacobian, kAgreement)) {
        state.SkipWithError((peers[p].name + " and handarm disagree on the tip's pose or Jacobian").c_str());
        return;
      }
    }
  }
  size_t round = 0;
  for (auto _ : state) {
    for (size_t k = 0; k < peers.size(); ++k) {
      Peer& peer = peers[(round + k) % peers.size()];
      const auto start = std::chrono::steady_clock::now();
      peer.batch();
      const std::chrono::duration<double, std::nano> elapsed = std::chrono::steady_clock::now() - start;
      peer.ns_per_call.push_back(elapsed.count() / static_cast<double>(qs.size()));
    }
    ++round;
  }
  for (const Peer& peer : peers) state.counters[peer.name + "_ns"] = median(peer.ns_per_call);
  state.counters["nq"] = model.nq();
  state.counters["rounds"] = static_cast<double>(round);
#ifndef HANDARM_WITH_PINOCCHIO
  state.SetLabel("Pinocchio skipped: built without HANDARM_PINOCCHIO_PREFIX (tools/bench.sh sets it)");
#endif
}

BENCHMARK_CAPTURE(peers, puma560, kPuma)->MinTime(2.0);
BENCHMARK_CAPTURE(peers, puma560_salisbury, kPumaHand)->MinTime(2.0);

}  // namespace
}  // namespace handarm::bench

BENCHMARK_MAIN();
