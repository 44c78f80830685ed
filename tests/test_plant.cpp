// The ODE plant's servos and world: gravity hold, step responses of every robot, watchdog, set-point
// clamping, determinism, heap allocations in step(), the world built from the model.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <iostream>

#include "handarm/model/kinematics.hpp"
#include "handarm/sim/plant.hpp"
#include "handarm/sim/servo.hpp"
#include "test_support.hpp"

namespace handarm::sim {
namespace {

using model::Model;
using test::robotPath;

// The Puma's nominal pose qn = (0, π/4, π, 0, π/4, 0) of docs/models.md. Its joint-3 value π lies outside
// RTB's joint-3 range [-225°, 45°]; the same pose inside the range is q3 = -π.
Eigen::VectorXd pumaNominal(int nq) {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(nq);
  q.head(6) << 0, M_PI / 4, -M_PI, 0, M_PI / 4, 0;
  return q;
}

TEST(PlantServo, PumaHoldsItsNominalPoseUnderGravityForFiveSeconds) {
  const Model model = Model::fromUrdfFile(robotPath("puma560.urdf"));
  PlantConfig config;
  config.initial_q = pumaNominal(6);
  Plant plant(model, config);
  const Command hold{config.initial_q, {}};
  double worst = 0.0;
  double worst_torque_share = 0.0;
  for (int k = 0; k < 5000; ++k) {
    const State& state = plant.step(hold);
    worst = std::max(worst, (state.q - config.initial_q).cwiseAbs().maxCoeff());
    worst_torque_share =
        std::max(worst_torque_share, state.torque.cwiseQuotient(model.effortLimits()).cwiseAbs().maxCoeff());
  }
  std::cout << "Puma at qn for 5 s: largest joint error " << worst << " rad, largest torque "
            << worst_torque_share * 100 << " % of the effort limit\n";
  EXPECT_LT(worst, 1e-3);
  EXPECT_LE(worst_torque_share, 1.0);
  EXPECT_DOUBLE_EQ(plant.state().time, 5.0);
  // The arm needs torque to stand: the gravity compensation carries it (joint 2 holds the upper arm).
  EXPECT_GT(std::abs(plant.state().torque[1]), 10.0);
}

TEST(PlantServo, WithoutGravityCompensationThePumaSagsBeforeThePdCatchesIt) {
  const Model model = Model::fromUrdfFile(robotPath("puma560.urdf"));
  PlantConfig config;
  config.initial_q = pumaNominal(6);
  config.gravity_compensation = false;
  Plant plant(model, config);
  double worst = 0.0;
  for (int k = 0; k < 1000; ++k)
    worst = std::max(worst, (plant.step({config.initial_q, {}}).q - config.initial_q).cwiseAbs().maxCoeff());
  EXPECT_GT(worst, 1e-3);  // what the compensation is for
}

// A prismatic joint: a 2 kg carriage lifted 0.3 m up a vertical rail, against gravity.
TEST(PlantServo, APrismaticJointLiftsItsLoadAndHoldsIt) {
  model::ModelBuilder builder("lift", "lift.urdf");
  model::Frame base;
  base.name = "base";
  builder.addFrame(base);
  model::Frame carriage;
  carriage.name = "carriage";
  carriage.parent = 0;
  carriage.joint_name = "rail";
  carriage.joint_type = model::JointType::kPrismatic;
  carriage.has_inertial = true;
  carriage.inertial.mass = 2.0;
  carriage.inertial.inertia = Eigen::Matrix3d::Identity() * 0.01;
  builder.addFrame(carriage, model::JointLimits{0.0, 0.5, 1.0, 100.0});
  const Model model = builder.build();
  PlantConfig config;
  config.initial_q = Eigen::VectorXd::Constant(1, 0.1);
  Plant plant(model, config);
  const Command lift{Eigen::VectorXd::Constant(1, 0.4), {}};
  for (int k = 0; k < 2000; ++k) plant.step(lift);
  EXPECT_NEAR(plant.state().q[0], 0.4, 1e-6);
  EXPECT_NEAR(plant.state().torque[0], 2.0 * 9.81, 1e-6);  // the servo carries the weight, in N
}

class PlantStepResponse : public ::testing::TestWithParam<const char*> {};

// Every joint steps by a fifth of its range (from 40 % to 60 %; ±0.5 rad for joints without limits)
// at once; every joint must come within 1e-3 rad of its set-point and stay there, never over its
// effort limit nor its velocity limit (which the plant enforces even where the neighbours drive a joint
// harder than its effort limit resists: the Puma's wrist, without its rotor inertia, swings the light
// fingers about).
TEST_P(PlantStepResponse, EveryJointSettlesWithinItsLimits) {
  const Model model = Model::fromUrdfFile(robotPath(GetParam()));
  const int nq = model.nq();
  Eigen::VectorXd start(nq), target(nq);
  for (int i = 0; i < nq; ++i) {
    const model::JointLimits& limits = model.limits(i);
    const bool bounded = std::isfinite(limits.lower) && std::isfinite(limits.upper);
    start[i] = bounded ? limits.lower + 0.4 * (limits.upper - limits.lower) : -0.5;
    target[i] = bounded ? limits.lower + 0.6 * (limits.upper - limits.lower) : 0.5;
  }
  PlantConfig config;
  config.initial_q = start;
  Plant plant(model, config);
  const Command step{target, {}};
  const double duration = 3.0;
  const double tolerance = 1e-3;
  Eigen::VectorXd settled_at = Eigen::VectorXd::Zero(nq);
  double torque_share = 0.0, velocity_share = 0.0;
  while (plant.state().time < duration - 1e-9) {
    const State& state = plant.step(step);
    for (int i = 0; i < nq; ++i) {
      if (std::abs(state.q[i] - target[i]) > tolerance) settled_at[i] = state.time;
    }
    torque_share = std::max(torque_share, state.torque.cwiseQuotient(model.effortLimits()).cwiseAbs().maxCoeff());
    velocity_share =
        std::max(velocity_share, state.velocity.cwiseQuotient(model.velocityLimits()).cwiseAbs().maxCoeff());
  }
  std::cout << GetParam() << ": settle times (s) " << settled_at.transpose() << "; peak torque " << torque_share * 100
            << " % and peak velocity " << velocity_share * 100 << " % of the limits\n";
  EXPECT_LT(settled_at.maxCoeff(), duration - 0.5) << "a joint had not settled 0.5 s before the end";
  EXPECT_LE(torque_share, 1.0 + 1e-9);
  EXPECT_LE(velocity_share, 1.0 + 1e-9);
  EXPECT_LT((plant.state().q - target).cwiseAbs().maxCoeff(), tolerance);
}

TEST(PlantServo, AJointCruisesAtItsVelocityLimit) {
  const Model model = Model::fromUrdfFile(robotPath("planar4.urdf"));
  Plant plant(model);
  Eigen::VectorXd target = Eigen::VectorXd::Zero(4);
  target[3] = 2.0;  // joint 4: 2 rad at 5 rad/s
  double fastest = 0.0;
  for (int k = 0; k < 1000; ++k) fastest = std::max(fastest, plant.step({target, {}}).velocity[3]);
  EXPECT_NEAR(fastest, model.velocityLimits()[3], 0.01 * model.velocityLimits()[3]);
  EXPECT_NEAR(plant.state().q[3], 2.0, 1e-3);
}

INSTANTIATE_TEST_SUITE_P(Robots, PlantStepResponse,
                         ::testing::Values("planar4.urdf", "puma560.urdf", "salisbury_hand.urdf",
                                           "puma560_salisbury.urdf", "shadow_index.urdf"),
                         [](const auto& robot) {
                           std::string name = robot.param;
                           return name.substr(0, name.find('.'));
                         });

class PlantLimits : public ::testing::TestWithParam<const char*> {};

// Forged commands (set-points of ±1e6 rad, velocity feed-forwards of ±1e300 rad/s, their sign flipping
// every 0.1 to 0.5 s, at a different period for every joint) slam every joint into its stops at full
// speed and its neighbours into it, for 3 s. The plant holds the robot itself, not only its
// set-points, within the joint limits: positions within 1e-9 rad (the rounding of the angle ODE reads
// back after putting a joint on its limit: 1e-12 at most here) and velocities within the velocity limit.
TEST_P(PlantLimits, ForgedCommandsNeverDriveAJointPastItsLimits) {
  const Model model = Model::fromUrdfFile(robotPath(GetParam()));
  const int nq = model.nq();
  Plant plant(model);
  Command forged{Eigen::VectorXd(nq), Eigen::VectorXd(nq)};
  Eigen::VectorXd beyond = Eigen::VectorXd::Zero(nq), fastest = Eigen::VectorXd::Zero(nq);
  for (int k = 0; k < 3000; ++k) {
    for (int i = 0; i < nq; ++i) {
      const double sign = (k / (100 + 37 * i)) % 2 == 0 ? 1.0 : -1.0;
      forged.q[i] = sign * 1e6;
      forged.velocity[i] = sign * 1e300;
    }
    const State& state = plant.step(forged);
    for (int i = 0; i < nq; ++i) {
      const model::JointLimits& limits = model.limits(i);
      beyond[i] = std::max({beyond[i], state.q[i] - limits.upper, limits.lower - state.q[i]});
      fastest[i] = std::max(fastest[i], std::abs(state.velocity[i]) / limits.velocity);
    }
  }
  std::cout << GetParam() << ": largest excursion past a limit " << beyond.transpose() << " rad; peak velocity "
            << fastest.transpose() << " of the limit\n";
  EXPECT_LE(beyond.maxCoeff(), 1e-9);
  EXPECT_LE(fastest.maxCoeff(), 1.0 + 1e-9);
  EXPECT_TRUE(plant.state().q.allFinite());
}

INSTANTIATE_TEST_SUITE_P(Robots, PlantLimits,
                         ::testing::Values("planar4.urdf", "puma560.urdf", "salisbury_hand.urdf",
                                           "puma560_salisbury.urdf", "shadow_index.urdf"),
                         [](const auto& robot) {
                           std::string name = robot.param;
                           return name.substr(0, name.find('.'));
                         });

TEST(PlantServo, DefaultGainsAreCriticallyDampedAtTheLargestInertia) {
  const Model model = Model::fromUrdfFile(robotPath("planar4.urdf"));
  const Eigen::VectorXd inertia = largestJointInertia(model);
  // Joint 4 carries link4 (0.05 kg, COM 0.05 m out, largest moment 4.17e-5) and the 0.001 kg tip at 0.1 m.
  EXPECT_NEAR(inertia[3], 0.05 * 0.05 * 0.05 + 4.166666666666668e-05 + 0.001 * 0.1 * 0.1 + 1e-8, 1e-15);
  Plant plant(model);
  const double omega = kDefaultServoBandwidth;
  EXPECT_NEAR(plant.gains().kp[3], inertia[3] * omega * omega, 1e-12);
  EXPECT_NEAR(plant.gains().kd[3], 2 * inertia[3] * omega, 1e-12);
}

TEST(PlantServo, SetPointsOutsideTheLimitsAreClampedAndCounted) {
  const Model model = Model::fromUrdfFile(robotPath("planar4.urdf"));
  Plant plant(model);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(4);
  q[3] = 3.0;   // joint 4 allows 0 .. 2.094
  q[2] = -2.0;  // joint 3 allows -1.571 .. 1.571
  for (int k = 0; k < 3; ++k) plant.step({q, {}});
  EXPECT_EQ(plant.state().clamped_setpoints, 6u);
  EXPECT_DOUBLE_EQ(plant.state().setpoint[3], model.upperLimits()[3]);
  EXPECT_DOUBLE_EQ(plant.state().setpoint[2], model.lowerLimits()[2]);
  for (int k = 0; k < 2000; ++k) plant.step({q, {}});
  EXPECT_LE(plant.state().q[3], model.upperLimits()[3] + 1e-3);
}

TEST(PlantServo, VelocityFeedForwardTracksARampWithoutLag) {
  const Model model = Model::fromUrdfFile(robotPath("planar4.urdf"));
  Plant plant(model);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(4), velocity = Eigen::VectorXd::Zero(4);
  velocity[0] = 0.2;  // rad/s
  double lag_with = 0.0;
  for (int k = 1; k <= 1000; ++k) {
    q[0] = 0.2 * k * 1e-3;
    lag_with = q[0] - plant.step({q, velocity}).q[0];
  }
  Plant without(model);
  double lag_without = 0.0;
  for (int k = 1; k <= 1000; ++k) {
    q[0] = 0.2 * k * 1e-3;
    lag_without = q[0] - without.step({q, {}}).q[0];
  }
  EXPECT_LT(std::abs(lag_with), 0.2 * 1e-3 * 1.01);  // one step of the ramp: the state comes after the step
  EXPECT_GT(lag_without, 1e-3);                      // the PD alone lags v kd / kp = 2 v / ω behind
}

TEST(PlantServo, WatchdogHoldsTheLastSetPointWhenCommandsStop) {
  const Model model = Model::fromUrdfFile(robotPath("planar4.urdf"));
  PlantConfig config;
  config.watchdog_timeout = 0.05;
  Plant plant(model, config);
  Eigen::VectorXd q = Eigen::VectorXd::Constant(4, 0.3), velocity = Eigen::VectorXd::Constant(4, 0.1);
  for (int k = 0; k < 10; ++k) EXPECT_FALSE(plant.step({q, velocity}).watchdog_hold);
  for (int k = 0; k < 50; ++k) EXPECT_FALSE(plant.step().watchdog_hold) << "step " << k;  // 0.05 s: not yet
  for (int k = 0; k < 1000; ++k) EXPECT_TRUE(plant.step().watchdog_hold);
  EXPECT_EQ(plant.state().setpoint, q);
  EXPECT_LT((plant.state().q - q).cwiseAbs().maxCoeff(), 1e-6);  // held still: no feed-forward
  EXPECT_FALSE(plant.step({q, {}}).watchdog_hold);
}

// A Puma + hand run with the first fingertip on a table and a noisy sensor, driven by a sinusoid.
State runPumaHandOnTable(int steps) {
  const Model model = Model::fromUrdfFile(robotPath("puma560_salisbury.urdf"));
  PlantConfig config;
  config.initial_q = pumaNominal(model.nq());
  config.sensors = {{"f1_tip", 0.01, 0.001}, {"thumb_tip"}};
  config.noise_seed = 7;
  config.environment.planes.push_back({"table", Eigen::Vector3d::UnitZ(), 0.3, {}});
  config.environment.free_objects.push_back({"block",
                                             FreeObject::Shape::kBox,
                                             Eigen::Isometry3d(Eigen::Translation3d(0.6, -0.15, 0.33)),
                                             Eigen::Vector3d(0.05, 0.05, 0.05),
                                             0,
                                             0,
                                             0.2,
                                             {}});
  Plant plant(model, config);
  Command command{config.initial_q, {}};
  for (int k = 0; k < steps; ++k) {
    command.q[1] = M_PI / 4 + 0.3 * std::sin(2e-3 * k);
    command.q[7] = 0.5 * std::sin(3e-3 * k);
    plant.step(command);
  }
  return plant.state();
}

bool bitIdentical(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0;
}

bool bitIdentical(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * 3) == 0;
}

TEST(PlantWorld, TwoRunsOf2000StepsAreBitIdentical) {
  const State first = runPumaHandOnTable(2000);
  const State second = runPumaHandOnTable(2000);
  EXPECT_TRUE(bitIdentical(first.q, second.q));
  EXPECT_TRUE(bitIdentical(first.velocity, second.velocity));
  EXPECT_TRUE(bitIdentical(first.torque, second.torque));
  ASSERT_EQ(first.sensors.size(), second.sensors.size());
  for (size_t s = 0; s < first.sensors.size(); ++s) {
    EXPECT_TRUE(bitIdentical(first.sensors[s].force_sensor, second.sensors[s].force_sensor));
    EXPECT_TRUE(bitIdentical(first.sensors[s].torque_sensor, second.sensors[s].torque_sensor));
  }
  ASSERT_EQ(first.contacts.size(), second.contacts.size());
  for (size_t c = 0; c < first.contacts.size(); ++c) {
    EXPECT_TRUE(bitIdentical(first.contacts[c].force_on_a, second.contacts[c].force_on_a));
  }
  EXPECT_TRUE(bitIdentical(Eigen::Vector3d(first.objects[0].pose.translation()),
                           Eigen::Vector3d(second.objects[0].pose.translation())));
  EXPECT_FALSE(first.contacts.empty()) << "the block should rest on the table";
}

TEST(PlantWorld, StepDoesNotAllocate) {
  const Model model = Model::fromUrdfFile(robotPath("puma560_salisbury.urdf"));
  PlantConfig config;
  config.initial_q = pumaNominal(model.nq());
  config.sensors = {{"f1_tip"}, {"f2_tip"}, {"thumb_tip"}};
  config.environment.free_objects.push_back({"block",
                                             FreeObject::Shape::kBox,
                                             Eigen::Isometry3d(Eigen::Translation3d(0.6, -0.15, 0.3)),
                                             Eigen::Vector3d(0.05, 0.05, 0.05),
                                             0,
                                             0,
                                             0.2,
                                             {}});
  config.environment.planes.push_back({"floor", Eigen::Vector3d::UnitZ(), 0.27, {}});
  Plant plant(model, config);
  const Command command{config.initial_q, {}};
  size_t most_contacts = 0;
  const std::size_t before = test::allocationCount();
  for (int k = 0; k < 1000; ++k) most_contacts = std::max(most_contacts, plant.step(command).contacts.size());
  const std::size_t allocations = test::allocationCount() - before;
  EXPECT_EQ(allocations, 0u);  // from the first step on, and when the block lands on the floor
  EXPECT_GE(most_contacts, 4u);
}

// The first finger of the hand, turned towards the second (joint 1) and curled (joints 2, 3), runs
// into it when self-collision is on and passes through it when it is off. The fingers' bases stay
// on the palm either way: links touching at the start do not collide.
int fingerOnFingerContacts(bool self_collision) {
  const Model model = Model::fromUrdfFile(robotPath("salisbury_hand.urdf"));
  PlantConfig config;
  config.self_collision = self_collision;
  Plant plant(model, config);
  Eigen::VectorXd target = Eigen::VectorXd::Zero(model.nq());
  target.head(3) << -M_PI / 2, 0.6, 0.6;
  int contacts = 0;
  for (int k = 0; k < 1000; ++k) {
    for (const Contact& contact : plant.step({target, {}}).contacts) {
      const std::string a = model.frame(contact.a.frame).name, b = model.frame(contact.b.frame).name;
      EXPECT_TRUE(a.rfind("f1_", 0) == 0 || b.rfind("f1_", 0) == 0) << a << " touches " << b;
      ++contacts;
    }
  }
  return contacts;
}

TEST(PlantWorld, SelfCollisionStopsOneFingerAtTheOther) {
  EXPECT_GT(fingerOnFingerContacts(true), 0);
  EXPECT_EQ(fingerOnFingerContacts(false), 0);
}

TEST(PlantWorld, CollisionShapesComeFromTheUrdf) {
  const Model model = Model::fromUrdfFile(robotPath("planar4.urdf"));
  const model::Frame& link1 = model.frame(model.frameIndex("link1"));
  ASSERT_EQ(link1.collisions.size(), 1u);
  EXPECT_EQ(link1.collisions[0].type, model::CollisionShape::Type::kCylinder);
  EXPECT_DOUBLE_EQ(link1.collisions[0].radius, 0.03);
  EXPECT_DOUBLE_EQ(link1.collisions[0].length, 0.5);
  EXPECT_TRUE(link1.collisions[0].origin.translation().isApprox(Eigen::Vector3d(0.25, 0, 0)));
  const model::Frame& tip = model.frame(model.frameIndex("tip"));
  ASSERT_EQ(tip.collisions.size(), 1u);
  EXPECT_EQ(tip.collisions[0].type, model::CollisionShape::Type::kSphere);
  EXPECT_DOUBLE_EQ(tip.collisions[0].radius, 0.005);
  const Model puma = Model::fromUrdfFile(robotPath("puma560.urdf"));
  EXPECT_EQ(puma.frame(0).collisions.at(0).type, model::CollisionShape::Type::kBox);
  EXPECT_TRUE(puma.frame(0).collisions.at(0).box_size.isApprox(Eigen::Vector3d(0.2, 0.2, 0.5)));
}

// At rest, a fingertip sensor of the hand (fixed links merged around it) reads its fingertip's
// weight, in the base frame and turned into the sensor frame.
TEST(PlantWorld, ASensorAtRestReadsItsFingertipsWeight) {
  const Model model = Model::fromUrdfFile(robotPath("puma560_salisbury.urdf"));
  PlantConfig config;
  config.initial_q = pumaNominal(model.nq());
  config.initial_q.tail(9) << 0.2, 0.5, 0.5, 0, 0.5, 0.5, 0, 0.5, 0.5;
  config.sensors = {{"f1_tip"}};
  Plant plant(model, config);
  for (int k = 0; k < 100; ++k) plant.step({config.initial_q, {}});
  const SensorReading& reading = plant.state().sensors[0];
  const double tip_mass = model.frame(model.frameIndex("f1_tip")).inertial.mass;
  EXPECT_TRUE(reading.force_base.isApprox(Eigen::Vector3d(0, 0, -tip_mass * 9.81), 1e-6)) << reading.force_base;
  model::Data data(model);
  model::forwardKinematics(model, data, plant.state().q);
  const Eigen::Matrix3d rotation = data.oMf[model.frameIndex("f1_tip")].linear();
  EXPECT_TRUE(reading.force_sensor.isApprox(rotation.transpose() * reading.force_base, 1e-6));
  EXPECT_LT(reading.torque_base.norm(), 1e-8);  // the tip's COM is the sensor origin
  EXPECT_FALSE(reading.contact);
}

// A sensor with moving links beyond it (a wrist sensor on the palm, the fingers on their hinges beyond) keeps a
// body of its own, welded to the link before it: at rest it reads the weight of the whole hand, beside a
// fingertip sensor (part of its link's body) that reads its fingertip's.
TEST(PlantWorld, AWristSensorReadsTheHandsWeightBesideAFingertipSensor) {
  const Model model = Model::fromUrdfFile(robotPath("puma560_salisbury.urdf"));
  PlantConfig config;
  config.initial_q = pumaNominal(model.nq());
  config.initial_q.tail(9) << 0.2, 0.5, 0.5, 0, 0.5, 0.5, 0, 0.5, 0.5;
  config.sensors = {{"palm"}, {"f1_tip"}};
  Plant plant(model, config);
  for (int k = 0; k < 200; ++k) plant.step({config.initial_q, {}});
  const int palm = model.frameIndex("palm");
  double hand_mass = 0.0;
  for (int f = palm; f < model.nframes(); ++f) {
    bool beyond = false;
    for (int g = f; g >= 0 && !beyond; g = model.frame(g).parent) beyond = g == palm;
    if (beyond && model.frame(f).has_inertial) hand_mass += model.frame(f).inertial.mass;
  }
  EXPECT_GT(hand_mass, 0.5);  // kg: the palm and three fingers
  const State& state = plant.state();
  EXPECT_TRUE(state.sensors[0].force_base.isApprox(Eigen::Vector3d(0, 0, -hand_mass * 9.81), 1e-4))
      << state.sensors[0].force_base.transpose() << " N, the hand's weight " << hand_mass * 9.81 << " N";
  const double tip_mass = model.frame(model.frameIndex("f1_tip")).inertial.mass;
  EXPECT_TRUE(state.sensors[1].force_base.isApprox(Eigen::Vector3d(0, 0, -tip_mass * 9.81), 1e-6))
      << state.sensors[1].force_base.transpose();
}

// In free motion a fingertip sensor reads what moves its fingertip: -m a, a the tip's acceleration (its COM
// is the tip frame's origin) from the second difference of the tip's positions that forward kinematics
// gives from the plant's q, step by step (the step's velocity change is what moves the tip to p_k+1).
TEST(PlantWorld, ASensorInFreeMotionReadsItsFingertipsInertia) {
  const Model model = Model::fromUrdfFile(robotPath("planar4.urdf"));
  PlantConfig config;
  config.initial_q = Eigen::Vector4d(0.785398163, -1.570796327, 0.349065850, 0.349065850);
  config.gravity.setZero();
  config.sensors = {{"tip"}};
  Plant plant(model, config);
  const int tip = model.frameIndex("tip");
  const double tip_mass = model.frame(tip).inertial.mass;
  model::Data data(model);
  std::vector<Eigen::Vector3d> positions, forces;
  model::forwardKinematics(model, data, config.initial_q);
  positions.push_back(data.oMf[tip].translation());
  for (int k = 0; k < 1000; ++k) {  // within the joints' limits
    const double phase = std::sin(2 * M_PI * k * 1e-3);
    const State& state = plant.step({config.initial_q + Eigen::Vector4d(0.1, -0.1, 0.2, 0.2) * phase, {}});
    model::forwardKinematics(model, data, state.q);
    positions.push_back(data.oMf[tip].translation());
    forces.push_back(state.sensors[0].force_base);
  }
  double largest = 0.0;
  for (size_t k = 1; k + 1 < positions.size(); ++k) {
    const Eigen::Vector3d inertia = -tip_mass * (positions[k + 1] - 2 * positions[k] + positions[k - 1]) / 1e-6;
    ASSERT_LT((forces[k] - inertia).norm(), 1e-4)
        << "step " << k << ": " << forces[k].transpose() << " N, -m a " << inertia.transpose() << " N";
    largest = std::max(largest, inertia.norm());
  }
  EXPECT_GT(largest, 5e-3);  // N: the fingertip does accelerate
}
TEST(PlantWorld, AFreeBoxComesToRestOnTheFloorCarriedByItsContacts) {
  const Model model = Model::fromUrdfFile(robotPath("planar4.urdf"));
  PlantConfig config;
  ContactMaterial floor_material{1e5, 500, 0.8};
  config.environment.planes.push_back({"floor", Eigen::Vector3d::UnitZ(), -0.5, floor_material});
  config.environment.free_objects.push_back({"box", FreeObject::Shape::kBox,
                                             Eigen::Isometry3d(Eigen::Translation3d(0.5, 0.5, -0.4)),
                                             Eigen::Vector3d(0.1, 0.1, 0.1), 0, 0, 0.5, floor_material});
  config.environment.free_objects.push_back({"can", FreeObject::Shape::kCylinder,
                                             Eigen::Isometry3d(Eigen::Translation3d(-0.5, 0.5, -0.4)),
                                             Eigen::Vector3d::Zero(), 0.03, 0.1, 0.3, floor_material});
  Plant plant(model, config);
  for (int k = 0; k < 2000; ++k) plant.step();
  const State& state = plant.state();
  ASSERT_EQ(state.objects.size(), 2u);
  EXPECT_EQ(state.objects[0].name, "box");
  // Centre half an edge above the floor, less the spring's give m g / k.
  EXPECT_NEAR(state.objects[0].pose.translation().z(), -0.5 + 0.05, 1e-3);
  EXPECT_NEAR(state.objects[1].pose.translation().z(), -0.5 + 0.05, 1e-3);
  EXPECT_LT(state.objects[0].linear_velocity.norm(), 1e-3);
  Eigen::Vector3d on_box = Eigen::Vector3d::Zero();
  for (const Contact& contact : state.contacts) {
    if (contact.a.object == 1) on_box += contact.force_on_a;  // box (object 1) on the floor (object 0)
    if (contact.b.object == 1) on_box -= contact.force_on_a;
  }
  EXPECT_NEAR(on_box.z(), 0.5 * 9.81, 0.5 * 9.81 * 0.01);
  EXPECT_EQ(plant.objectNames(), (std::vector<std::string>{"floor", "box", "can"}));
}

TEST(PlantWorld, StaticBoxesAndSpheresCarryWhatFallsOnThem) {
  const Model model = Model::fromUrdfFile(robotPath("planar4.urdf"));
  PlantConfig config;
  config.environment.boxes.push_back({"table",
                                      Eigen::Isometry3d(Eigen::Translation3d(0.5, 0.5, -0.6)),
                                      Eigen::Vector3d(0.4, 0.4, 0.2),
                                      {1e5, 500, 0.8}});
  config.environment.spheres.push_back({"boulder", Eigen::Vector3d(-0.5, 0.5, -0.6), 0.1, {1e5, 500, 0.8}});
  config.environment.free_objects.push_back({"box",
                                             FreeObject::Shape::kBox,
                                             Eigen::Isometry3d(Eigen::Translation3d(0.5, 0.5, -0.45)),
                                             Eigen::Vector3d(0.1, 0.1, 0.1),
                                             0,
                                             0,
                                             0.5,
                                             {}});
  config.environment.free_objects.push_back({"ball-top box",
                                             FreeObject::Shape::kBox,
                                             Eigen::Isometry3d(Eigen::Translation3d(-0.5, 0.5, -0.45)),
                                             Eigen::Vector3d(0.02, 0.02, 0.02),
                                             0,
                                             0,
                                             0.1,
                                             {}});
  Plant plant(model, config);
  bool touched_sphere = false;
  for (int k = 0; k < 1000; ++k) {
    for (const Contact& contact : plant.step().contacts) {
      touched_sphere = touched_sphere || contact.a.object == 1 || contact.b.object == 1;
    }
  }
  // The table's top is at -0.5: the box rests half an edge above it.
  EXPECT_NEAR(plant.state().objects[0].pose.translation().z(), -0.45, 1e-3);
  EXPECT_TRUE(touched_sphere);
  EXPECT_EQ(plant.objectNames()[1], "boulder");
}

TEST(PlantWorld, SubstepsRefineTheSameMotion) {
  const Model model = Model::fromUrdfFile(robotPath("planar4.urdf"));
  const auto run = [&](int substeps) {
    PlantConfig config;
    config.substeps = substeps;
    Plant plant(model, config);
    const Command command{Eigen::Vector4d(0.3, -0.3, 0.2, 0.4), {}};
    for (int k = 0; k < 300; ++k) plant.step(command);
    return plant.state();
  };
  const State coarse = run(1), fine = run(5);
  EXPECT_DOUBLE_EQ(fine.time, 0.3);
  EXPECT_LT((coarse.q - fine.q).cwiseAbs().maxCoeff(), 2e-3);
  EXPECT_GT((coarse.q - fine.q).cwiseAbs().maxCoeff(), 0.0);  // the substeps did run
}

}  // namespace
}  // namespace handarm::sim
