// Mimic joints (URDF <mimic>): a follower has no coordinate of its own and moves as m q_leader + o. FK
// and Jacobians of the mimic model must equal those of the same robot with the follower as an independent
// joint set to m q + o (the Jacobian: the follower's column times m added into the leader's), and every
// solver must solve on it.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "handarm/ik/solver_factory.hpp"
#include "handarm/model/kinematics.hpp"
#include "handarm/sim/plant.hpp"

namespace handarm::model {
namespace {

using Code = ModelError::Code;

std::string link(const std::string& name) { return "<link name='" + name + "'/>"; }

std::string joint(const std::string& name, const std::string& type, const std::string& parent, const std::string& child,
                  const std::string& xyz, const std::string& axis, const std::string& mimic = "") {
  return "<joint name='" + name + "' type='" + type + "'><parent link='" + parent + "'/><child link='" + child +
         "'/><origin xyz='" + xyz + "' rpy='0.1 0 0.2'/><axis xyz='" + axis +
         "'/><limit lower='-2' upper='2' effort='1' velocity='1'/>" + mimic + "</joint>";
}

std::string mimic(const std::string& leader, const std::string& multiplier, const std::string& offset) {
  return "<mimic joint='" + leader + "' multiplier='" + multiplier + "' offset='" + offset + "'/>";
}

// A finger whose distal joint j3 follows j2 (0.7 q2 + 0.1) and j4 follows j3 (a chain: −0.5 (0.7 q2 + 0.1) + 0.2),
// and a two-jaw gripper whose jaw p2 follows p1 mirrored. Without `with_mimic` the same robot with every joint
// independent.
std::string robot(bool with_mimic, const std::string& j3_mimic = mimic("j2", "0.7", "0.1"),
                  const std::string& j4_mimic = mimic("j3", "-0.5", "0.2")) {
  const auto m = [&](const std::string& tag) { return with_mimic ? tag : std::string(); };
  return "<robot name='mimic'>" + link("base") + link("l1") + link("l2") + link("l3") + link("l4") + link("tip") +
         link("g1") + link("g2") + joint("j1", "revolute", "base", "l1", "0 0 0.1", "0 0 1") +
         joint("j2", "revolute", "l1", "l2", "0.2 0 0", "0 1 0") +
         joint("j3", "revolute", "l2", "l3", "0.15 0 0", "0 1 0", m(j3_mimic)) +
         joint("j4", "revolute", "l3", "l4", "0.1 0 0", "0.6 0.8 0", m(j4_mimic)) +
         joint("tip_joint", "fixed", "l4", "tip", "0.05 0 0", "1 0 0") +
         joint("p1", "prismatic", "base", "g1", "0 0.05 0", "0 1 0") +
         joint("p2", "prismatic", "base", "g2", "0 -0.05 0", "0 1 0", m(mimic("p1", "-1", "0"))) + "</robot>";
}

// The independent robot's configuration for the mimic robot's q.
Eigen::VectorXd independentConfiguration(const Model& mimic_model, const Model& independent, const Eigen::VectorXd& q) {
  Eigen::VectorXd full(independent.nq());
  for (int i = 0; i < independent.nq(); ++i) {
    const Frame& frame = mimic_model.frame(mimic_model.frameIndex(independent.frame(independent.jointFrame(i)).name));
    full[i] = jointValue(frame, q);
  }
  return full;
}

TEST(Mimic, FollowersHaveNoCoordinateAndChainsCompose) {
  const Model model = Model::fromUrdfString(robot(true));
  ASSERT_EQ(model.nq(), 3);  // j1, j2, p1
  ASSERT_EQ(model.mimicFrames().size(), 3u);
  const Frame& j4 = model.frame(model.frameIndex("l4"));
  EXPECT_EQ(j4.mimic_of, "j2");
  EXPECT_EQ(j4.q_index, model.jointIndex("j2"));
  EXPECT_DOUBLE_EQ(j4.multiplier, -0.35);
  EXPECT_DOUBLE_EQ(j4.offset, -0.5 * 0.1 + 0.2);
  EXPECT_EQ(model.frame(model.frameIndex("g2")).q_index, model.jointIndex("p1"));
  // A chain's joints name the leader once.
  EXPECT_EQ(model.chainJoints("base", "tip"), (std::vector<int>{model.jointIndex("j1"), model.jointIndex("j2")}));
}

TEST(Mimic, ForwardKinematicsAndJacobiansEqualTheIndependentRobotsAtTheFollowersValues) {
  const Model model = Model::fromUrdfString(robot(true));
  const Model independent = Model::fromUrdfString(robot(false));
  Data data(model), reference(independent);
  Eigen::VectorXd q(model.nq());
  q << 0.3, -0.8, 0.02;
  const Eigen::VectorXd full = independentConfiguration(model, independent, q);
  forwardKinematics(model, data, q);
  forwardKinematics(independent, reference, full);
  for (int f = 0; f < model.nframes(); ++f) {
    const int g = independent.frameIndex(model.frame(f).name);
    EXPECT_LT((data.oMf[f].matrix() - reference.oMf[g].matrix()).cwiseAbs().maxCoeff(), 1e-15) << model.frame(f).name;
  }
  for (const char* frame : {"tip", "g2"}) {
    Matrix6Xd jacobian(6, model.nq()), expected(6, independent.nq());
    const Eigen::Vector3d point(0.01, 0.02, -0.03);
    frameJacobian(model, data, model.frameIndex(frame), point, jacobian);
    frameJacobian(independent, reference, independent.frameIndex(frame), point, expected);
    Matrix6Xd summed = Matrix6Xd::Zero(6, model.nq());
    for (int i = 0; i < independent.nq(); ++i) {
      const Frame& follower = model.frame(model.frameIndex(independent.frame(independent.jointFrame(i)).name));
      summed.col(follower.q_index) += follower.multiplier * expected.col(i);
    }
    EXPECT_LT((jacobian - summed).cwiseAbs().maxCoeff(), 1e-15) << frame;
    // And it is the derivative of the mimic robot's own FK.
    const double h = 1e-7;
    for (int i = 0; i < model.nq(); ++i) {
      Eigen::VectorXd plus = q, minus = q;
      plus[i] += h, minus[i] -= h;
      Data a(model), b(model);
      forwardKinematics(model, a, plus);
      forwardKinematics(model, b, minus);
      const int f = model.frameIndex(frame);
      const Eigen::Vector3d velocity = (a.oMf[f] * point - b.oMf[f] * point) / (2 * h);
      EXPECT_LT((velocity - jacobian.col(i).head<3>()).norm(), 1e-7) << frame << " joint " << i;
    }
  }
}

TEST(Mimic, EverySolverReachesAPoseOfTheFingerThroughItsLeaders) {
  const Model model = Model::fromUrdfString(robot(true));
  Data data(model);
  Eigen::VectorXd goal(model.nq());
  goal << 0.4, -0.6, 0.0;
  forwardKinematics(model, data, goal);
  ik::Target target;
  target.pose = data.oMf[model.frameIndex("tip")];
  const ik::PositionTask task(model, "tip");
  for (const std::string& name : ik::solverNames()) {
    const auto solver = ik::makeSolver(name, model, task.dimension());
    Eigen::VectorXd q = Eigen::VectorXd::Zero(model.nq());
    ik::SolveOptions options;
    options.time_budget_us = std::numeric_limits<double>::infinity();
    options.restarts = 20;
    const ik::SolveResult result = solver->solve(task, target, q, options);
    EXPECT_EQ(result.status, ik::Status::kConverged) << name << ": " << result.message;
    EXPECT_LT(result.position_error, 1e-6) << name;
  }
}

void expectRefused(const std::string& urdf, Code code, const std::string& message) {
  try {
    Model::fromUrdfString(urdf, {}, "mimic.urdf");
    FAIL() << "accepted; expected: " << message;
  } catch (const ModelError& e) {
    EXPECT_EQ(e.code(), code) << e.what();
    EXPECT_EQ(std::string(e.what()), message);
  }
}

TEST(Mimic, LoopsZeroOrNonFiniteMultipliersAndBadLeadersAreRefused) {
  expectRefused(robot(true, mimic("j4", "1", "0"), mimic("j3", "1", "0")), Code::kLoop,
                "mimic.urdf: the mimic joints form a loop: 'j3' -> 'j4' -> 'j3'");
  expectRefused(robot(true, mimic("j2", "0", "0")), Code::kMalformedUrdf,
                "mimic.urdf: joint 'j3' mimics 'j2' with multiplier 0 and offset 0: the multiplier must be finite "
                "and not 0, the offset finite");
  // urdfdom itself refuses what is no finite number.
  expectRefused(
      robot(true, mimic("j2", "nan", "0")), Code::kMalformedUrdf,
      "mimic.urdf: malformed URDF: multiplier value (nan) is not a valid float; Could not parse mimic element "
      "for joint  [j3]; joint xml is not initialized correctly");
  expectRefused(
      robot(true, mimic("j2", "1", "inf")), Code::kMalformedUrdf,
      "mimic.urdf: malformed URDF: offset value (inf) is not a valid float; Could not parse mimic element for "
      "joint  [j3]; joint xml is not initialized correctly");
  expectRefused(robot(true, mimic("j9", "1", "0")), Code::kMalformedUrdf,
                "mimic.urdf: joint 'j3' -> 'j9': no such joint");
  expectRefused(robot(true, mimic("tip_joint", "1", "0")), Code::kMalformedUrdf,
                "mimic.urdf: joint 'j3' -> 'tip_joint': a joint cannot mimic a fixed joint");
}

// Every joint of the fixture has the limits [-2, 2] rad and 1 rad/s. j3 = 4 q2 + 0.1 stays within its own for q2 in
// [-0.525, 0.475] and |q̇2| <= 0.25 (j4 = -0.5 j3 + 0.2 = -2 q2 + 0.15 asks less), so the leader's limits are those:
// a solver that respects the limits never drives a follower past its own.
TEST(Mimic, AFollowersOwnLimitsNarrowItsLeaders) {
  const Model model = Model::fromUrdfString(robot(true, mimic("j2", "4", "0.1")), {}, "mimic.urdf");
  const JointLimits& j2 = model.limits(model.jointIndex("j2"));
  EXPECT_DOUBLE_EQ(j2.lower, -0.525);
  EXPECT_DOUBLE_EQ(j2.upper, 0.475);
  EXPECT_DOUBLE_EQ(j2.velocity, 0.25);
  // Mirrored (a negative multiplier swaps the ends) and untouched where the follower allows more than the leader.
  const Model mirrored = Model::fromUrdfString(robot(true, mimic("j2", "-4", "0.1")), {}, "mimic.urdf");
  EXPECT_DOUBLE_EQ(mirrored.limits(mirrored.jointIndex("j2")).lower, -0.475);
  EXPECT_DOUBLE_EQ(mirrored.limits(mirrored.jointIndex("j2")).upper, 0.525);
  const Model loose = Model::fromUrdfString(robot(true));
  EXPECT_EQ(loose.limits(loose.jointIndex("j2")).lower, -2.0);
  EXPECT_EQ(loose.limits(loose.jointIndex("j2")).upper, 2.0);
  EXPECT_EQ(loose.limits(loose.jointIndex("j2")).velocity, 1.0);
  expectRefused(robot(true, mimic("j2", "1", "5")), Code::kInvalidLimits,
                "mimic.urdf: joint 'j3' mimics 'j2' as 1 q + 5: its limits [-2, 2] leave 'j2' no value within its "
                "limits [-2, 2]");
}

TEST(Mimic, AFollowerIsNamedAsSuchWhereAJointIsAskedFor) {
  const Model model = Model::fromUrdfString(robot(true), {}, "mimic.urdf");
  try {
    model.jointIndex("j3");
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_EQ(e.code(), Code::kUnknownJoint);
    EXPECT_EQ(std::string(e.what()),
              "mimic.urdf: joint 'j3' mimics joint 'j2' and has no value of its own: name that joint");
  }
}

// A pendulum of two links about x: the second joint mimics the first (0.5 q1 + 0.2). The ODE plant drives the
// follower with its leader: at rest the weight the tip's sensor reads, in the tip's frame, lies along gravity
// turned by q1 + 0.5 q1 + 0.2.
TEST(Mimic, ThePlantDrivesTheFollowerWithItsLeader) {
  const std::string mass =
      "<inertial><mass value='0.5'/><inertia ixx='1e-3' iyy='1e-3' izz='1e-3' ixy='0' ixz='0' iyz='0'/></inertial>";
  const auto body = [&](const std::string& name) { return "<link name='" + name + "'>" + mass + "</link>"; };
  const auto hinge = [](const std::string& name, const std::string& parent, const std::string& child,
                        const std::string& extra) {
    return "<joint name='" + name + "' type='revolute'><parent link='" + parent + "'/><child link='" + child +
           "'/><origin xyz='0 0.1 0'/><axis xyz='1 0 0'/><limit lower='-2' upper='2' effort='50' velocity='3'/>" +
           extra + "</joint>";
  };
  const Model model =
      Model::fromUrdfString("<robot name='pendulum'><link name='base'/>" + body("l1") + body("l2") + body("tip") +
                            hinge("j1", "base", "l1", "") + hinge("j2", "l1", "l2", mimic("j1", "0.5", "0.2")) +
                            "<joint name='tip_joint' type='fixed'><parent link='l2'/><child link='tip'/><origin xyz='0 "
                            "0.1 0'/></joint></robot>");
  ASSERT_EQ(model.nq(), 1);
  sim::PlantConfig config;
  config.initial_q = Eigen::VectorXd::Zero(1);
  config.sensors.push_back({"tip"});
  sim::Plant plant(model, config);
  const sim::Command command{Eigen::VectorXd::Constant(1, 0.6), {}};
  for (int k = 0; k < 3000; ++k) plant.step(command);
  const sim::State& state = plant.state();
  EXPECT_NEAR(state.q[0], 0.6, 1e-3);
  const double follower_angle = 0.5 * 0.6 + 0.2;
  const Eigen::Matrix3d tip = Eigen::AngleAxisd(0.6 + follower_angle, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Vector3d gravity_in_tip = tip.transpose() * Eigen::Vector3d(0, 0, -1);
  const Eigen::Vector3d weight = state.sensors[0].force_sensor;
  ASSERT_GT(weight.norm(), 1.0);
  EXPECT_GT(std::abs(weight.normalized().dot(gravity_in_tip)), 1 - 1e-4) << weight.transpose();
}

}  // namespace
}  // namespace handarm::model
