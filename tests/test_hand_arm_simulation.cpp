// The memo's §5 simulation (Figs. 7, 8) of the planar 2+2 robot with the parameters of docs/models.md §4,
// integrated kinematically (T = 5 ms, no physics): q0 = (45°, −90°, 60°, 60°), the tip on the straight
// line (0.8296, 0.1225) → (0.8296, 0.4225) m in 4 s with a quintic time law, then held for 2 s; λ per
// step from eq. 11, K_E = I.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "hand_arm_fixtures.hpp"
#include "handarm/ik/kinematic_loop.hpp"
#include "handarm/model/kinematics.hpp"

namespace handarm::ik {
namespace {

constexpr double kDegree = M_PI / 180.0;
constexpr double kMotionTime = 4.0;
constexpr double kRunTime = 6.0;

class PlanarFigure8 : public ::testing::Test {
 protected:
  PlanarFigure8() : model_(test::planarRobot()), task_(model_, "tip"), q0_(4) {
    q0_ << 45 * kDegree, -90 * kDegree, 60 * kDegree, 60 * kDegree;
    model::Data data(model_);
    model::forwardKinematics(model_, data, q0_);
    start_ = Eigen::Isometry3d::Identity();
    start_.translation() = data.oMf[task_.frame()].translation();
    end_ = start_;
    end_.translation().y() += 0.3;
  }

  KinematicRun run(Behaviour behaviour, bool latch) {
    HandArmControllerOptions options;
    options.period = 0.005;
    options.schedule.behaviour = behaviour;
    options.schedule.latch = latch;
    options.schedule.max_error = 0.005;                             // ‖e‖_max (m)
    options.redundancy.restoring_gain = Eigen::Vector2d(2.0, 2.0);  // K of eq. 19 (1/s)
    options.redundancy.limit_velocity = true;
    HandArmController controller(model_, task_, JointPartition(model_, "arm", "finger"), options);
    const QuinticTrajectory line(start_, end_, kMotionTime, 3);
    KinematicLoopOptions loop;
    loop.duration = kRunTime;
    return runKinematicLoop(controller, line, q0_, loop);
  }

  static double maxError(const KinematicRun& run) {
    double worst = 0;
    for (const KinematicSample& sample : run.samples) worst = std::max(worst, sample.position_error);
    return worst;
  }

  const model::Model model_;
  const PositionTask task_;
  Eigen::VectorXd q0_;
  Eigen::Isometry3d start_, end_;
};

TEST_F(PlanarFigure8, StartsWhereMODELSSays) {
  EXPECT_NEAR(start_.translation().x(), 0.8296, 1e-4);
  EXPECT_NEAR(start_.translation().y(), 0.1225, 1e-4);
}

// Fig. 7 against Fig. 8: "the tracking errors obtained with the original and the modified scheme are of
// the same order of magnitude (< 2 mm)".
TEST_F(PlanarFigure8, BasicAndModifiedSchemesTrackWithinTwoMillimetres) {
  const double basic = maxError(run(Behaviour::kFree, true));
  const double modified = maxError(run(Behaviour::kHandFirstThenArm, true));
  std::printf("[ tracking ] max |e|: basic scheme (Fig. 7) %.3f mm, hand first then arm (Fig. 8) %.3f mm\n",
              basic * 1e3, modified * 1e3);
  EXPECT_LT(basic, 2e-3);
  EXPECT_LT(modified, 2e-3);
  EXPECT_LT(std::max(basic, modified) / std::min(basic, modified), 10.0);
}

// Fig. 8: only joints 3, 4 move at first; joints 1, 2 start when a condition of eq. 20 fails; then 3 and
// 4 return to their initial position while 1 and 2 carry the task.
TEST_F(PlanarFigure8, HandFirstThenArmReproducesFigure8) {
  const KinematicRun result = run(Behaviour::kHandFirstThenArm, true);
  ASSERT_EQ(result.switches.size(), 1u);
  const ScheduleSwitch& handover = result.switches.front();
  EXPECT_EQ(handover.to, Phase::kArm);
  EXPECT_GT(handover.time, 0.0);
  EXPECT_LT(handover.time, kMotionTime);

  double finger_travel = 0, arm_travel = 0;
  const KinematicSample* at_switch = nullptr;
  for (const KinematicSample& sample : result.samples) {
    if (sample.time <= handover.time) {
      EXPECT_EQ(sample.q[0], q0_[0]) << "joint 1 moved at t = " << sample.time;  // exactly still
      EXPECT_EQ(sample.q[1], q0_[1]) << "joint 2 moved at t = " << sample.time;
      finger_travel = std::max(finger_travel, (sample.q.tail<2>() - q0_.tail<2>()).cwiseAbs().maxCoeff());
    }
    if (sample.time == handover.time) at_switch = &sample;
    arm_travel = std::max(arm_travel, (sample.q.head<2>() - q0_.head<2>()).cwiseAbs().maxCoeff());
  }
  ASSERT_NE(at_switch, nullptr);
  // The condition of eq. 20 that failed: a finger joint on its threshold (0.9 of the range:
  // q3 ∈ (−81°, 81°), q4 ∈ (6°, 114°)) or the error above ‖e‖_max.
  const Eigen::Vector2d low(-81 * kDegree, 6 * kDegree), high(81 * kDegree, 114 * kDegree);
  const Eigen::Vector2d finger = at_switch->q.tail<2>();
  const bool threshold_broken = (finger.array() <= low.array()).any() || (finger.array() >= high.array()).any();
  const bool error_broken = at_switch->position_error >= 0.005;
  std::printf("[ switch ] hand -> arm at t = %.3f s (%s, joint %d): q3 = %.2f deg, q4 = %.2f deg, |e| = %.3f mm\n",
              handover.time, switchReasonName(handover.reason), handover.joint + 1, finger[0] / kDegree,
              finger[1] / kDegree, at_switch->position_error * 1e3);
  EXPECT_TRUE(threshold_broken || error_broken);
  EXPECT_GT(finger_travel, 10 * kDegree);  // the finger did the first part of the motion
  EXPECT_GT(arm_travel, 10 * kDegree);     // and the arm the rest

  const KinematicSample& last = result.samples.back();
  const double finger_offset = (last.q.tail<2>() - q0_.tail<2>()).cwiseAbs().maxCoeff();
  std::printf(
      "[ fig 8 ] finger travel before the switch %.1f deg, arm travel %.1f deg, finger offset from q0 at "
      "t = %.0f s: %.2e rad\n",
      finger_travel / kDegree, arm_travel / kDegree, last.time, finger_offset);
  EXPECT_LT(finger_offset, 1e-3);  // joints 3, 4 back at their initial position
  // After the switch the finger's own velocity is the restoring term alone: K (q_Fd − q_F).
  for (const KinematicSample& sample : result.samples) {
    if (sample.time <= handover.time || sample.velocity_scale < 1) continue;
    const Eigen::Vector2d restoring = 2.0 * (q0_.tail<2>() - sample.q.tail<2>());
    ASSERT_LE((sample.qdot.tail<2>() - restoring).norm(), 1e-12) << "t = " << sample.time;
  }
}

// The finding: eqs. 20-22 read literally (no latch) give α1 = 1 again as soon as the finger is
// back inside its thresholds, so the finger hovers at the threshold and is never restored.
TEST_F(PlanarFigure8, LiteralEquationsLeaveTheFingerAtItsThreshold) {
  const KinematicRun result = run(Behaviour::kHandFirstThenArm, false);
  ASSERT_FALSE(result.switches.empty());
  const KinematicSample& last = result.samples.back();
  const Eigen::Vector2d low(-81 * kDegree, 6 * kDegree), high(81 * kDegree, 114 * kDegree);
  const Eigen::Vector2d finger = last.q.tail<2>();
  const double to_threshold = std::min((finger - low).cwiseAbs().minCoeff(), (finger - high).cwiseAbs().minCoeff());
  const double finger_offset = (finger - q0_.tail<2>()).cwiseAbs().maxCoeff();
  double smallest_alpha1 = 1;
  for (const KinematicSample& sample : result.samples) smallest_alpha1 = std::min(smallest_alpha1, sample.gains.alpha1);
  std::printf(
      "[ literal ] %zu phase switches, first at t = %.3f s; smallest alpha1 %.4f; at t = %.0f s the finger "
      "is %.3f deg from its threshold and %.1f deg from q0; max |e| %.3f mm\n",
      result.switches.size(), result.switches.front().time, smallest_alpha1, last.time, to_threshold / kDegree,
      finger_offset / kDegree, maxError(result) * 1e3);
  EXPECT_LT(to_threshold, 1 * kDegree);
  EXPECT_GT(finger_offset, 10 * kDegree);
}

}  // namespace
}  // namespace handarm::ik
