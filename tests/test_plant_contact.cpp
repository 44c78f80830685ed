// The memo's force task on the plant: the planar robot's fingertip pressed against the rigid surface
// x = 1.05 m by a known servo force. The fingertip sensor must read the static equilibrium τ = Jᵀ F,
// and the wall must take the same force.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include <Eigen/Dense>

#include "handarm/model/kinematics.hpp"
#include "handarm/sim/plant.hpp"
#include "test_support.hpp"

namespace handarm::sim {
namespace {

using model::Model;

constexpr double kWallX = 1.05;
constexpr double kTipRadius = 0.005;  // planar4.urdf, the tip sphere

// A configuration with link 4 along +x and the tip sphere just touching the wall: q3 = q4 = 0.2,
// q1 + q2 = -0.4 so that the finger points along x, and q1 from the x equation of the chain.
Eigen::VectorXd touchingConfiguration() {
  const double finger = 0.2;
  const double arm_sum = -2 * finger;
  const double reach_rest = 0.5 * std::cos(arm_sum) + 0.1 * std::cos(arm_sum + finger) + 0.1;
  const double q1 = std::acos((kWallX - kTipRadius - reach_rest) / 0.5);
  Eigen::VectorXd q(4);
  q << q1, arm_sum - q1, finger, finger;
  return q;
}

struct PressResult {
  Eigen::Vector3d sensor_force;   // base frame: the wall's force on the fingertip
  Eigen::Vector3d sensor_torque;  // base frame, about the sensor origin (the tip sphere's centre)
  Eigen::Vector3d wall_force;     // the robot's force on the wall, summed over its contacts
  Eigen::Vector2d static_force;   // the robot's force on the wall from τ = Jᵀ F, least squares
  double static_residual;         // |Jᵀ F - τ| / |τ| of that fit
  double speed;                   // largest joint speed at the end, rad/s
  bool contact_flag;
  double depth;              // deepest penetration, m
  Eigen::Vector3d normal;    // of the deepest contact
  double servo_law_error;    // |τ - kp (q_d - q)| / |τ| at the end
  double last_joint_torque;  // N m, what joint 4's servo applied
};

// Presses with the robot's force `push` (N, on the wall) at the contact point: set-point
// q_d = q0 + Kp⁻¹ Jᵀ push; then compares what the sensor reads with the equilibrium of the torques
// the servo applied.
PressResult press(const Eigen::Vector2d& push, double seconds, const ContactMaterial& wall = {1e4, 50, 0.5},
                  const std::string& sensor = "tip") {
  const Model model = Model::fromUrdfFile(test::robotPath("planar4.urdf"));
  PlantConfig config;
  config.initial_q = touchingConfiguration();
  config.sensors = {{sensor}};
  config.environment.planes.push_back({"wall", -Eigen::Vector3d::UnitX(), -kWallX, wall});
  Plant plant(model, config);

  const int tip = model.frameIndex("tip");
  const Eigen::Vector3d contact_in_tip(kTipRadius, 0, 0);  // link 4 points along +x
  model::Data data(model);
  model::Matrix6Xd jacobian(6, 4);
  model::forwardKinematics(model, data, config.initial_q);
  EXPECT_NEAR((data.oMf[tip] * contact_in_tip).x(), kWallX, 1e-12);
  model::frameJacobian(model, data, tip, contact_in_tip, jacobian);
  const Eigen::VectorXd torque = jacobian.topRows(2).transpose() * push;
  const Command command{config.initial_q + torque.cwiseQuotient(plant.gains().kp), {}};
  for (int k = 0; k < static_cast<int>(seconds * 1000); ++k) plant.step(command);

  const State& state = plant.state();
  PressResult result;
  result.sensor_force = state.sensors[0].force_base;
  result.sensor_torque = state.sensors[0].torque_base;
  result.contact_flag = state.sensors[0].contact;
  result.wall_force.setZero();
  result.depth = 0.0;
  for (const Contact& contact : state.contacts) {
    EXPECT_EQ(contact.a.frame, tip) << "only the fingertip touches the wall";
    EXPECT_EQ(contact.b.object, 0);
    result.wall_force -= contact.force_on_a;
    if (contact.depth > result.depth) {
      result.depth = contact.depth;
      result.normal = contact.normal;
    }
  }
  EXPECT_FALSE(state.contacts.empty());
  model::forwardKinematics(model, data, state.q);
  model::frameJacobian(model, data, tip, contact_in_tip, jacobian);
  const Eigen::MatrixXd transposed = jacobian.topRows(2).transpose();
  result.static_force = transposed.colPivHouseholderQr().solve(state.torque);
  result.static_residual = (transposed * result.static_force - state.torque).norm() / state.torque.norm();
  result.speed = state.velocity.cwiseAbs().maxCoeff();
  result.last_joint_torque = state.torque[3];
  result.servo_law_error =
      (state.torque - plant.gains().kp.cwiseProduct(command.q - state.q)).norm() / state.torque.norm();
  return result;
}

TEST(PlantContact, FingertipSensorReadsTheStaticEquilibriumOfTheServoForce) {
  const Eigen::Vector2d push(5.0, 0.0);  // N on the wall: the memo's (-5, 0) N on the robot
  const PressResult result = press(push, 2.0);
  const double error = (-result.sensor_force.head<2>() - result.static_force).norm() / result.static_force.norm();
  const double wall_error = (result.wall_force.head<2>() - result.static_force).norm() / result.static_force.norm();
  std::cout << "sensor " << result.sensor_force.transpose() << " N; Jᵀ F equilibrium "
            << result.static_force.transpose() << " N (fit residual " << result.static_residual * 100
            << " %); sensor error " << error * 100 << " %; wall " << result.wall_force.transpose() << " N, error "
            << wall_error * 100 << " %\n";
  EXPECT_LT(result.speed, 1e-3) << "not at rest yet";
  EXPECT_LT(result.static_residual, 0.02) << "the torques are not a static equilibrium with a tip force";
  EXPECT_LT(error, 0.02);
  EXPECT_LT(wall_error, 0.02);
  // The servo is a spring in series with the wall's: it presses less than the 5 N it would against
  // a rigid wall, but every newton of it reaches the sensor.
  EXPECT_GT(result.static_force.x(), 0.3 * push.x());
  EXPECT_LT(result.static_force.x(), push.x());
  EXPECT_LT(result.servo_law_error, 1e-6) << "at rest the servo applies kp (q_d - q)";
  EXPECT_TRUE(result.contact_flag);
  // The wall pushes at the sphere's surface, kTipRadius along x from the sensor origin; the
  // fingertip's weight acts at the origin.
  const Eigen::Vector3d weight(0, 0, -0.001 * 9.81);
  const Eigen::Vector3d lever(kTipRadius, 0, 0);
  EXPECT_LT((result.sensor_torque - lever.cross(result.sensor_force - weight)).norm(), 1e-6);
}

// A real hand's fingertip is often its last phalanx, moved by its joint (no fixed tip link to put a
// sensor on): the sensor then reads what that joint transmits, the wall's force and, about the joint's
// axis, the motor torque that balances it.
TEST(PlantContact, ASensorOnTheLastMovingLinkReadsWhatItsJointTransmits) {
  const Eigen::Vector2d push(5.0, 0.0);
  const PressResult on_tip = press(push, 2.0);
  const PressResult on_link4 = press(push, 2.0, {1e4, 50, 0.5}, "link4");
  EXPECT_LT(on_link4.speed, 1e-3) << "not at rest yet";
  EXPECT_TRUE(on_link4.contact_flag) << "the tip sphere's contact is the distal link's";
  EXPECT_LT((on_link4.sensor_force.head<2>() - on_tip.sensor_force.head<2>()).norm(), 0.01 * push.norm());
  EXPECT_LT((-on_link4.sensor_force.head<2>() - on_link4.static_force).norm(), 0.02 * push.norm());
  std::cout << "link4 sensor torque " << on_link4.sensor_torque.transpose() << " N m, joint 4 torque "
            << on_link4.last_joint_torque << " N m\n";
  EXPECT_NEAR(on_link4.sensor_torque.z(), -on_link4.last_joint_torque, 0.01 * std::abs(on_link4.last_joint_torque));
}

TEST(PlantContact, TheSensorScalesWithTheServoForce) {
  const PressResult light = press(Eigen::Vector2d(1.0, 0.0), 2.0);
  const PressResult firm = press(Eigen::Vector2d(8.0, 0.0), 2.0);
  EXPECT_NEAR(-firm.sensor_force.x() / -light.sensor_force.x(), 8.0, 0.2);
}

TEST(PlantContact, ContactStiffnessAndDampingBecomeErpAndCfm) {
  // At rest the wall's spring carries the force: penetration = F / k (CFM = 1 / (h k + c) and
  // ERP = h k / (h k + c) make ODE's contact that spring-damper).
  for (const double stiffness : {2e3, 1e4}) {
    const PressResult result = press(Eigen::Vector2d(4.0, 0.0), 2.0, {stiffness, 20, 0.5});
    EXPECT_NEAR(result.depth, result.wall_force.x() / stiffness, 0.01 * result.wall_force.x() / stiffness)
        << "k = " << stiffness;
    EXPECT_TRUE(result.normal.isApprox(-Eigen::Vector3d::UnitX(), 1e-9))
        << "the normal points from the wall into the robot";
  }
}

TEST(PlantContact, SensorNoiseAndBiasAreSeededAndOffByDefault) {
  const Model model = Model::fromUrdfFile(test::robotPath("planar4.urdf"));
  const auto reading = [&](double noise, std::uint64_t seed, const Eigen::Vector3d& bias) {
    PlantConfig config;
    config.sensors = {{"tip", noise, noise, bias}};
    config.noise_seed = seed;
    Plant plant(model, config);
    plant.step();
    return plant.state().sensors[0].force_sensor;
  };
  const Eigen::Vector3d quiet = reading(0.0, 1, Eigen::Vector3d::Zero());
  EXPECT_EQ(quiet, reading(0.0, 2, Eigen::Vector3d::Zero()));
  EXPECT_EQ(reading(0.1, 1, Eigen::Vector3d::Zero()), reading(0.1, 1, Eigen::Vector3d::Zero()));
  EXPECT_NE(reading(0.1, 1, Eigen::Vector3d::Zero()), reading(0.1, 2, Eigen::Vector3d::Zero()));
  EXPECT_GT((reading(0.1, 1, Eigen::Vector3d::Zero()) - quiet).norm(), 1e-3);
  EXPECT_TRUE(reading(0.0, 1, Eigen::Vector3d(1, 2, 3)).isApprox(quiet + Eigen::Vector3d(1, 2, 3), 1e-12));
}

}  // namespace
}  // namespace handarm::sim
