// The gain schedule of memo eqs. 20-22 on hand-made cases of the planar robot's finger (joint 3 in
// [−90°, 90°], joint 4 in [0°, 120°]; default thresholds at 0.9 of the range: (−81°, 81°), (6°, 114°)):
// every branch of eq. 20, the generalised ranges, the latch and its release, the fixed behaviours.
#include <cmath>

#include <gtest/gtest.h>

#include "hand_arm_fixtures.hpp"
#include "handarm/ik/gain_schedule.hpp"
#include "handarm/model/joint_inertia.hpp"

namespace handarm::ik {
namespace {

constexpr double kDegree = M_PI / 180.0;

class Schedule : public ::testing::Test {
 protected:
  Schedule() : model_(test::planarRobot()), partition_(model_, "arm", "finger") {}

  // The planar configuration with the finger at (q3, q4) degrees.
  static Eigen::VectorXd finger(double q3_degrees, double q4_degrees) {
    return (Eigen::VectorXd(4) << 0.3, -0.4, q3_degrees * kDegree, q4_degrees * kDegree).finished();
  }

  GainSchedule literal(GainScheduleOptions options = {}) {
    options.latch = false;
    return GainSchedule(model_, partition_, options);
  }

  const model::Model model_;
  const JointPartition partition_;
  const Eigen::Vector2d reference_ = Eigen::Vector2d(60 * kDegree, 60 * kDegree);
};

void expectGains(const HandArmGains& gains, double alpha1, double alpha2, double alpha3) {
  EXPECT_NEAR(gains.alpha1, alpha1, 1e-15);
  EXPECT_NEAR(gains.alpha2, alpha2, 1e-15);
  EXPECT_NEAR(gains.alpha3, alpha3, 1e-15);
}

TEST_F(Schedule, DefaultThresholdsAreTheMiddleNinetyPercentOfTheRange) {
  const GainSchedule schedule(model_, partition_);
  EXPECT_NEAR(schedule.thresholdLower()[0], -81 * kDegree, 1e-12);
  EXPECT_NEAR(schedule.thresholdUpper()[0], 81 * kDegree, 1e-12);
  EXPECT_NEAR(schedule.thresholdLower()[1], 6 * kDegree, 1e-12);
  EXPECT_NEAR(schedule.thresholdUpper()[1], 114 * kDegree, 1e-12);
  expectGains(schedule.gains(), 1, 0, 0);  // §4.4: α1 = 1, α2 = α3 = 0 at the start
}

TEST_F(Schedule, FirstBranchWhileEveryJointAndTheErrorAreWithinBounds) {
  GainScheduleOptions options;
  options.max_error = 0.005;
  GainSchedule schedule = literal(options);
  EXPECT_FALSE(schedule.update(0.0, finger(80, 7), 0.0049, reference_));
  expectGains(schedule.gains(), 1, 0, 0);
  EXPECT_EQ(schedule.phase(), Phase::kHand);
}

TEST_F(Schedule, BrokenJointThresholdGivesTheExponentialAndEquations21And22) {
  GainScheduleOptions options;
  options.beta = 0.5;
  options.gamma = 0.25;
  options.mu = 1.5;
  options.nu = 100;  // must not act: the error is within bounds
  options.max_error = 0.005;
  GainSchedule schedule = literal(options);
  EXPECT_TRUE(schedule.update(1.25, finger(85, 60), 0.001, reference_));
  const double delta_q = 4.0 / 5.0;  // |85 − 81| / |85 − 90|
  EXPECT_NEAR(schedule.deltaQ(), delta_q, 1e-12);
  const double alpha1 = std::exp(-1.5 * delta_q);
  expectGains(schedule.gains(), alpha1, (1 - alpha1) * 0.5, (1 - alpha1) * 0.25);
  EXPECT_EQ(schedule.phase(), Phase::kArm);
  EXPECT_EQ(schedule.lastSwitch().time, 1.25);
  EXPECT_EQ(schedule.lastSwitch().reason, ScheduleSwitch::Reason::kJointThreshold);
  EXPECT_EQ(schedule.lastSwitch().joint, 2);
}

TEST_F(Schedule, LowerSideAndTheLargestRatioOverTheBrokenJoints) {
  GainSchedule schedule = literal();
  schedule.update(0.0, finger(60, 3), 0.0, reference_);  // |3 − 6| / |3 − 0| = 1
  EXPECT_NEAR(schedule.deltaQ(), 1.0, 1e-12);
  EXPECT_NEAR(schedule.gains().alpha1, std::exp(-1.0), 1e-15);
  schedule.update(0.0, finger(-88, 3), 0.0, reference_);  // joint 3: |−88 + 81| / |−88 + 90| = 3.5 > 1
  EXPECT_NEAR(schedule.deltaQ(), 3.5, 1e-12);
  EXPECT_NEAR(schedule.gains().alpha1, std::exp(-3.5), 1e-15);
}

TEST_F(Schedule, ErrorAboveItsMaximumGivesTheErrorTerm) {
  GainScheduleOptions options;
  options.max_error = 0.005;
  options.nu = 100;
  options.mu = 7;  // must not act: no joint threshold is broken
  GainSchedule schedule = literal(options);
  schedule.update(0.0, finger(0, 60), 0.007, reference_);
  EXPECT_NEAR(schedule.deltaE(), 0.002, 1e-15);
  EXPECT_NEAR(schedule.gains().alpha1, std::exp(-100 * 0.002), 1e-15);
  EXPECT_EQ(schedule.lastSwitch().reason, ScheduleSwitch::Reason::kTrackingError);
  // Both broken: the exponents add.
  schedule.update(0.0, finger(85, 60), 0.007, reference_);
  EXPECT_NEAR(schedule.gains().alpha1, std::exp(-7 * 0.8 - 100 * 0.002), 1e-15);
}

TEST_F(Schedule, AtTheJointLimitTheArmTakesEverything) {
  GainSchedule schedule = literal();
  schedule.update(0.0, finger(90, 60), 0.0, reference_);
  expectGains(schedule.gains(), 0, 1, 1);
  // Exactly on a threshold eq. 20's strict inequality already fails, with Δq = 0.
  schedule.update(0.0, finger(81, 60), 0.0, reference_);
  EXPECT_EQ(schedule.phase(), Phase::kArm);
  EXPECT_DOUBLE_EQ(schedule.gains().alpha1, 1.0);
}

TEST_F(Schedule, AnyThresholdRangeInsideTheLimits) {
  GainScheduleOptions options;
  options.threshold_lower = Eigen::Vector2d(-0.5, 0.5);
  options.threshold_upper = Eigen::Vector2d(1.0, 1.5);
  GainSchedule schedule = literal(options);
  Eigen::VectorXd q = finger(0, 60);
  q[2] = 1.2;
  schedule.update(0.0, q, 0.0, reference_);
  EXPECT_NEAR(schedule.deltaQ(), 0.2 / (M_PI / 2 - 1.2), 1e-12);
  q[2] = -0.7;  // below the asymmetric lower threshold
  schedule.update(0.0, q, 0.0, reference_);
  EXPECT_NEAR(schedule.deltaQ(), 0.2 / (-0.7 + M_PI / 2), 1e-12);
  q[2] = -0.4;  // inside
  schedule.update(0.0, q, 0.0, reference_);
  expectGains(schedule.gains(), 1, 0, 0);
}

// Read literally, α1 = 1 again as soon as the finger is back inside.
TEST_F(Schedule, WithoutTheLatchTheHandTakesTheTaskBackAtOnce) {
  GainSchedule schedule = literal();
  schedule.update(1.0, finger(85, 60), 0.0, reference_);
  EXPECT_TRUE(schedule.update(1.005, finger(80.9, 60), 0.0, reference_));
  expectGains(schedule.gains(), 1, 0, 0);
  EXPECT_EQ(schedule.lastSwitch().reason, ScheduleSwitch::Reason::kThresholdsRestored);
  EXPECT_EQ(schedule.lastSwitch().time, 1.005);
}

TEST_F(Schedule, LatchKeepsTheArmOnTheTaskUntilReleased) {
  GainScheduleOptions options;
  options.gamma = 0.8;
  options.release = true;
  options.release_band = 2 * kDegree;
  GainSchedule schedule(model_, partition_, options);
  EXPECT_FALSE(schedule.update(0.5, finger(70, 60), 0.0, reference_));
  expectGains(schedule.gains(), 1, 0, 0);
  EXPECT_TRUE(schedule.update(0.9, finger(81.5, 60), 0.0, reference_));  // just past the threshold
  expectGains(schedule.gains(), 0, 1, 0.8);                              // the arm takes over at once
  EXPECT_EQ(schedule.lastSwitch().time, 0.9);
  EXPECT_FALSE(schedule.update(1.0, finger(75, 60), 0.0, reference_));  // back inside: still latched
  expectGains(schedule.gains(), 0, 1, 0.8);
  EXPECT_FALSE(schedule.update(2.0, finger(62.5, 60), 0.0, reference_));  // 2.5° from q_Fd: still latched
  EXPECT_EQ(schedule.phase(), Phase::kArm);
  EXPECT_TRUE(schedule.update(2.5, finger(61.5, 59), 0.0, reference_));  // within the band: released
  expectGains(schedule.gains(), 1, 0, 0);
  EXPECT_EQ(schedule.lastSwitch().reason, ScheduleSwitch::Reason::kReleased);
  EXPECT_EQ(schedule.lastSwitch().time, 2.5);
  // Without `release` the latch holds until reset().
  options.release = false;
  GainSchedule held(model_, partition_, options);
  held.update(0.9, finger(85, 60), 0.0, reference_);
  held.update(2.5, finger(60, 60), 0.0, reference_);
  EXPECT_EQ(held.phase(), Phase::kArm);
  held.reset();
  EXPECT_EQ(held.phase(), Phase::kHand);
  expectGains(held.gains(), 1, 0, 0);
}

// Fig. 9: "the arm begins to move until contact with the surface is detected. Finally, during the force
// application phase, joints 3 and 4 are restored".
TEST_F(Schedule, RestoringWaitsForContactWhenAsked) {
  GainScheduleOptions options;
  options.gamma = 0.8;
  options.restore_after_contact = 0.5;  // N
  GainSchedule schedule(model_, partition_, options);
  schedule.measureForce(0.1);  // free space: the links' accelerations
  EXPECT_TRUE(schedule.update(0.9, finger(85, 60), 0.0, reference_));
  expectGains(schedule.gains(), 0, 1, 0);  // the arm moves, the hand is not restored yet
  schedule.measureForce(0.5);              // not above the contact force
  schedule.update(1.0, finger(85, 60), 0.0, reference_);
  expectGains(schedule.gains(), 0, 1, 0);
  EXPECT_FALSE(schedule.contactDetected());
  schedule.measureForce(0.6);
  schedule.update(1.1, finger(85, 60), 0.0, reference_);
  expectGains(schedule.gains(), 0, 1, 0.8);  // eq. 22 from contact on
  schedule.measureForce(0.0);                // contact detected for good (a bounce does not stop it)
  schedule.update(1.2, finger(84, 60), 0.0, reference_);
  expectGains(schedule.gains(), 0, 1, 0.8);
  schedule.reset();
  EXPECT_FALSE(schedule.contactDetected());
  // Off (0, the default): restored from the switch on whatever the force.
  GainSchedule plain(model_, partition_, GainScheduleOptions{});
  plain.update(0.9, finger(85, 60), 0.0, reference_);
  expectGains(plain.gains(), 0, 1, 1);
}

TEST_F(Schedule, FixedBehavioursIgnoreTheConfiguration) {
  for (const auto& [behaviour, alpha1, alpha2] :
       {std::tuple{Behaviour::kFree, 0.0, 0.0}, std::tuple{Behaviour::kHandOnly, 1.0, 0.0},
        std::tuple{Behaviour::kArmOnly, 0.0, 1.0}}) {
    GainScheduleOptions options;
    options.behaviour = behaviour;
    GainSchedule schedule(model_, partition_, options);
    EXPECT_FALSE(schedule.update(0.0, finger(90, 120), 1.0, reference_));
    expectGains(schedule.gains(), alpha1, alpha2, 0);
  }
}

// The dynamic rule (memo §7): the planar finger's joints have 5 rad/s in the URDF; at ρ_v = 0.8 a demand of
// 4 rad/s hands the task over, 3.99 does not; the acceleration is the demand's change over T.
TEST_F(Schedule, ADemandedVelocityNearItsLimitHandsTheTaskToTheArmAtOnce) {
  GainScheduleOptions options;
  options.velocity_fraction = 0.8;
  options.beta = 0.5;
  GainSchedule schedule(model_, partition_, options);
  ASSERT_TRUE(schedule.watchesDemand());
  EXPECT_FALSE(schedule.update(0.0, finger(0, 60), 0.0, reference_));
  EXPECT_FALSE(schedule.checkDemand(0.0, Eigen::Vector2d(-3.99, 3.99), 0.005));
  expectGains(schedule.gains(), 1, 0, 0);
  EXPECT_TRUE(schedule.checkDemand(0.005, Eigen::Vector2d(0.5, -4.0), 0.005));
  expectGains(schedule.gains(), 0, 0.5, 1);
  EXPECT_EQ(schedule.phase(), Phase::kArm);
  EXPECT_EQ(schedule.lastSwitch().reason, ScheduleSwitch::Reason::kVelocityDemand);
  EXPECT_EQ(schedule.lastSwitch().joint, 3);
  EXPECT_DOUBLE_EQ(schedule.lastSwitch().time, 0.005);
  EXPECT_FALSE(schedule.checkDemand(0.01, Eigen::Vector2d(5, 5), 0.005)) << "latched: switched once";
  // Without the rule the same demand is the servos' business (the memo's static rule).
  GainSchedule memo(model_, partition_);
  EXPECT_FALSE(memo.watchesDemand());
  EXPECT_FALSE(memo.checkDemand(0.0, Eigen::Vector2d(0.5, -4.0), 0.005));
  EXPECT_EQ(memo.phase(), Phase::kHand);
}

TEST_F(Schedule, ADemandedAccelerationNearItsLimitHandsTheTaskToTheArm) {
  GainScheduleOptions options;
  options.acceleration_fraction = 0.5;
  options.acceleration_limit = Eigen::Vector2d(100, 200);  // rad/s²: joint 3 at 50, joint 4 at 100
  GainSchedule schedule(model_, partition_, options);
  EXPECT_FALSE(schedule.checkDemand(0.0, Eigen::Vector2d(0.2, 0.4), 0.005));    // 40 and 80 rad/s² from rest
  EXPECT_FALSE(schedule.checkDemand(0.005, Eigen::Vector2d(0.4, 0.8), 0.005));  // 40, 80
  EXPECT_TRUE(schedule.checkDemand(0.01, Eigen::Vector2d(0.4, 1.3), 0.005));    // 0, 100
  EXPECT_EQ(schedule.lastSwitch().reason, ScheduleSwitch::Reason::kAccelerationDemand);
  EXPECT_EQ(schedule.lastSwitch().joint, 3);
  schedule.reset();  // a new task starts at rest: its first demand's change is from 0
  EXPECT_TRUE(schedule.checkDemand(0.0, Eigen::Vector2d(0.25, 0.0), 0.005));  // 50 rad/s² on joint 3
  EXPECT_EQ(schedule.lastSwitch().joint, 2);
}

// q̈_max's default is the effort over M_ii, the inertia the joint moves about its axis: for the planar finger
// (links 3 and 4 of 0.05 kg with their centres at 0.05 m, izz 4.17e-5; a 1 g tip at 0.1 m beyond joint 4) the
// two-link arm's M_11(q4) = I3 + I4 + m4 (l3² + c4² + 2 l3 c4 cos q4) + m_tip (...) and M_22 = I4 + m_tip l4².
TEST(JointAxisInertia, IsTheDiagonalOfTheJointSpaceInertiaMatrix) {
  const model::Model model = test::planarRobot();
  model::Data data(model);
  const double link_izz = 4.166666666666668e-05, tip_izz = 1e-8;
  for (const double q4 : {0.0, M_PI / 2, 2.0}) {
    model::forwardKinematics(model, data, (Eigen::VectorXd(4) << 0.3, -0.4, 0.2, q4).finished());
    const double link4 = 0.05 * (0.1 * 0.1 + 0.05 * 0.05 + 2 * 0.1 * 0.05 * std::cos(q4));
    const double tip = 0.001 * (0.1 * 0.1 + 0.1 * 0.1 + 2 * 0.1 * 0.1 * std::cos(q4));
    EXPECT_NEAR(model::jointAxisInertia(model, data, 2), link_izz + 0.05 * 0.0025 + link_izz + link4 + tip_izz + tip,
                1e-15);
    EXPECT_NEAR(model::jointAxisInertia(model, data, 3), link_izz + 0.05 * 0.0025 + tip_izz + 0.001 * 0.01, 1e-15);
  }
}

TEST_F(Schedule, BadOptionsAndInputAreRejectedWithTheItemNamed) {
  auto message = [&](GainScheduleOptions options) {
    try {
      GainSchedule(model_, partition_, options);
    } catch (const std::invalid_argument& error) {
      return std::string(error.what());
    }
    return std::string("no exception");
  };
  GainScheduleOptions options;
  options.threshold_lower = Eigen::Vector2d(-0.5, -0.1);  // joint 4's limit is 0
  options.threshold_upper = Eigen::Vector2d(1.0, 1.5);
  EXPECT_NE(message(options).find("joint 'joint4'"), std::string::npos) << message(options);
  options.threshold_lower = Eigen::Vector2d(1.0, 0.5);  // lower = upper
  EXPECT_NE(message(options).find("joint 'joint3'"), std::string::npos);
  options.threshold_lower = Eigen::Vector2d(0.0, 0.5);
  options.threshold_upper = Eigen::VectorXd::Ones(3);
  EXPECT_NE(message(options).find("one value per hand joint (2)"), std::string::npos);
  options = {};
  options.beta = 1.5;
  EXPECT_NE(message(options).find("beta"), std::string::npos);
  options = {};
  options.nu = -1;
  EXPECT_NE(message(options).find("nu = -1"), std::string::npos);
  options = {};
  options.max_error = 0;
  EXPECT_NE(message(options).find("max_error = 0"), std::string::npos);
  options = {};
  options.restore_after_contact = -1;
  EXPECT_NE(message(options).find("restore_after_contact = -1"), std::string::npos);
  options = {};
  options.velocity_fraction = 1.0;
  EXPECT_NE(message(options).find("velocity_fraction = 1 must be in [0, 1)"), std::string::npos) << message(options);
  options.velocity_fraction = 0.8;
  options.latch = false;
  EXPECT_EQ(message(options), "gain schedule: velocity_fraction and acceleration_fraction need latch: true");
  options = {};
  options.acceleration_fraction = 0.5;
  options.acceleration_limit = Eigen::Vector3d(1, 2, 3);
  EXPECT_EQ(message(options), "gain schedule: acceleration_limit needs one value per hand joint (2)");
  GainSchedule schedule(model_, partition_);
  EXPECT_THROW(schedule.update(0.0, finger(0, 60), std::nan(""), reference_), std::invalid_argument);
  EXPECT_THROW(schedule.update(0.0, Eigen::VectorXd::Zero(3), 0.0, reference_), std::invalid_argument);
  EXPECT_THROW(schedule.update(0.0, finger(0, 60), 0.0, Eigen::VectorXd::Zero(3)), std::invalid_argument);
}

}  // namespace
}  // namespace handarm::ik
