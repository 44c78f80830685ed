// The force loop of memo Fig. 4 (§4.5): e_F = F_d − F through the compliance K_F into the task
// reference. On an ideal positioner against a spring (the memo's "ideal system" with a stiffness model
// of the environment), and on the planar robot of docs/models.md §4 pushing on the wall at x = 1.05 (Fig. 9).
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "hand_arm_fixtures.hpp"
#include "handarm/ik/force_loop.hpp"
#include "handarm/ik/kinematic_loop.hpp"
#include "handarm/model/kinematics.hpp"

namespace handarm::ik {
namespace {

constexpr double kStiffness = 1e4;  // N/m, docs/models.md §4
const SpringWall kWall(Eigen::Vector3d(1.05, 0, 0), -Eigen::Vector3d::UnitX(), kStiffness);
const Eigen::Vector3d kDesiredForce(-5, 0, 0);  // on the robot: it pushes +x into the wall

// An ideal positioner (x follows the reference within one period) starting in free space at x_d.
Eigen::Vector3d settle(ForceLoop& loop, const Eigen::Vector3d& x_d, int steps) {
  Eigen::Vector3d x = x_d;
  for (int n = 0; n < steps; ++n) {
    loop.update(kDesiredForce, kWall.force(x));
    Target target;
    target.pose.translation() = x_d;
    loop.apply(target);
    x = target.pose.translation();
  }
  return kWall.force(x);
}

TEST(ForceLoop, IntegralLawReachesTheDesiredForceFromFreeSpace) {
  ForceLoopOptions options;
  options.compliance = Eigen::Vector3d(0.01, 0.01, 0.01);  // m/(N s): approach at 0.05 m/s
  options.period = 0.005;
  ForceLoop loop(options);
  const Eigen::Vector3d force = settle(loop, Eigen::Vector3d(0.83, 0.12, 0), 2000);
  std::printf("[ force ] integral law, ideal positioner: F = (%.6f, %.1e, %.1e) N after 10 s, F_d = (-5, 0, 0)\n",
              force.x(), force.y(), force.z());
  EXPECT_NEAR(force.x(), -5.0, 1e-9);
  EXPECT_EQ(force.y(), 0.0);
  EXPECT_NEAR(loop.forceError().norm(), 0.0, 1e-9);
}

// The literal reading x_ref = x_d + K_F e_F leaves the static error of a series spring pair.
TEST(ForceLoop, ProportionalLawLeavesTheSeriesSpringError) {
  ForceLoopOptions options;
  options.law = ForceLoopOptions::Law::kProportional;
  options.compliance = Eigen::Vector3d(5e-5, 0, 0);  // m/N, k K_F = 0.5
  ForceLoop loop(options);
  const Eigen::Vector3d force = settle(loop, Eigen::Vector3d(1.05, 0, 0), 200);  // x_d on the surface
  const double k_kf = kStiffness * 5e-5;
  EXPECT_NEAR(force.x(), -5.0 * k_kf / (1 + k_kf), 1e-9);
  std::printf("[ force ] proportional law, x_d on the surface: F = %.4f N (= F_d k K_F / (1 + k K_F))\n", force.x());
}

TEST(ForceLoop, BadOptionsAndInputAreRejected) {
  ForceLoopOptions options;
  options.compliance = Eigen::Vector3d(0.01, -1, 0);
  try {
    ForceLoop{options};
    FAIL() << "no exception";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("compliance[1] = -1"), std::string::npos);
  }
  options.compliance.setZero();
  options.period = 0;
  EXPECT_THROW(ForceLoop{options}, std::invalid_argument);
  ForceLoop loop;
  EXPECT_THROW(loop.update(Eigen::Vector3d(std::nan(""), 0, 0), Eigen::Vector3d::Zero()), std::invalid_argument);
}

// Fig. 9: "no motion specifications at the task level: only the requirement to exert a force along the
// negative x direction; a rigid surface is positioned at x = 1.05. … joints 3 and 4 start the motion,
// and when one of them reaches the joint limit, the arm begins to move until contact with the surface
// is detected. Finally, during the force application phase, joints 3 and 4 are restored".
TEST(ForceLoop, PlanarRobotPushesOnTheWallFingerFirstThenArm) {
  const model::Model model = test::planarRobot();
  const PositionTask task(model, "tip");
  Eigen::VectorXd q0(4);
  q0 << M_PI / 4, -M_PI / 2, M_PI / 3, M_PI / 3;
  model::Data data(model);
  model::forwardKinematics(model, data, q0);
  Eigen::Isometry3d start = Eigen::Isometry3d::Identity();
  start.translation() = data.oMf[task.frame()].translation();

  HandArmControllerOptions options;
  options.schedule.behaviour = Behaviour::kHandFirstThenArm;
  options.redundancy.restoring_gain = Eigen::Vector2d(2.0, 2.0);
  options.redundancy.limit_velocity = true;
  // q_Fd: not q0's (60°, 60°). With the finger at q0 its tip sits 0.173 m across link 2, so the tip
  // reaches at most √(1² + 0.173²) = 1.015 m from the base and never the wall at x = 1.05; the memo's
  // "restored to the desired initial position" needs a straighter finger there.
  const Eigen::Vector2d finger_reference(20 * M_PI / 180, 20 * M_PI / 180);
  options.redundancy.hand_reference = finger_reference;
  HandArmController controller(model, task, JointPartition(model, "arm", "finger"), options);
  ForceLoopOptions force_options;
  force_options.compliance = Eigen::Vector3d(0.01, 0, 0);
  ForceLoop force_loop(force_options);
  KinematicLoopOptions loop;
  loop.duration = 10.0;
  loop.force_loop = &force_loop;
  loop.environment = &kWall;
  loop.desired_force = kDesiredForce;
  loop.force_ramp_time = 1.0;
  const KinematicRun run = runKinematicLoop(controller, QuinticTrajectory(start, start, 1.0, 3), q0, loop);

  ASSERT_EQ(run.switches.size(), 1u);
  double contact_time = -1;
  for (const KinematicSample& sample : run.samples) {
    if (contact_time < 0 && sample.force.x() < 0) contact_time = sample.time;
  }
  const KinematicSample& last = run.samples.back();
  double worst_error = 0;
  for (const KinematicSample& sample : run.samples) worst_error = std::max(worst_error, sample.position_error);
  const double finger_offset = (last.q.tail<2>() - finger_reference).cwiseAbs().maxCoeff();
  std::printf(
      "[ fig 9 ] hand -> arm at t = %.3f s (%s, joint %d), contact at t = %.3f s, F(10 s) = %.4f N, finger "
      "offset from q_Fd %.2e rad, max |x_ref - x| %.3f mm\n",
      run.switches.front().time, switchReasonName(run.switches.front().reason), run.switches.front().joint + 1,
      contact_time, last.force.x(), finger_offset, worst_error * 1e3);
  EXPECT_GT(contact_time, run.switches.front().time);  // the finger alone cannot reach the wall
  EXPECT_NEAR(last.force.x(), -5.0, 1e-3);
  EXPECT_NEAR(last.force.y(), 0.0, 1e-12);
  EXPECT_LT(finger_offset, 1e-3);  // restored
  for (const KinematicSample& sample : run.samples) {
    if (sample.time > run.switches.front().time) break;
    ASSERT_EQ(sample.q.head<2>(), q0.head<2>()) << "the arm moved before the switch, t = " << sample.time;
  }
}

}  // namespace
}  // namespace handarm::ik
