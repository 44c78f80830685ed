// The hand-arm projectors of memo §4 (eqs. 15, 18, 19) on the planar 2+2 robot, the Puma with one
// finger (3-D position task) and the Puma with the whole hand (9-D task of §4.6): every term in
// Null(J_S) where the memo's range condition holds, exact zeros where a part must stand still, the
// restoring direction, bad input, and a 15-DOF control step without heap allocation.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/SVD>

#include "hand_arm_fixtures.hpp"
#include "handarm/ik/control_step.hpp"
#include "handarm/ik/hand_arm.hpp"
#include "handarm/ik/hand_arm_controller.hpp"
#include "handarm/ik/solver_factory.hpp"
#include "handarm/model/kinematics.hpp"

namespace handarm::ik {
namespace {

using test::randomConfiguration;

// J_S and q̇_A = J_Sᵀ e (eq. 9 with λ = 1, K_E = I: the projectors are linear, λ only scales) for a
// random error e at a random configuration.
struct Sample {
  Eigen::VectorXd q, qdot_a;
  Eigen::MatrixXd jacobian;
};

Sample sampleAt(const model::Model& model, const Task& task, std::mt19937& rng) {
  model::Data data(model);
  Sample s{randomConfiguration(model, rng), {}, Eigen::MatrixXd(task.dimension(), model.nq())};
  model::forwardKinematics(model, data, s.q);
  Eigen::VectorXd error(task.dimension());
  task.evaluate(data, Target{}, error, s.jacobian);
  std::normal_distribution<double> normal;
  for (int i = 0; i < task.dimension(); ++i) error[i] = normal(rng);
  s.qdot_a = s.jacobian.transpose() * error;
  return s;
}

// The 2-norm condition number of a sub-Jacobian.
double conditionNumber(const Eigen::MatrixXd& matrix) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(matrix);
  return svd.singularValues()(0) / svd.singularValues()(svd.singularValues().size() - 1);
}

// The bound ‖J_S q̇_N‖ ≤ 1e-10 ‖q̇_A‖ holds while J_A⁺ is well defined. Near a singularity of the
// sub-Jacobian that is inverted (condition number κ ≳ 1e5) no double-precision method can do better
// than its backward error, about ε κ; there the test allows 1e-15 κ instead.
double nullSpaceTolerance(double condition) { return std::max(1e-10, 1e-15 * condition); }

double relativeResidual(const Eigen::MatrixXd& jacobian, const Eigen::VectorXd& term, const Eigen::VectorXd& qdot_a) {
  return (jacobian * term).norm() / qdot_a.norm();
}

// The worst ‖J_S q̇_Ni‖ / ‖q̇_A‖ over random configurations, for each term.
struct Residuals {
  double hand_only = 0, arm_only = 0, restoring = 0;
};

Residuals worstResiduals(const model::Model& model, const Task& task, const JointPartition& partition, int samples,
                         const HandArmOptions& options = {}) {
  std::mt19937 rng(1261);
  HandArmRedundancy redundancy(model, partition, task.dimension(), options);
  Residuals worst;
  for (int k = 0; k < samples; ++k) {
    const Sample s = sampleAt(model, task, rng);
    redundancy.setHandReference(randomConfiguration(model, rng)(Eigen::seqN(0, partition.handSize())));
    redundancy.update(s.jacobian, s.qdot_a, s.q);
    worst.hand_only = std::max(worst.hand_only, relativeResidual(s.jacobian, redundancy.handOnly(), s.qdot_a));
    worst.arm_only = std::max(worst.arm_only, relativeResidual(s.jacobian, redundancy.armOnly(), s.qdot_a));
    worst.restoring = std::max(worst.restoring, (s.jacobian * redundancy.restoring()).norm() /
                                                    std::max(redundancy.restoring().norm(), 1e-300));
  }
  std::printf(
      "[ residual ] max |J q_N1|/|q_A| %.2e, |J q_N2|/|q_A| %.2e, |J q_N3|/|q_N3| %.2e over %d configurations\n",
      worst.hand_only, worst.arm_only, worst.restoring, samples);
  return worst;
}

TEST(HandArmProjectors, PlanarTermsLieInTheNullSpace) {
  const model::Model model = test::planarRobot();
  const PositionTask task(model, "tip");
  const Residuals worst = worstResiduals(model, task, JointPartition(model, "arm", "finger"), 500);
  EXPECT_LE(worst.hand_only, 1e-10);
  EXPECT_LE(worst.arm_only, 1e-10);
  EXPECT_LE(worst.restoring, 1e-10);
}

TEST(HandArmProjectors, PumaWithOneFingerTermsLieInTheNullSpace) {
  const model::Model model = test::pumaWithOneFinger();
  ASSERT_EQ(model.nq(), 9);
  const PositionTask task(model, "f1_tip");
  const Residuals worst = worstResiduals(model, task, JointPartition(model, "arm", "finger"), 500);
  EXPECT_LE(worst.hand_only, 1e-10);
  EXPECT_LE(worst.arm_only, 1e-10);
  EXPECT_LE(worst.restoring, 1e-10);
}

// Memo §7, the wrist as part of the hand: joints 1-3 position the hand, joints 4-6 and the finger (6 joints) are
// the hand, on a pose task. Eqs. 18 and 19 as written hand the arm motions it cannot make (orientation), which
// leave Null(J_S); with hand_keeps_remainder the hand keeps them and every term is exact. Where the arm can take
// everything (the memo's split, a position task) the option changes nothing.
TEST(HandArmProjectors, WithTheWristInTheHandTheHandKeepsWhatTheArmCannotMake) {
  const model::Model model = test::pumaWithOneFinger();
  const PoseTask pose(model, "f1_tip");
  const JointPartition wrist_in_hand(9, {0, 1, 2}, {3, 4, 5, 6, 7, 8});
  const Residuals as_written = worstResiduals(model, pose, wrist_in_hand, 200);
  EXPECT_LE(as_written.hand_only, 1e-10);  // eq. 15: the 6-joint hand spans the pose
  EXPECT_GE(as_written.arm_only, 1e-2);
  EXPECT_GE(as_written.restoring, 1e-2);
  HandArmOptions keeps;
  keeps.hand_keeps_remainder = true;
  const Residuals kept = worstResiduals(model, pose, wrist_in_hand, 200, keeps);
  EXPECT_LE(kept.hand_only, 1e-10);
  EXPECT_LE(kept.arm_only, 1e-9);
  EXPECT_LE(kept.restoring, 1e-9);

  const PositionTask position(model, "f1_tip");
  std::mt19937 rng(8);
  const Sample s = sampleAt(model, position, rng);
  HandArmRedundancy memo(model, JointPartition(model, "arm", "finger"), 3);
  HandArmRedundancy keeping(model, JointPartition(model, "arm", "finger"), 3, keeps);
  for (HandArmRedundancy* redundancy : {&memo, &keeping}) {
    redundancy->setHandReference(Eigen::Vector3d(0.1, 0.2, 0.3));
    redundancy->update(s.jacobian, s.qdot_a, s.q);
  }
  EXPECT_LE((memo.armOnly() - keeping.armOnly()).norm(), 1e-12 * memo.armOnly().norm());
  EXPECT_LE((memo.restoring() - keeping.restoring()).norm(), 1e-12 * memo.restoring().norm());
}

// §4.6: P_H is exact; P_P and the restoring term are exact in the object rows, while their d rows are
// what the arm cannot produce (−J_Hd q̇_HA and J_Hd K δ; the memo's case 4.6.3).
TEST(HandArmProjectors, WholeHandTermsAreExactWhereTheMemoSaysTheyAre) {
  const model::Model model = test::pumaWithHand();
  const auto task = test::wholeHandTask(model);
  const JointPartition partition(model, "arm", "hand");
  HandArmRedundancy redundancy(model, partition, 9);
  std::mt19937 rng(1990);
  double worst_hand_only = 0, worst_object_rows = 0, worst_d_rows = 0, worst_condition = 0;
  int ill_conditioned = 0;
  for (int k = 0; k < 300; ++k) {
    const Sample s = sampleAt(model, *task, rng);
    const Eigen::VectorXd reference = randomConfiguration(model, rng)(partition.hand());
    redundancy.setHandReference(reference);
    redundancy.update(s.jacobian, s.qdot_a, s.q);
    const double condition = conditionNumber(s.jacobian(Eigen::all, partition.hand()));
    worst_condition = std::max(worst_condition, condition);
    if (condition > 1e5) ++ill_conditioned;
    const double hand_only = relativeResidual(s.jacobian, redundancy.handOnly(), s.qdot_a);
    EXPECT_LE(hand_only, nullSpaceTolerance(condition)) << "condition number of J_H " << condition;
    if (condition <= 1e5) worst_hand_only = std::max(worst_hand_only, hand_only);
    Eigen::VectorXd hand_a = Eigen::VectorXd::Zero(model.nq()), restore = Eigen::VectorXd::Zero(model.nq());
    hand_a(partition.hand()) = s.qdot_a(partition.hand());
    restore(partition.hand()) = reference - s.q(partition.hand());  // K = I
    const Eigen::VectorXd arm_only_motion = s.jacobian * redundancy.armOnly();
    const Eigen::VectorXd restoring_motion = s.jacobian * redundancy.restoring();
    worst_object_rows = std::max({worst_object_rows, arm_only_motion.head<6>().norm() / s.qdot_a.norm(),
                                  restoring_motion.head<6>().norm() / restore.norm()});
    worst_d_rows =
        std::max({worst_d_rows, (arm_only_motion.tail<3>() + (s.jacobian * hand_a).tail<3>()).norm() / s.qdot_a.norm(),
                  (restoring_motion.tail<3>() - (s.jacobian * restore).tail<3>()).norm() / restore.norm()});
  }
  std::printf(
      "[ residual ] 9-D: max |J q_N1|/|q_A| %.2e where cond(J_H) <= 1e5 (%d of 300 configurations above, "
      "worst cond %.1e); object rows of J q_N2, J q_N3 %.2e; d rows minus the memo's 4.6.3 value %.2e\n",
      worst_hand_only, ill_conditioned, worst_condition, worst_object_rows, worst_d_rows);
  EXPECT_LE(worst_hand_only, 1e-10);
  EXPECT_LE(worst_object_rows, 1e-10);
  EXPECT_LE(worst_d_rows, 1e-10);
}

// Groups in any order and interleaved: the Puma-with-one-finger partition with its index sets
// shuffled gives the same terms.
TEST(HandArmProjectors, GroupsNeedNotBeContiguousOrOrdered) {
  const model::Model model = test::pumaWithOneFinger();
  const PositionTask task(model, "f1_tip");
  std::mt19937 rng(7);
  const Sample s = sampleAt(model, task, rng);
  HandArmRedundancy ordered(model, JointPartition(model, "arm", "finger"), 3);
  HandArmRedundancy shuffled(model, JointPartition(9, {5, 0, 3, 1, 4, 2}, {8, 6, 7}), 3);
  const Eigen::VectorXd reference(Eigen::Vector3d(0.1, 0.2, 0.3));
  ordered.setHandReference(reference);
  shuffled.setHandReference(Eigen::Vector3d(0.3, 0.1, 0.2));  // the same q_Fd in the shuffled order
  ordered.update(s.jacobian, s.qdot_a, s.q);
  shuffled.update(s.jacobian, s.qdot_a, s.q);
  EXPECT_LE((ordered.handOnly() - shuffled.handOnly()).norm(), 1e-12 * ordered.handOnly().norm());
  EXPECT_LE((ordered.armOnly() - shuffled.armOnly()).norm(), 1e-12 * ordered.armOnly().norm());
  EXPECT_LE((ordered.restoring() - shuffled.restoring()).norm(), 1e-12 * ordered.restoring().norm());
}

class EverySystem : public ::testing::TestWithParam<int> {};

// With α1 = 1 the arm stands exactly still, with α2 = 1 the hand does; the task motion is that of q̇_A.
TEST_P(EverySystem, FixedGainsStopOnePartExactly) {
  const model::Model model = GetParam() == 0   ? test::planarRobot()
                             : GetParam() == 1 ? test::pumaWithOneFinger()
                                               : test::pumaWithHand();
  std::unique_ptr<Task> task;
  if (GetParam() == 0) task = std::make_unique<PositionTask>(model, "tip");
  if (GetParam() == 1) task = std::make_unique<PositionTask>(model, "f1_tip");
  if (GetParam() == 2) task = test::wholeHandTask(model);
  const JointPartition partition(model, "arm", GetParam() == 2 ? "hand" : "finger");
  HandArmRedundancy redundancy(model, partition, task->dimension());
  std::mt19937 rng(42);
  Eigen::VectorXd qdot(model.nq());
  for (int k = 0; k < 100; ++k) {
    const Sample s = sampleAt(model, *task, rng);
    redundancy.update(s.jacobian, s.qdot_a, s.q);
    redundancy.combine({1, 0, 0}, qdot);
    for (const int i : partition.arm()) ASSERT_EQ(qdot[i], 0.0) << "arm joint " << i;
    const double condition = conditionNumber(s.jacobian(Eigen::all, partition.hand()));
    EXPECT_LE((s.jacobian * (qdot - s.qdot_a)).norm(), nullSpaceTolerance(condition) * s.qdot_a.norm());
    redundancy.combine({0, 1, 0}, qdot);
    for (const int i : partition.hand()) ASSERT_EQ(qdot[i], 0.0) << "hand joint " << i;
    const Eigen::Index rows = GetParam() == 2 ? 6 : task->dimension();  // the arm cannot change d
    EXPECT_LE((s.jacobian * (qdot - s.qdot_a)).topRows(rows).norm(), 1e-10 * s.qdot_a.norm());
  }
}

INSTANTIATE_TEST_SUITE_P(PlanarPumaFingerPumaHand, EverySystem, ::testing::Values(0, 1, 2));

// Eq. 19: q̇_FN3 = +K (q_Fd − q_F), so the finger approaches q_Fd, and the arm compensates so that the
// task does not move.
TEST(HandArmProjectors, RestoringTermMovesTheFingerTowardsItsReference) {
  const model::Model model = test::planarRobot();
  const PositionTask task(model, "tip");
  const JointPartition partition(model, "arm", "finger");
  HandArmOptions options;
  options.restoring_gain = Eigen::Vector2d(2.0, 0.5);
  HandArmRedundancy redundancy(model, partition, 3, options);
  std::mt19937 rng(3);
  for (int k = 0; k < 100; ++k) {
    const Sample s = sampleAt(model, task, rng);
    const Eigen::Vector2d reference = randomConfiguration(model, rng).tail<2>();
    redundancy.setHandReference(reference);
    redundancy.update(s.jacobian, s.qdot_a, s.q);
    const Eigen::Vector2d finger_rate = redundancy.restoring().tail<2>();
    const Eigen::Vector2d towards = reference - s.q.tail<2>();
    EXPECT_NEAR(finger_rate[0], 2.0 * towards[0], 1e-15);
    EXPECT_NEAR(finger_rate[1], 0.5 * towards[1], 1e-15);
    EXPECT_GT(finger_rate.dot(towards), 0.0);
    EXPECT_LE((s.jacobian * redundancy.restoring()).norm(), 1e-10 * redundancy.restoring().norm());
  }
  // Integrated alone (q̇ = q̇_N3), the finger converges to q_Fd while the tip stays where it was.
  model::Data data(model);
  Eigen::VectorXd q = (Eigen::VectorXd(4) << 0.7, -1.5, 1.2, 1.6).finished();
  const Eigen::Vector2d reference(0.9, 0.8);
  redundancy.setHandReference(reference);
  model::forwardKinematics(model, data, q);
  const Eigen::Vector3d tip_start = data.oMf[task.frame()].translation();
  Eigen::VectorXd error(3);
  Eigen::MatrixXd jacobian(3, 4);
  const Eigen::Vector2d start_offset = q.tail<2>() - reference;
  for (int n = 0; n < 2000; ++n) {
    model::forwardKinematics(model, data, q);
    task.evaluate(data, Target{}, error, jacobian);
    redundancy.update(jacobian, Eigen::VectorXd::Zero(4), q);
    q += 0.005 * redundancy.restoring();
  }
  model::forwardKinematics(model, data, q);
  const double tip_drift = (data.oMf[task.frame()].translation() - tip_start).norm();
  // Euler steps of q̇_F = K (q_Fd − q_F): the offset decays by (1 − K_i T) per step, joint by joint.
  const Eigen::Vector2d expected(start_offset[0] * std::pow(1 - 2.0 * 0.005, 2000),
                                 start_offset[1] * std::pow(1 - 0.5 * 0.005, 2000));
  std::printf(
      "[ restoring ] after 10 s: q_F - q_Fd = (%.3e, %.3e) rad, expected (%.3e, %.3e); tip drift %.2e m "
      "(first-order integration of a null-space motion)\n",
      q[2] - reference[0], q[3] - reference[1], expected[0], expected[1], tip_drift);
  EXPECT_NEAR(q[2] - reference[0], expected[0], 1e-12);
  EXPECT_NEAR(q[3] - reference[1], expected[1], 1e-12);
  EXPECT_LE(tip_drift, 1e-3);
}

TEST(HandArmProjectors, VelocityLimitsScaleTheWholeVectorUniformly) {
  const model::Model model = test::planarRobot();
  const JointPartition partition(model, "arm", "finger");
  HandArmOptions options;
  options.limit_velocity = true;
  HandArmRedundancy redundancy(model, partition, 3, options);
  const Eigen::VectorXd q = (Eigen::VectorXd(4) << 0.7, -1.5, 1.2, 1.6).finished();
  model::Data data(model);
  model::forwardKinematics(model, data, q);
  const PositionTask task(model, "tip");
  Eigen::VectorXd error(3);
  Eigen::MatrixXd jacobian(3, 4);
  task.evaluate(data, Target{}, error, jacobian);
  const Eigen::VectorXd qdot_a = (Eigen::VectorXd(4) << 4.0, -0.5, 1.0, 0.2).finished();  // joint 1 over 1 rad/s
  redundancy.update(jacobian, qdot_a, q);
  Eigen::VectorXd qdot(4);
  const double scale = redundancy.combine({}, qdot);
  EXPECT_DOUBLE_EQ(scale, 0.25);
  EXPECT_LE((qdot - 0.25 * qdot_a).norm(), 1e-15);
  EXPECT_LE((qdot.array().abs() - model.velocityLimits().array()).maxCoeff(), 1e-15);
}

TEST(HandArmProjectors, BadInputIsRejectedWithTheItemNamed) {
  const model::Model model = test::planarRobot();
  auto message = [](auto&& action) {
    try {
      action();
    } catch (const std::invalid_argument& error) {
      return std::string(error.what());
    }
    return std::string("no exception");
  };
  EXPECT_NE(message([&] {
              JointPartition(4, {0, 1}, {1, 2, 3});
            }).find("joint 1 is in the arm group and again in the hand"),
            std::string::npos);
  EXPECT_NE(message([&] { JointPartition(4, {0, 1}, {2}); }).find("joint 3 is in neither"), std::string::npos);
  EXPECT_NE(message([&] { JointPartition(4, {0, 7}, {2, 3}); }).find("index 7"), std::string::npos);
  HandArmRedundancy redundancy(model, JointPartition(model, "arm", "finger"), 3);
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(4);
  Eigen::MatrixXd jacobian = Eigen::MatrixXd::Ones(3, 4);
  EXPECT_NE(message([&] { redundancy.update(Eigen::MatrixXd::Ones(2, 4), q, q); }).find("2 x 4, expected 3 x 4"),
            std::string::npos);
  EXPECT_NE(message([&] { redundancy.update(jacobian, Eigen::VectorXd::Zero(3), q); }).find("qdot_a has size 3"),
            std::string::npos);
  jacobian(1, 2) = std::nan("");
  EXPECT_NE(message([&] { redundancy.update(jacobian, q, q); }).find("Jacobian is not finite"), std::string::npos);
  Eigen::VectorXd qdot(4);
  EXPECT_NE(message([&] { redundancy.combine({1.5, 0, 0}, qdot); }).find("alpha1 = 1.5"), std::string::npos);
  EXPECT_NE(
      message([&] { redundancy.setHandReference(Eigen::VectorXd::Zero(3)); }).find("hand_reference (q_Fd) has size 3"),
      std::string::npos);
  HandArmOptions options;
  options.restoring_gain = Eigen::Vector2d(1.0, -2.0);
  EXPECT_NE(message([&] {
              HandArmRedundancy(model, JointPartition(model, "arm", "finger"), 3, options);
            }).find("restoring_gain[1] = -2"),
            std::string::npos);
}

// One full control step of the 15-DOF Puma + hand (forward kinematics, the 9-D task and its 9 × 15
// Jacobian, q̇_A by eq. 11, the three projector terms, the schedule of eqs. 20-22, the combination)
// allocates nothing once the controller is built. Also prints its median time.
TEST(HandArmController, FifteenDofControlStepDoesNotAllocate) {
  const model::Model model = test::pumaWithHand();
  const auto task = test::wholeHandTask(model);
  HandArmControllerOptions options;
  options.schedule.max_error = 0.05;
  HandArmController controller(model, *task, JointPartition(model, "arm", "hand"), options);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(15);
  q << 0.1, 0.6, -2.4, 0.1, 0.6, 0.2, 0.2, 0.4, 0.8, -0.2, 0.4, 0.8, 0.0, 0.5, 0.9;
  model::Data data(model);
  model::forwardKinematics(model, data, q);
  Target target;
  target.pose = task->objectPose(data);
  target.pose.translation() += Eigen::Vector3d(0.002, -0.001, 0.003);
  target.distances = task->distances(data) + Eigen::Vector3d(0.001, 0.0, -0.001);
  Eigen::VectorXd qdot(15);
  controller.step(0.0, q, target, qdot);  // warm-up
  std::vector<double> times_ns;
  times_ns.reserve(20000);
  const std::size_t before = test::allocationCount();
  for (int n = 0; n < 20000; ++n) {
    const auto start = std::chrono::steady_clock::now();
    controller.step(0.005 * n, q, target, qdot);
    const auto end = std::chrono::steady_clock::now();
    times_ns.push_back(static_cast<double>(std::chrono::duration_cast<std::chrono::nanoseconds>(end - start).count()));
    if (n % 100 == 0) q += 1e-4 * qdot;
  }
  EXPECT_EQ(test::allocationCount() - before, 0u);
  EXPECT_TRUE(qdot.allFinite());
  target.pose.translation().x() = std::nan("");
  EXPECT_THROW(controller.step(0.0, q, target, qdot), std::invalid_argument);
  q[3] = std::nan("");
  target = Target{};
  EXPECT_THROW(controller.step(0.0, q, target, qdot), model::ModelError);  // kNotFinite
  std::nth_element(times_ns.begin(), times_ns.begin() + 10000, times_ns.end());
  std::printf("[ timing ] 15-DOF control step median %.2f us (this build, not a benchmark)\n", times_ns[10000] / 1000);
}

// The dynamic rule (memo §7: the demanded hand velocities and accelerations against their limits, q̈_max from
// the effort and the inertia at the first step) adds no allocation to a step of the hand phase.
TEST(HandArmController, DynamicRuleStepDoesNotAllocate) {
  const model::Model model = test::pumaWithOneFinger();
  const PositionTask task(model, "f1_tip");
  HandArmControllerOptions options;
  options.schedule.velocity_fraction = 0.999;
  options.schedule.acceleration_fraction = 0.999;
  HandArmController controller(model, task, JointPartition(model, "arm", "finger"), options);
  Eigen::VectorXd q(9);
  q << 0, 0.7854, -3.1416, 0, 0.7854, 0, 0, 0.6, 0.9;
  model::Data data(model);
  model::forwardKinematics(model, data, q);
  Target target;
  target.pose.translation() = data.oMf[static_cast<size_t>(model.frameIndex("f1_tip"))].translation();
  Eigen::VectorXd qdot(9);
  controller.step(0.0, q, target, qdot);  // the acceleration limits taken at this first posture
  const Eigen::VectorXd& limits = controller.schedule().accelerationLimits();
  ASSERT_EQ(limits.size(), 3);
  std::printf(
      "[ info ] the finger's acceleration limits (effort / inertia at the first posture): %.0f %.0f %.0f rad/s²\n",
      limits[0], limits[1], limits[2]);
  const std::size_t before = test::allocationCount();
  for (int n = 1; n < 200; ++n) {
    target.pose.translation().y() += 1e-5;
    controller.step(0.005 * n, q, target, qdot);
    q += 0.005 * qdot;
  }
  EXPECT_EQ(test::allocationCount() - before, 0u);
  EXPECT_EQ(controller.schedule().phase(), Phase::kHand) << "a slow motion: the finger carries it";
}

// The whole control period of the IK node and the kinematic loop (tracking error at the measured q,
// force loop, q̇_S, integration and clamping) allocates nothing, with the hand-arm scheme and with a
// solver behind the same interface.
TEST(ControlStep, FifteenDofPeriodWithAForceLoopDoesNotAllocate) {
  const test::WholeHandGrasp grasp;
  HandArmControllerOptions options;
  options.schedule.max_error = 0.05;
  HandArmController hand_arm(grasp.model, *grasp.task, JointPartition(grasp.model, "arm", "hand"), options);
  SolverController dls(makeSolver("dls", grasp.model, grasp.task->dimension()), *grasp.task, options.period, "dls");
  for (VelocityController* controller : std::initializer_list<VelocityController*>{&hand_arm, &dls}) {
    ForceLoopOptions force_options;
    force_options.compliance = Eigen::Vector3d(1e-4, 0.0, 0.0);
    ForceLoop force_loop(force_options);
    ControlStep control(*controller, &force_loop);
    Eigen::VectorXd q_measured = grasp.q, q_command = grasp.q;
    Target now = grasp.target, next = grasp.target;
    control.measure(q_measured, now);  // warm-up
    control.command(0.0, next, Eigen::Vector3d(-1.0, 0.0, 0.0), Eigen::Vector3d::Zero(), q_command);
    const std::size_t before = test::allocationCount();
    for (int n = 1; n < 2000; ++n) {
      now = grasp.target;
      next = grasp.target;
      control.measure(q_measured, now);
      control.command(0.005 * n, next, Eigen::Vector3d(-1.0, 0.0, 0.0), Eigen::Vector3d(-0.5, 0.0, 0.0), q_command);
      q_measured = q_command;
    }
    EXPECT_EQ(test::allocationCount() - before, 0u) << controller->behaviour();
    EXPECT_TRUE(q_command.allFinite());
    EXPECT_NE(force_loop.offset().x(), 0.0);
  }
}

// The adapter is the solver's one step over the period, q̇ = Δq / T, and reports no gains; the
// hand-arm scheme reports its phase and gains through the same interface.
TEST(ControlStep, ASolverAndTheHandArmSchemeShareTheInterface) {
  const test::WholeHandGrasp grasp;
  auto solver = makeSolver("sdls", grasp.model, grasp.task->dimension());
  Eigen::VectorXd dq(15), qdot(15);
  solver->step(*grasp.task, grasp.target, grasp.q, dq);
  SolverController sdls(makeSolver("sdls", grasp.model, grasp.task->dimension()), *grasp.task, 0.01, "sdls");
  sdls.step(0.0, grasp.q, grasp.target, qdot);
  EXPECT_TRUE(qdot == Eigen::VectorXd(dq / 0.01));
  EXPECT_STREQ(sdls.status().name, "step");
  EXPECT_EQ(sdls.status().gains.alpha1, 0.0);
  EXPECT_EQ(sdls.behaviour(), "solver sdls");
  EXPECT_THROW(SolverController(makeSolver("dls", grasp.model, 9), *grasp.task, 0.0, "dls"), std::invalid_argument);

  HandArmController hand_arm(grasp.model, *grasp.task, JointPartition(grasp.model, "arm", "hand"));
  VelocityController& controller = hand_arm;
  controller.step(0.0, grasp.q, grasp.target, qdot);
  EXPECT_STREQ(controller.status().name, phaseName(hand_arm.schedule().phase()));
  EXPECT_EQ(controller.status().gains.alpha2, hand_arm.schedule().gains().alpha2);
  EXPECT_EQ(controller.behaviour(), "hand_first_then_arm");
}

}  // namespace
}  // namespace handarm::ik
