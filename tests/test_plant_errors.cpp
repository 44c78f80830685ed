// Bad input to the plant: each case is refused with a PlantError naming the item and the value,
// before anything runs.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "handarm/sim/plant.hpp"
#include "test_support.hpp"

namespace handarm::sim {
namespace {

using Code = PlantError::Code;

void expectError(const std::function<void()>& run, Code code, const std::string& message) {
  try {
    run();
    ADD_FAILURE() << "no error; expected: " << message;
  } catch (const PlantError& e) {
    EXPECT_EQ(e.code(), code) << e.what();
    EXPECT_EQ(std::string(e.what()), message);
  }
}

// A pendulum: a static base and one link on a hinge, with the given mass properties.
model::Model pendulum(bool has_inertial, double mass, const Eigen::Vector3d& principal_moments,
                      const std::vector<model::CollisionShape>& collisions = {}) {
  model::ModelBuilder builder("pendulum", "pendulum.urdf");
  model::Frame base;
  base.name = "base";
  builder.addFrame(base);
  model::Frame arm;
  arm.name = "arm";
  arm.parent = 0;
  arm.joint_name = "hinge";
  arm.joint_type = model::JointType::kRevolute;
  arm.has_inertial = has_inertial;
  arm.inertial.mass = mass;
  arm.inertial.inertia = principal_moments.asDiagonal();
  arm.collisions = collisions;
  builder.addFrame(arm, model::JointLimits{-1.0, 1.0, 1.0, 1.0});
  return builder.build();
}

const Eigen::Vector3d kGoodMoments(1e-3, 1e-3, 1e-3);

TEST(PlantErrors, AMovingLinkWithoutPositiveMass) {
  expectError([] { Plant(pendulum(true, 0.0, kGoodMoments)); }, Code::kInvalidMass,
              "pendulum.urdf: link 'arm' moves (joint 'hinge') but has mass 0 kg; a moving link needs a positive mass");
  expectError([] { Plant(pendulum(false, 0.0, kGoodMoments)); }, Code::kInvalidMass,
              "pendulum.urdf: link 'arm' moves (joint 'hinge') but has mass 0 kg; a moving link needs a positive mass");
  expectError([] { Plant(pendulum(true, -1.0, kGoodMoments)); }, Code::kInvalidMass,
              "pendulum.urdf: link 'arm' has mass -1 kg; a mass cannot be negative");
}

TEST(PlantErrors, AMovingLinkWhoseInertiaIsNotPositiveDefinite) {
  expectError([] { Plant(pendulum(true, 1.0, Eigen::Vector3d(1e-3, 1e-3, 0.0))); }, Code::kInvalidInertia,
              "pendulum.urdf: link 'arm' moves (joint 'hinge') but its inertia is not positive definite "
              "(principal moments (0, 0.001, 0.001) kg m^2); a moving link needs every principal moment positive");
  expectError([] { Plant(pendulum(true, 1.0, Eigen::Vector3d(1e-3, -2e-3, 1e-3))); }, Code::kInvalidInertia,
              "pendulum.urdf: link 'arm' moves (joint 'hinge') but its inertia is not positive definite "
              "(principal moments (-0.002, 0.001, 0.001) kg m^2); a moving link needs every principal moment positive");
}

TEST(PlantErrors, ACollisionShapeWithoutSize) {
  model::CollisionShape sphere;
  sphere.radius = -0.01;
  expectError([&] { Plant(pendulum(true, 1.0, kGoodMoments, {sphere})); }, Code::kInvalidGeometry,
              "pendulum.urdf: link 'arm' collision shape 0 has a zero, negative or not finite size (radius -0.01 m, "
              "length 0 m, box (0, 0, 0) m)");
}

class PlantErrorsPlanar : public ::testing::Test {
 protected:
  model::Model model = model::Model::fromUrdfFile(test::robotPath("planar4.urdf"));
  PlantConfig config;
  void expect(Code code, const std::string& message) {
    expectError([&] { Plant(model, config); }, code, message);
  }
};

TEST_F(PlantErrorsPlanar, ASensorOnALinkThatDoesNotExist) {
  config.sensors = {{"fingertip"}};
  expect(Code::kUnknownLink,
         "sensor on link 'fingertip': model 'planar4' has no such link (links: base_link, link1, link2, link3, link4, "
         "tip)");
}

TEST_F(PlantErrorsPlanar, ASensorOnAMovingLinkWithAMovingLinkBeyondIt) {
  config.sensors = {{"link3"}};
  expect(Code::kInvalidSensor,
         "sensor on link 'link3': its joint 'joint3' moves, and so does joint 'joint4' beyond it; a sensor needs a "
         "link fixed to the link before it, or a last link of its chain");
  config.sensors = {{"base_link"}};
  expect(Code::kInvalidSensor, "sensor on link 'base_link': a sensor needs a link before it, but it is the root");
  config.sensors = {{"tip"}, {"tip"}};
  expect(Code::kInvalidSensor, "sensor on link 'tip' given twice");
  config.sensors = {{"tip", -0.1}};
  expect(Code::kInvalidSensor, "sensor on link 'tip': force_noise is -0.1 N; it must be zero or positive");
}

TEST_F(PlantErrorsPlanar, AnEnvironmentObjectWithANegativeSize) {
  config.environment.boxes.push_back({"table", Eigen::Isometry3d::Identity(), Eigen::Vector3d(0.5, -0.2, 0.1), {}});
  expect(Code::kInvalidEnvironment, "environment box 'table' has size (0.5, -0.2, 0.1) m; every edge must be positive");
  config.environment.boxes = {{"", Eigen::Isometry3d::Identity(), Eigen::Vector3d(0.5, 0.2, 0.0), {}}};
  expect(Code::kInvalidEnvironment, "environment box 'box#0' has size (0.5, 0.2, 0) m; every edge must be positive");
  config.environment.boxes.clear();
  config.environment.spheres.push_back({"ball", Eigen::Vector3d::Zero(), -0.1, {}});
  expect(Code::kInvalidEnvironment, "environment sphere 'ball' radius is -0.1 m; it must be positive");
  config.environment.spheres.clear();
  FreeObject cup{
      "cup", FreeObject::Shape::kCylinder, Eigen::Isometry3d::Identity(), Eigen::Vector3d::Zero(), 0.03, -0.1, 0.2, {}};
  config.environment.free_objects = {cup};
  expect(Code::kInvalidEnvironment, "environment free object 'cup' length is -0.1 m; it must be positive");
  cup.length = 0.1;
  cup.mass = 0.0;
  config.environment.free_objects = {cup};
  expect(Code::kInvalidEnvironment, "environment free object 'cup' mass is 0 kg; it must be positive");
}

TEST_F(PlantErrorsPlanar, AnEnvironmentObjectWithAnImpossiblePlaneOrMaterial) {
  config.environment.planes.push_back({"wall", Eigen::Vector3d(-2, 0, 0), -1.05, {}});
  expect(Code::kInvalidEnvironment,
         "environment plane 'wall' has normal (-2, 0, 0) and offset -1.05 m; the normal must be a unit vector and the "
         "offset finite");
  config.environment.planes = {{"wall", -Eigen::Vector3d::UnitX(), -1.05, {0.0, 50, 0.5}}};
  expect(Code::kInvalidEnvironment, "environment plane 'wall' contact stiffness is 0 N/m; it must be positive");
  config.environment.planes = {{"wall", -Eigen::Vector3d::UnitX(), -1.05, {1e4, -1, 0.5}}};
  expect(Code::kInvalidEnvironment,
         "environment plane 'wall' contact damping is -1 N s/m; it must be zero or positive");
  config.environment.planes = {{"wall", -Eigen::Vector3d::UnitX(), -1.05, {1e4, 50, -0.5}}};
  expect(Code::kInvalidEnvironment,
         "environment plane 'wall' friction coefficient is -0.5; it must be zero or positive");
}

// The outstretched arm (q = 0) lies along x, the 5 mm tip sphere at 1.2 m: the deepest link is named.
TEST_F(PlantErrorsPlanar, ARobotThatStartsInsideAnObject) {
  config.environment.planes = {{"wall", -Eigen::Vector3d::UnitX(), -1.05, {}}};
  expect(Code::kStartsInCollision,
         "environment plane 'wall' intersects link 'tip' at the start pose (initial_q), 155 mm deep; a link may "
         "only rest on an object at the start (at most 1 mm deep)");
  config.environment.planes.clear();
  config.environment.boxes = {
      {"", Eigen::Isometry3d(Eigen::Translation3d(1.2, 0, 0)), Eigen::Vector3d(0.1, 0.1, 0.1), {}}};
  expect(Code::kStartsInCollision,
         "environment box 'box#0' intersects link 'tip' at the start pose (initial_q), 55 mm deep; a link may "
         "only rest on an object at the start (at most 1 mm deep)");
  config.environment.boxes.clear();
  config.environment.planes = {{"wall", -Eigen::Vector3d::UnitX(), -1.2035, {}}};
  expect(Code::kStartsInCollision,
         "environment plane 'wall' intersects link 'tip' at the start pose (initial_q), 1.5 mm deep; a link may "
         "only rest on an object at the start (at most 1 mm deep)");
  // Resting on it (a fingertip that is to press on a surface) is allowed.
  config.environment.planes = {{"wall", -Eigen::Vector3d::UnitX(), -1.2045, {}}};
  EXPECT_NO_THROW(Plant(model, config));
}

TEST_F(PlantErrorsPlanar, ATimeStepThatIsNotPositive) {
  config.dt = 0.0;
  expect(Code::kInvalidTimeStep, "PlantConfig.dt is 0 s; the time step must be positive");
  config.dt = -0.001;
  expect(Code::kInvalidTimeStep, "PlantConfig.dt is -0.001 s; the time step must be positive");
  config.dt = std::nan("");
  expect(Code::kInvalidTimeStep, "PlantConfig.dt is nan s; the time step must be positive");
  config.dt = 0.001;
  config.substeps = 0;
  expect(Code::kInvalidTimeStep, "PlantConfig.substeps is 0; it must be at least 1");
  config.substeps = 1;
  config.watchdog_timeout = -1;
  expect(Code::kInvalidTimeStep, "PlantConfig.watchdog_timeout is -1 s; it must be zero (off) or positive");
}

TEST_F(PlantErrorsPlanar, GainsOfTheWrongSizeOrSign) {
  config.gains.kp = Eigen::VectorXd::Ones(3);
  config.gains.kd = Eigen::VectorXd::Ones(4);
  expect(Code::kInvalidGains, "PlantConfig.gains.kp has 3 values but model 'planar4' has 4 moving joints");
  config.gains.kp = Eigen::VectorXd::Ones(4);
  config.gains.kd(1) = 0.0;
  expect(Code::kInvalidGains, "PlantConfig.gains.kd[1] (joint 'joint2') is 0; the servo needs a positive damping gain");
  config.gains.kd(1) = 1.0;
  config.gains.kp(2) = -5.0;
  expect(Code::kInvalidGains, "PlantConfig.gains.kp[2] (joint 'joint3') is -5; it must be zero or positive");
}

TEST_F(PlantErrorsPlanar, AnInitialConfigurationOutsideTheLimits) {
  config.initial_q = Eigen::VectorXd::Zero(4);
  config.initial_q[3] = -0.5;
  expect(Code::kInvalidJointVector,
         "PlantConfig.initial_q[3] (joint 'joint4') is -0.5, outside the joint's limits [0, 2.0944]");
  config.initial_q = Eigen::VectorXd::Zero(5);
  expect(Code::kInvalidJointVector, "PlantConfig.initial_q has 5 values but model 'planar4' has 4 moving joints");
}

TEST_F(PlantErrorsPlanar, ABadCommandIsRefusedBeforeTheStep) {
  Plant plant(model);
  expectError(
      [&] {
        plant.step({Eigen::VectorXd::Zero(3), {}});
      },
      Code::kInvalidJointVector, "Command.q has 3 values but model 'planar4' has 4 moving joints");
  Eigen::VectorXd q = Eigen::VectorXd::Zero(4);
  q[2] = std::nan("");
  expectError(
      [&] {
        plant.step({q, {}});
      },
      Code::kInvalidJointVector, "Command.q[2] (joint 'joint3') is nan, not a finite number");
  expectError(
      [&] {
        plant.step({Eigen::VectorXd::Zero(4), Eigen::VectorXd::Zero(2)});
      },
      Code::kInvalidJointVector, "Command.velocity has 2 values but model 'planar4' has 4 moving joints");
  EXPECT_EQ(plant.state().steps, 0u);
  EXPECT_TRUE(plant.state().setpoint.isZero());
}

}  // namespace
}  // namespace handarm::sim
