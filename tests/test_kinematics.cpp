// Forward kinematics and Jacobians of every robot in configs/robots: against finite differences,
// against the DH tables of docs/models.md and the papers, against KDL, and without heap allocation.
#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>

#include "handarm/model/kinematics.hpp"
#include "test_support.hpp"

namespace handarm::model {
namespace {

using test::randomConfiguration;
using test::robotPath;

struct DhRow {
  double a, alpha, d, theta_offset;
};

// Standard DH: T_i = Rz(θi) Tz(di) Tx(ai) Rx(αi).
Eigen::Isometry3d dhForward(const std::vector<DhRow>& table, const Eigen::VectorXd& q) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (size_t i = 0; i < table.size(); ++i) {
    t = t * Eigen::AngleAxisd(q[i] + table[i].theta_offset, Eigen::Vector3d::UnitZ()) *
        Eigen::Translation3d(table[i].a, 0, table[i].d) * Eigen::AngleAxisd(table[i].alpha, Eigen::Vector3d::UnitX());
  }
  return t;
}

const std::vector<DhRow> kPumaDh = {{0, M_PI / 2, 0.67183, 0}, {0.4318, 0, 0, 0},    {0.0203, -M_PI / 2, 0.15005, 0},
                                    {0, M_PI / 2, 0.4318, 0},  {0, -M_PI / 2, 0, 0}, {0, 0, 0, 0}};
// The finger paper's Table I (a in m), the last link 24 mm as printed.
const std::vector<DhRow> kShadowDh = {{0, -M_PI / 2, 0, 0}, {0.045, 0, 0, 0}, {0.025, 0, 0, 0}, {0.024, 0, 0, 0}};

Eigen::Vector3d framePosition(const Model& model, Data& data, int frame, const Eigen::Vector3d& point,
                              const Eigen::VectorXd& q) {
  forwardKinematics(model, data, q);
  return data.oMf[frame] * point;
}

Eigen::Matrix3d frameRotation(const Model& model, Data& data, int frame, const Eigen::VectorXd& q) {
  forwardKinematics(model, data, q);
  return data.oMf[frame].linear();
}

// Central differences: linear rows from the point's position, angular rows from the rotation
// change log(R(q+h) R(q−h)ᵀ) / 2h, both in the base frame.
Matrix6Xd numericJacobian(const Model& model, int frame, const Eigen::Vector3d& point, const Eigen::VectorXd& q) {
  const double h = 1e-6;
  Data data(model);
  Matrix6Xd jacobian(6, model.nq());
  for (int j = 0; j < model.nq(); ++j) {
    Eigen::VectorXd plus = q, minus = q;
    plus[j] += h;
    minus[j] -= h;
    jacobian.col(j).head<3>() =
        (framePosition(model, data, frame, point, plus) - framePosition(model, data, frame, point, minus)) / (2 * h);
    const Eigen::AngleAxisd turn(frameRotation(model, data, frame, plus) *
                                 frameRotation(model, data, frame, minus).transpose());
    jacobian.col(j).tail<3>() = turn.axis() * turn.angle() / (2 * h);
  }
  return jacobian;
}

class EveryRobot : public ::testing::TestWithParam<const char*> {};

TEST_P(EveryRobot, JacobiansMatchCentralDifferencesAtRandomConfigurations) {
  const Model model = Model::fromUrdfFile(robotPath(GetParam()));
  Data data(model);
  Matrix6Xd jacobian(6, model.nq());
  Eigen::Matrix3Xd position_jacobian(3, model.nq());
  std::mt19937 rng(20261213);
  std::uniform_real_distribution<double> offset(-0.05, 0.05);
  for (int sample = 0; sample < 200; ++sample) {
    const Eigen::VectorXd q = randomConfiguration(model, rng);
    const Eigen::Vector3d point(offset(rng), offset(rng), offset(rng));
    forwardKinematics(model, data, q);
    for (int frame = 1; frame < model.nframes(); ++frame) {
      frameJacobian(model, data, frame, point, jacobian);
      framePositionJacobian(model, data, frame, point, position_jacobian);
      const Matrix6Xd expected = numericJacobian(model, frame, point, q);
      forwardKinematics(model, data, q);
      ASSERT_LT((jacobian - expected).cwiseAbs().maxCoeff(), 1e-6)
          << GetParam() << " frame " << model.frame(frame).name << " at q = " << q.transpose();
      ASSERT_EQ(position_jacobian, jacobian.topRows<3>());
    }
  }
}

TEST_P(EveryRobot, ForwardKinematicsAndJacobiansAllocateNothing) {
  const Model model = Model::fromUrdfFile(robotPath(GetParam()));
  Data data(model);
  Matrix6Xd jacobian(6, model.nq());
  std::mt19937 rng(7);
  const Eigen::VectorXd q = randomConfiguration(model, rng);
  const int tip = model.nframes() - 1;
  const std::size_t before = test::allocationCount();
  for (int i = 0; i < 100; ++i) {
    forwardKinematics(model, data, q);
    frameJacobian(model, data, tip, Eigen::Vector3d(0.01, 0, 0), jacobian);
    forwardKinematics(model, data, q, tip);
  }
  EXPECT_EQ(test::allocationCount() - before, 0u);
}

// The FK of one frame's chain gives every frame on it bit for bit what the full FK gives, and the
// frame's Jacobian with it; frames off the chain are left as they were.
TEST_P(EveryRobot, ChainForwardKinematicsEqualsTheFullOneOnThePathToTheFrame) {
  const Model model = Model::fromUrdfFile(robotPath(GetParam()));
  Data full(model), chain(model);
  Matrix6Xd expected(6, model.nq()), jacobian(6, model.nq());
  std::mt19937 rng(11);
  const Eigen::VectorXd stale = randomConfiguration(model, rng);
  for (int sample = 0; sample < 20; ++sample) {
    const Eigen::VectorXd q = randomConfiguration(model, rng);
    forwardKinematics(model, full, q);
    for (int frame = 0; frame < model.nframes(); ++frame) {
      forwardKinematics(model, chain, stale);
      forwardKinematics(model, chain, q, frame);
      const std::vector<int>& path = model.pathTo(frame);
      ASSERT_EQ(path.front(), 0);
      ASSERT_EQ(path.back(), frame);
      for (const int f : path) ASSERT_TRUE(chain.oMf[f].isApprox(full.oMf[f], 0.0)) << model.frame(f).name;
      frameJacobian(model, full, frame, expected);
      frameJacobian(model, chain, frame, jacobian);
      ASSERT_EQ(jacobian, expected) << model.frame(frame).name;
    }
  }
  const int tip = model.nframes() - 1;
  const std::vector<int>& path = model.pathTo(tip);
  Data untouched(model);
  forwardKinematics(model, untouched, stale);
  forwardKinematics(model, chain, stale);
  forwardKinematics(model, chain, randomConfiguration(model, rng), tip);
  for (int f = 0; f < model.nframes(); ++f) {
    if (std::find(path.begin(), path.end(), f) == path.end()) {
      EXPECT_TRUE(chain.oMf[f].isApprox(untouched.oMf[f], 0.0));
    }
  }
}

TEST_P(EveryRobot, FramesComeAfterTheirParentsAndEveryJointIsBounded) {
  const Model model = Model::fromUrdfFile(robotPath(GetParam()));
  for (int f = 1; f < model.nframes(); ++f) EXPECT_LT(model.frame(f).parent, f);
  for (int i = 0; i < model.nq(); ++i) {
    EXPECT_LT(model.limits(i).lower, model.limits(i).upper) << model.jointName(i);
    EXPECT_TRUE(std::isfinite(model.limits(i).velocity)) << model.jointName(i);
    EXPECT_TRUE(std::isfinite(model.limits(i).effort)) << model.jointName(i);
    EXPECT_TRUE(model.frame(model.jointFrame(i)).has_inertial) << model.jointName(i);
    EXPECT_GT(model.frame(model.jointFrame(i)).inertial.mass, 0.0) << model.jointName(i);
  }
}

INSTANTIATE_TEST_SUITE_P(Robots, EveryRobot,
                         ::testing::Values("planar4.urdf", "puma560.urdf", "salisbury_hand.urdf",
                                           "puma560_salisbury.urdf", "shadow_index.urdf", "puma560_finger.urdf"));

Eigen::VectorXd vec(std::initializer_list<double> values) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(values.size()));
  int i = 0;
  for (const double x : values) v[i++] = x;
  return v;
}

TEST(Puma560, ForwardKinematicsMatchesTheKnownAnswersOfModelsMd) {
  const Model model = Model::fromUrdfFile(robotPath("puma560.urdf"));
  Data data(model);
  const int wrist = model.frameIndex("link6");
  const struct {
    Eigen::VectorXd q;
    Eigen::Vector3d position;
    double tolerance;  // qz, qr, qs are exact sums of the DH lengths; qn is printed to 5 decimals (per coordinate)
  } cases[] = {
      {vec({0, 0, 0, 0, 0, 0}), {0.4521, -0.15005, 1.10363}, 1e-9},
      {vec({0, M_PI / 2, -M_PI / 2, 0, 0, 0}), {0.0203, -0.15005, 1.53543}, 1e-9},
      {vec({0, 0, -M_PI / 2, 0, 0, 0}), {0.8636, -0.15005, 0.65153}, 1e-9},
      {vec({0, M_PI / 4, M_PI, 0, M_PI / 4, 0}), {0.59630, -0.15005, 0.65748}, 1e-5},
  };
  for (const auto& c : cases) {
    forwardKinematics(model, data, c.q);
    EXPECT_LT((data.oMf[wrist].translation() - c.position).norm(), c.tolerance) << "q = " << c.q.transpose();
  }
}

TEST(Puma560, ForwardKinematicsEqualsKdlDhChainAtRandomConfigurations) {
  const Model model = Model::fromUrdfFile(robotPath("puma560.urdf"));
  Data data(model);
  KDL::Chain chain;
  for (const DhRow& row : kPumaDh) {
    chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ), KDL::Frame::DH(row.a, row.alpha, row.d, 0)));
  }
  KDL::ChainFkSolverPos_recursive kdl_fk(chain);
  const int wrist = model.frameIndex("link6");
  std::mt19937 rng(1000);
  for (int sample = 0; sample < 1000; ++sample) {
    const Eigen::VectorXd q = randomConfiguration(model, rng);
    KDL::JntArray kdl_q(6);
    kdl_q.data = q;
    KDL::Frame kdl_pose;
    ASSERT_GE(kdl_fk.JntToCart(kdl_q, kdl_pose), 0);
    forwardKinematics(model, data, q);
    const Eigen::Isometry3d& ours = data.oMf[wrist];
    for (int r = 0; r < 3; ++r) {
      ASSERT_NEAR(ours.translation()[r], kdl_pose.p[r], 1e-12) << q.transpose();
      for (int c = 0; c < 3; ++c) ASSERT_NEAR(ours.linear()(r, c), kdl_pose.M(r, c), 1e-12) << q.transpose();
    }
  }
}

// Every kind of joint the kinematics has a path for, which the robots of configs/robots (all about +z) do not
// exercise: revolute about x and -y, a skew revolute axis, a continuous joint about -z, prismatic joints along z and
// along a skew axis, rotated and translated origins, a fixed frame and a branch. The poses equal the composition of
// Eigen transforms (parent · origin · joint motion), the Jacobians central differences, and the FK of one frame's
// chain the full FK on that chain.
TEST(EveryJointKind, PosesEqualEigensCompositionAndJacobiansCentralDifferences) {
  const std::string limit = R"(<limit lower="-3" upper="3" effort="1" velocity="1"/>)";
  const auto joint = [&](const std::string& name, const std::string& type, const std::string& parent,
                         const std::string& child, const std::string& xyz, const std::string& rpy,
                         const std::string& axis) {
    return "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent + "\"/><child link=\"" +
           child + "\"/><origin xyz=\"" + xyz + "\" rpy=\"" + rpy + "\"/>" +
           (axis.empty() ? "" : "<axis xyz=\"" + axis + "\"/>") +
           (type == "revolute" || type == "prismatic" ? limit : "") + "</joint>";
  };
  std::string urdf = R"(<robot name="joints"><link name="base"/>)";
  for (const char* link : {"a", "b", "c", "d", "e", "f", "g", "h"})
    urdf += "<link name=\"" + std::string(link) + "\"/>";
  urdf += joint("j1", "revolute", "base", "a", "0.1 -0.2 0.3", "0.3 -0.2 0.1", "1 0 0") +
          joint("j2", "revolute", "a", "b", "0.2 0 0", "0 0 0", "0 -1 0") +
          joint("j3", "prismatic", "b", "c", "0 0.1 0", "1.5707963267948966 0 0.4", "0 0 1") +
          joint("j4", "revolute", "c", "d", "0.05 0.02 0.01", "0.1 0.2 0.3", "0.3 0.4 0.5") +
          joint("j5", "continuous", "d", "e", "0.05 0 0", "0 0.7 0", "0 0 -1") +
          joint("j6", "prismatic", "e", "f", "0 0 0.1", "0 0 0", "0.6 0 0.8") +
          joint("j7", "fixed", "f", "g", "0.01 0.02 0.03", "0.5 0.6 0.7", "") +
          joint("j8", "revolute", "a", "h", "0 0 0.2", "0 0 0", "-1 0 0") + "</robot>";
  const Model model = Model::fromUrdfString(urdf);
  ASSERT_EQ(model.nq(), 7);
  Data data(model), chain(model);
  Matrix6Xd jacobian(6, model.nq()), chain_jacobian(6, model.nq());
  std::mt19937 rng(16);
  for (int sample = 0; sample < 50; ++sample) {
    const Eigen::VectorXd q = randomConfiguration(model, rng);
    forwardKinematics(model, data, q);
    std::vector<Eigen::Isometry3d> expected(static_cast<size_t>(model.nframes()), Eigen::Isometry3d::Identity());
    for (int f = 1; f < model.nframes(); ++f) {
      const Frame& frame = model.frame(f);
      Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
      if (frame.joint_type == JointType::kPrismatic) motion.translate(frame.axis * q[frame.q_index]);
      if (frame.joint_type == JointType::kRevolute || frame.joint_type == JointType::kContinuous)
        motion.rotate(Eigen::AngleAxisd(q[frame.q_index], frame.axis));
      expected[static_cast<size_t>(f)] = expected[static_cast<size_t>(frame.parent)] * frame.origin * motion;
      EXPECT_LT((data.oMf[f].matrix() - expected[static_cast<size_t>(f)].matrix()).cwiseAbs().maxCoeff(), 1e-14)
          << frame.name << " at q = " << q.transpose();
    }
    for (int f = 1; f < model.nframes(); ++f) {
      const Eigen::Vector3d point(0.01, -0.02, 0.03);
      frameJacobian(model, data, f, point, jacobian);
      const Matrix6Xd numeric = numericJacobian(model, f, point, q);
      forwardKinematics(model, data, q);
      EXPECT_LT((jacobian - numeric).cwiseAbs().maxCoeff(), 1e-6) << model.frame(f).name << " at q = " << q.transpose();
      forwardKinematics(model, chain, q, f);
      for (const int k : model.pathTo(f)) EXPECT_TRUE(chain.oMf[k].isApprox(data.oMf[k], 0.0)) << model.frame(k).name;
      frameJacobian(model, chain, f, point, chain_jacobian);
      EXPECT_EQ(chain_jacobian, jacobian) << model.frame(f).name;
    }
  }
}

// A continuous joint turns through any angle: the joint rotation equals Eigen's AngleAxis (libm's sin and cos)
// in every quadrant, at the multiples of pi/4 and far from zero, for a coordinate axis and a skew one.
TEST(ContinuousJoint, RotationEqualsAngleAxisAtAnyAngle) {
  for (const Eigen::Vector3d& axis : {Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(1.0 / 3, 2.0 / 3, -2.0 / 3)}) {
    ModelBuilder builder("wheel", "wheel.urdf");
    Frame base;
    base.name = "base";
    builder.addFrame(base);
    Frame wheel;
    wheel.name = "wheel";
    wheel.parent = 0;
    wheel.joint_name = "spin";
    wheel.joint_type = JointType::kContinuous;
    wheel.axis = axis;
    builder.addFrame(wheel);
    const Model model = builder.build();
    Data data(model);
    std::vector<double> angles{0.0, 1.0, -2.5, 100.0, 1e4, 524287.9, 524288.0, -6e5, 1e9, -3e15};
    for (int k = -8; k <= 8; ++k) angles.push_back(k * M_PI / 4);
    for (const double angle : angles) {
      forwardKinematics(model, data, Eigen::VectorXd::Constant(1, angle));
      const Eigen::Matrix3d expected = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
      EXPECT_LT((data.oMf[1].linear() - expected).cwiseAbs().maxCoeff(), 1e-15) << "angle " << angle;
    }
  }
}

TEST(Puma560, FlangeSitsOnTheToolAxis56MillimetresBeyondTheWristCentre) {
  const Model model = Model::fromUrdfFile(robotPath("puma560.urdf"));
  Data data(model);
  std::mt19937 rng(3);
  forwardKinematics(model, data, randomConfiguration(model, rng));
  const Eigen::Isometry3d& wrist = data.oMf[model.frameIndex("link6")];
  const Eigen::Isometry3d& flange = data.oMf[model.frameIndex("flange")];
  EXPECT_LT((flange.translation() - (wrist * Eigen::Vector3d(0, 0, 0.05625))).norm(), 1e-12);
}

TEST(ShadowIndex, UrdfForwardKinematicsEqualsTableOneDhAtRandomConfigurations) {
  const Model model = Model::fromUrdfFile(robotPath("shadow_index.urdf"));
  Data data(model);
  const int tip = model.frameIndex("fftip");
  std::mt19937 rng(11);
  for (int sample = 0; sample < 500; ++sample) {
    // The paper's solves leave the joint limits (q1 = −3 rad), so compare over the whole circle.
    const Eigen::Vector4d q = Eigen::Vector4d::Random() * M_PI;
    forwardKinematics(model, data, q);
    const Eigen::Isometry3d expected = dhForward(kShadowDh, q);
    ASSERT_LT((data.oMf[tip].translation() - expected.translation()).norm(), 1e-12) << q.transpose();
    ASSERT_LT((data.oMf[tip].linear() - expected.linear()).norm(), 1e-12) << q.transpose();
  }
}

TEST(SalisburyHand, StraightFingersPointAlongThePalmNormalWithTheTipAt86Point7Millimetres) {
  const Model model = Model::fromUrdfFile(robotPath("salisbury_hand.urdf"));
  ASSERT_EQ(model.nq(), 9);
  Data data(model);
  forwardKinematics(model, data, Eigen::VectorXd::Zero(9));
  for (const char* finger : {"f1_", "f2_", "thumb_"}) {
    const Eigen::Vector3d base = data.oMf[model.frameIndex(std::string(finger) + "link1")].translation();
    const Eigen::Vector3d tip = data.oMf[model.frameIndex(std::string(finger) + "tip")].translation();
    EXPECT_LT((tip - base - Eigen::Vector3d(0, 0, 0.0867)).norm(), 1e-4) << finger;
  }
}

TEST(PumaSalisbury, HasFifteenJointsArmFirstThenTheThreeFingers) {
  const Model model = Model::fromUrdfFile(robotPath("puma560_salisbury.urdf"));
  ASSERT_EQ(model.nq(), 15);
  const char* expected[] = {"joint1",    "joint2",    "joint3",       "joint4",       "joint5",
                            "joint6",    "f1_joint1", "f1_joint2",    "f1_joint3",    "f2_joint1",
                            "f2_joint2", "f2_joint3", "thumb_joint1", "thumb_joint2", "thumb_joint3"};
  for (int i = 0; i < 15; ++i) EXPECT_EQ(model.jointName(i), expected[i]);
  EXPECT_EQ(model.chainJoints("base_link", "flange"), (std::vector<int>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(model.chainJoints("palm", "thumb_tip"), (std::vector<int>{12, 13, 14}));
  EXPECT_EQ(model.chainJoints("base_link", "f2_tip"), (std::vector<int>{0, 1, 2, 3, 4, 5, 9, 10, 11}));
}

TEST(Planar4, TipAtTheInitialPoseOfModelsMdSection4) {
  const Model model = Model::fromUrdfFile(robotPath("planar4.urdf"));
  Data data(model);
  const double deg = M_PI / 180;
  forwardKinematics(model, data, vec({45 * deg, -90 * deg, 60 * deg, 60 * deg}));
  const Eigen::Vector3d tip = data.oMf[model.frameIndex("tip")].translation();
  EXPECT_NEAR(tip.x(), 0.8296, 1e-4);
  EXPECT_NEAR(tip.y(), 0.1225, 1e-4);
  EXPECT_NEAR(tip.z(), 0.0, 1e-12);
}

}  // namespace
}  // namespace handarm::model
