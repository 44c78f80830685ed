// The kinematic plant (the memo's "ideal system"): q integrated exactly from the commanded q̇, the joint
// limits, the spring-wall force k d n along the normal of the environment's planes, boxes and spheres
// (zero off contact), the checks it shares with the ODE plant, and no heap allocation in step().
#include <gtest/gtest.h>

#include <cmath>

#include "handarm/model/kinematics.hpp"
#include "handarm/sim/kinematic_plant.hpp"
#include "test_support.hpp"

namespace handarm::sim {
namespace {

using model::Model;
using test::robotPath;

constexpr double kWallX = 1.05;
constexpr double kTipRadius = 0.005;  // planar4.urdf, the tip sphere
constexpr double kStiffness = 2.5e4;  // not the default 1e4: the force must be the config's k

Model planar() { return Model::fromUrdfFile(robotPath("planar4.urdf")); }

// The memo's Fig. 9 start and its wall at x = 1.05 m (configs/memo_fig9.yaml).
PlantConfig wallConfig() {
  PlantConfig config;
  config.dt = 0.005;
  config.initial_q = (Eigen::VectorXd(4) << 0.785398163, -1.570796327, 1.047197551, 1.047197551).finished();
  config.sensors = {{"tip"}};
  config.environment.planes.push_back({"wall", -Eigen::Vector3d::UnitX(), -kWallX, {kStiffness, 50, 0.5}});
  return config;
}

Eigen::Vector3d tipCenter(const Model& model, const Eigen::VectorXd& q) {
  model::Data data(model);
  model::forwardKinematics(model, data, q);
  return data.oMf[model.frameIndex("tip")].translation();
}

TEST(KinematicPlant, IntegratesTheCommandedVelocityExactly) {
  const Model model = planar();
  PlantConfig config = wallConfig();
  config.environment.planes.clear();
  KinematicPlant plant(model, config);
  Eigen::VectorXd expected = config.initial_q;
  Command command{Eigen::VectorXd::Zero(4), Eigen::VectorXd::Zero(4)};
  const int steps = 2000;
  for (int k = 0; k < steps; ++k) {
    for (int i = 0; i < 4; ++i) command.velocity[i] = 0.3 * std::sin(0.01 * k + i);  // within every limit
    command.q = expected;  // the set-point plays no part: q follows q̇
    expected += config.dt * command.velocity;
    plant.step(command);
  }
  const State& state = plant.state();
  EXPECT_LE((state.q - expected).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(state.steps, static_cast<std::uint64_t>(steps));
  EXPECT_NEAR(state.time, steps * config.dt, 1e-12);
  EXPECT_EQ(state.clamped_setpoints, 0u);
  EXPECT_LE((state.velocity - command.velocity).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(KinematicPlant, HoldsWithoutACommandAndRaisesTheWatchdog) {
  const Model model = planar();
  PlantConfig config = wallConfig();
  config.watchdog_timeout = 0.02;  // 4 steps
  KinematicPlant plant(model, config);
  plant.step({config.initial_q, Eigen::VectorXd::Constant(4, 0.1)});
  const Eigen::VectorXd moved = plant.state().q;
  for (int k = 0; k < 4; ++k) EXPECT_FALSE(plant.step().watchdog_hold);
  EXPECT_TRUE(plant.step().watchdog_hold);
  EXPECT_EQ(plant.state().q, moved);
  EXPECT_EQ(plant.state().velocity, Eigen::VectorXd::Zero(4));
}

TEST(KinematicPlant, KeepsTheJointLimits) {
  const Model model = planar();
  KinematicPlant plant(model, wallConfig());
  const double upper = model.limits(2).upper;
  Command command{Eigen::VectorXd::Zero(4), Eigen::VectorXd::Zero(4)};
  command.velocity[2] = 1.0;  // joint3 from 60 deg into its upper limit
  for (int k = 0; k < 400; ++k) plant.step(command);
  EXPECT_EQ(plant.state().q[2], upper);
  EXPECT_EQ(plant.state().velocity[2], 0.0);
  EXPECT_GT(plant.state().clamped_setpoints, 0u);
  command.velocity[2] = 10 * model.limits(2).velocity;  // faster than the URDF allows
  command.velocity[2] = -command.velocity[2];
  plant.step(command);
  EXPECT_NEAR(plant.state().velocity[2], -model.limits(2).velocity, 1e-9);
}

// q̇ that moves the tip at `velocity` (its x and y; the planar robot), least squares at q.
Eigen::VectorXd tipVelocity(const Model& model, const Eigen::VectorXd& q, const Eigen::Vector2d& velocity) {
  model::Data data(model);
  model::forwardKinematics(model, data, q);
  Eigen::Matrix3Xd jacobian(3, model.nq());
  model::framePositionJacobian(model, data, model.frameIndex("tip"), Eigen::Vector3d::Zero(), jacobian);
  return jacobian.topRows(2).completeOrthogonalDecomposition().solve(velocity);
}

// Pushes the tip into the wall along +x and compares the reading with k d n at every step: zero before
// the tip touches, then k times the depth, against the wall's normal, in the base and sensor frames.
TEST(KinematicPlant, WallForceIsStiffnessTimesPenetrationAlongTheNormal) {
  const Model model = planar();
  const PlantConfig config = wallConfig();
  KinematicPlant plant(model, config);
  ASSERT_LT(tipCenter(model, config.initial_q).x(), kWallX - kTipRadius);
  int off = 0, on = 0;
  for (int k = 0; k < 400 && on < 20; ++k) {
    const State& state = plant.step({config.initial_q, tipVelocity(model, plant.state().q, {0.2, 0.0})});
    const double depth = tipCenter(model, state.q).x() + kTipRadius - kWallX;
    const SensorReading& reading = state.sensors[0];
    if (depth <= 0) {
      ++off;
      EXPECT_FALSE(reading.contact);
      EXPECT_EQ(reading.force_base, Eigen::Vector3d::Zero());
      EXPECT_TRUE(state.contacts.empty());
      continue;
    }
    ++on;
    EXPECT_TRUE(reading.contact);
    EXPECT_NEAR(reading.force_base.x(), -kStiffness * depth, 1e-9);
    EXPECT_NEAR(reading.force_base.y(), 0.0, 1e-9);  // round-off of the sensor frame's rotation
    EXPECT_NEAR(reading.force_base.z(), 0.0, 1e-9);
    ASSERT_EQ(state.contacts.size(), 1u);
    EXPECT_EQ(state.contacts[0].force_on_a, Eigen::Vector3d(-kStiffness * state.contacts[0].depth, 0, 0));
    EXPECT_NEAR(state.contacts[0].depth, depth, 1e-12);
    EXPECT_EQ(state.contacts[0].normal, -Eigen::Vector3d::UnitX());
    model::Data data(model);
    model::forwardKinematics(model, data, state.q);
    const Eigen::Matrix3d rotation = data.oMf[model.frameIndex("tip")].linear();
    EXPECT_LE((reading.force_sensor - rotation.transpose() * reading.force_base).norm(), 1e-9);
  }
  EXPECT_GT(off, 100);
  EXPECT_EQ(on, 20);
}

TEST(KinematicPlant, BoxAndSphereForcesAlongTheirNormals) {
  const Model model = planar();
  PlantConfig config = wallConfig();
  config.environment.planes.clear();
  const Eigen::Vector3d tip = tipCenter(model, config.initial_q);
  const double depth = 4e-4;
  // A box whose +y face the tip sphere sinks into, and a sphere beside it along -x.
  BoxObject box;
  box.name = "table";
  box.size = Eigen::Vector3d(0.2, 0.1, 0.2);
  box.pose.translation() = tip - Eigen::Vector3d(0, kTipRadius - depth + 0.05, 0);
  box.material.stiffness = kStiffness;
  config.environment.boxes.push_back(box);
  SphereObject ball{"ball", tip - Eigen::Vector3d(kTipRadius + 0.03 - 2 * depth, 0, 0), 0.03, {2 * kStiffness, 1, 0}};
  config.environment.spheres.push_back(ball);
  KinematicPlant plant(model, config);
  const State& state = plant.state();
  ASSERT_EQ(state.contacts.size(), 2u);
  const Eigen::Vector3d expected(2 * kStiffness * 2 * depth, kStiffness * depth, 0);
  EXPECT_LE((state.sensors[0].force_base - expected).norm(), 1e-9);
  EXPECT_TRUE(state.sensors[0].contact);
}

TEST(KinematicPlant, RefusesWhatItCannotSimulate) {
  const Model model = planar();
  PlantConfig config = wallConfig();
  KinematicPlant plant(model, config);
  try {
    plant.step({config.initial_q, {}});
    FAIL() << "a command without q̇";
  } catch (const PlantError& e) {
    EXPECT_EQ(e.code(), PlantError::Code::kInvalidJointVector);
  }
  config.environment.free_objects.push_back({"block", FreeObject::Shape::kBox, {}, {0.05, 0.05, 0.05}, 0, 0, 0.2, {}});
  try {
    KinematicPlant refused(model, config);
    FAIL() << "a free object";
  } catch (const PlantError& e) {
    EXPECT_EQ(e.code(), PlantError::Code::kInvalidEnvironment);
    EXPECT_NE(std::string(e.what()).find("'block'"), std::string::npos) << e.what();
  }
  config = wallConfig();
  config.environment.planes[0].offset = -(tipCenter(model, config.initial_q).x() + kTipRadius - 0.002);
  try {
    KinematicPlant refused(model, config);
    FAIL() << "a tip 2 mm inside the wall";
  } catch (const PlantError& e) {
    EXPECT_EQ(e.code(), PlantError::Code::kStartsInCollision);
    EXPECT_NE(std::string(e.what()).find("environment plane 'wall' intersects fingertip 'tip'"), std::string::npos)
        << e.what();
  }
}

TEST(KinematicPlant, MakePlantChoosesByType) {
  const Model model = planar();
  PlantConfig config = wallConfig();
  EXPECT_NE(dynamic_cast<Plant*>(makePlant(model, config).get()), nullptr);
  config.type = PlantType::kKinematic;
  EXPECT_NE(dynamic_cast<KinematicPlant*>(makePlant(model, config).get()), nullptr);
}

TEST(KinematicPlant, StepDoesNotAllocate) {
  const Model model = planar();
  PlantConfig config = wallConfig();
  // The tip resting 0.5 mm deep in the wall.
  config.environment.planes[0].offset = -(tipCenter(model, config.initial_q).x() + kTipRadius - 5e-4);
  KinematicPlant plant(model, config);
  const Command command{Eigen::VectorXd::Zero(4), (Eigen::VectorXd(4) << 0, 0, 1e-4, 0).finished()};
  const std::size_t before = test::allocationCount();
  for (int k = 0; k < 300; ++k) {
    plant.step(command);
    plant.step();
  }
  EXPECT_EQ(test::allocationCount() - before, 0u);
  EXPECT_TRUE(plant.state().sensors[0].contact);
}

}  // namespace
}  // namespace handarm::sim
