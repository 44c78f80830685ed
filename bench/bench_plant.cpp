// Plant steps per second (one step = dt 1 ms of ODE, servos, sensors, contacts): the planar robot and
// the Puma + Salisbury hand, each with its fingertip pressing on a small box (one active contact), and the
// planar robot in free space, as configs/planar_line.yaml has it.
#include <benchmark/benchmark.h>

#include "handarm/config/robot_config.hpp"
#include "handarm/model/kinematics.hpp"
#include "handarm/sim/plant.hpp"

namespace handarm::bench {
namespace {

struct Setup {
  const char* robot;  // in configs/robots
  const char* tip;
  std::vector<double> q;       // initial configuration
  Eigen::Vector3d toward_box;  // unit, fingertip frame: where the box lies from the fingertip
  bool box = true;             // false: nothing to touch
};
// Planar: the memo's start pose (configs/planar_line.yaml), the box ahead of the last link (its x).
// Puma: nominal pose qn with the hand straight, the box under finger 1 (its tip frame's z points down).
const Setup kPlanar{
    "planar4.yaml", "tip", {0.785398163, -1.570796327, 1.047197551, 1.047197551}, Eigen::Vector3d::UnitX()};
const Setup kPlanarFree{
    "planar4.yaml", "tip", {0.785398163, -1.570796327, 1.047197551, 1.047197551}, Eigen::Vector3d::UnitX(), false};
const Setup kPumaHand{"puma560_salisbury.yaml",
                      "f1_tip",
                      {0, M_PI / 4, -M_PI, 0, M_PI / 4, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0},
                      Eigen::Vector3d::UnitZ()};

constexpr double kBoxSize = 0.03;        // m, small enough that only the fingertip reaches it
constexpr double kPenetration = 0.9e-3;  // m at the start, within the plant's 1 mm: the servo holds the tip pressed in

double tipRadius(const model::Model& model, int tip) {
  for (const model::CollisionShape& shape : model.frame(tip).collisions) {
    if (shape.type == model::CollisionShape::Type::kSphere) return shape.radius;
  }
  throw std::runtime_error(model.frame(tip).name + " has no sphere to press with");
}

void plant(benchmark::State& state, const Setup& setup) {
  const model::Model model = config::loadRobot(std::string(HANDARM_ROBOTS_DIR) + "/" + setup.robot);
  sim::PlantConfig config;
  config.initial_q = Eigen::Map<const Eigen::VectorXd>(setup.q.data(), static_cast<Eigen::Index>(setup.q.size()));
  config.sensors = {{setup.tip}};
  const int tip = model.frameIndex(setup.tip);
  model::Data data(model);
  model::forwardKinematics(model, data, config.initial_q);
  const double offset = tipRadius(model, tip) - kPenetration + kBoxSize / 2;
  Eigen::Isometry3d box = data.oMf[tip];
  box.translate(offset * setup.toward_box);
  if (setup.box) config.environment.boxes.push_back({"box", box, Eigen::Vector3d::Constant(kBoxSize), {}});
  sim::Plant plant(model, config);
  const sim::Command command{config.initial_q, {}};
  for (int k = 0; k < 200; ++k) plant.step(command);  // settle into the contact
  double contacts = 0, in_contact = 0;
  for (auto _ : state) {
    const sim::State& s = plant.step(command);
    contacts += static_cast<double>(s.contacts.size());
    in_contact += s.sensors[0].contact;
  }
  for (const sim::Contact& contact : plant.state().contacts) {
    if (contact.a.frame != tip) {
      state.SkipWithError(("a link other than " + std::string(setup.tip) + " touches the box").c_str());
    }
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
  state.counters["contacts_per_step"] = benchmark::Counter(contacts, benchmark::Counter::kAvgIterations);
  state.counters["tip_in_contact_pct"] = benchmark::Counter(100 * in_contact, benchmark::Counter::kAvgIterations);
  state.counters["nq"] = model.nq();
}

BENCHMARK_CAPTURE(plant, planar4, kPlanar)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(plant, planar4_free, kPlanarFree)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(plant, puma560_salisbury, kPumaHand)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace handarm::bench

BENCHMARK_MAIN();
