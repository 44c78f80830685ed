// The memo's whole-hand task (§4.6) on the Puma + Salisbury hand: x = [object pose; d12, d23, d31],
// J_S = [[J_Pf, J_Hf], [0, J_Hd]] (9 × 15) against central differences of x(q), the grasp matrix, and
// the three cases 4.6.1-4.6.3 with the projectors.
#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/SVD>

#include "hand_arm_fixtures.hpp"
#include "handarm/ik/hand_arm_controller.hpp"
#include "handarm/ik/kinematic_loop.hpp"
#include "handarm/model/kinematics.hpp"

namespace handarm::ik {
namespace {

// A grasp-like posture: the Puma's wrist in front of it, the three fingers curled towards each other.
Eigen::VectorXd graspPosture() {
  Eigen::VectorXd q(15);
  q << 0.1, 0.6, -2.4, 0.1, 0.6, 0.2, 0.2, 0.4, 0.8, -0.2, 0.4, 0.8, 0.0, 0.5, 0.9;
  return q;
}

class WholeHand : public ::testing::Test {
 protected:
  WholeHand() : model_(test::pumaWithHand()), task_(test::wholeHandTask(model_)), data_(model_) {}

  // x(q) of eq. 23 at q.
  void value(const Eigen::VectorXd& q, Eigen::Isometry3d& pose, Eigen::Vector3d& distances) {
    model::forwardKinematics(model_, data_, q);
    pose = task_->objectPose(data_);
    distances = task_->distances(data_);
  }

  Eigen::MatrixXd jacobianAt(const Eigen::VectorXd& q, const Target& target = {}) {
    model::forwardKinematics(model_, data_, q);
    Eigen::VectorXd error(9);
    Eigen::MatrixXd jacobian(9, model_.nq());
    task_->evaluate(data_, target, error, jacobian);
    return jacobian;
  }

  // The goal "where the object is now", with optional offsets.
  Target currentTarget(const Eigen::VectorXd& q) {
    Target target;
    model::forwardKinematics(model_, data_, q);
    task_->valueAt(data_, target);
    return target;
  }

  const model::Model model_;
  const std::unique_ptr<WholeHandTask> task_;
  model::Data data_;
};

TEST_F(WholeHand, JacobianMatchesCentralDifferencesAndTheArmCannotChangeD) {
  std::mt19937 rng(261);
  const double h = 1e-6;
  double worst = 0;
  for (int sample = 0; sample < 200; ++sample) {
    const Eigen::VectorXd q = test::randomConfiguration(model_, rng);
    const Eigen::MatrixXd jacobian = jacobianAt(q);
    ASSERT_EQ(jacobian.rows(), 9);
    ASSERT_EQ(jacobian.cols(), 15);
    Eigen::MatrixXd numeric(9, 15);
    for (int j = 0; j < 15; ++j) {
      Eigen::VectorXd plus = q, minus = q;
      plus[j] += h;
      minus[j] -= h;
      Eigen::Isometry3d pose_plus, pose_minus;
      Eigen::Vector3d d_plus, d_minus;
      value(plus, pose_plus, d_plus);
      value(minus, pose_minus, d_minus);
      numeric.col(j).head<3>() = (pose_plus.translation() - pose_minus.translation()) / (2 * h);
      numeric.col(j).segment<3>(3) = rotationVector(pose_plus.linear() * pose_minus.linear().transpose()) / (2 * h);
      numeric.col(j).tail<3>() = (d_plus - d_minus) / (2 * h);
    }
    const double error = (jacobian - numeric).cwiseAbs().maxCoeff() / std::max(1.0, jacobian.cwiseAbs().maxCoeff());
    worst = std::max(worst, error);
    EXPECT_LE(error, 1e-6) << "at q = " << q.transpose();
    for (const int joint : task_->armJoints()) {
      for (int row = 6; row < 9; ++row) ASSERT_EQ(jacobian(row, joint), 0.0) << "d row of arm joint " << joint;
    }
  }
  std::printf("[ jacobian ] 9 x 15 J_S vs central differences: max relative difference %.2e over 200 configurations\n",
              worst);
}

// G maps a rigid motion of the three fingertips, ṗ_i = v + ω × (p_i − c), to [v; ω; 0].
// x(q) as a goal (the supervisor's start, the figure's achieved value): zero error, the object pose and
// the distances; the quintic trajectory moves d with the same law and gives ḋ in the last three rows.
TEST_F(WholeHand, ValueAtIsAGoalWithZeroErrorAndTheTrajectoryMovesTheDistances) {
  const Target here = currentTarget(graspPosture());
  Eigen::Isometry3d pose;
  Eigen::Vector3d distances;
  value(graspPosture(), pose, distances);
  EXPECT_TRUE(here.pose.isApprox(pose, 1e-15));
  EXPECT_EQ(here.distances, distances);
  Eigen::VectorXd error(9);
  Eigen::MatrixXd jacobian(9, model_.nq());
  task_->evaluate(data_, here, error, jacobian);
  EXPECT_LT(error.norm(), 1e-12);

  const Eigen::Vector3d change(0.003, -0.002, 0.0);
  const QuinticTrajectory deform(here.pose, here.pose, 1.0, 9, here.distances, here.distances + change);
  Target before, middle, after, end;
  deform.sample(0.5, middle);
  EXPECT_TRUE(middle.distances.isApprox(here.distances + 0.5 * change, 1e-12));  // s(1/2) = 1/2
  deform.sample(0.5 - 1e-6, before);
  deform.sample(0.5 + 1e-6, after);
  ASSERT_EQ(middle.velocity.size(), 9);
  EXPECT_TRUE(middle.velocity.tail<3>().isApprox((after.distances - before.distances) / 2e-6, 1e-6));
  EXPECT_LT(middle.velocity.head<6>().norm(), 1e-15);  // the object asked to stay
  deform.sample(2.0, end);
  EXPECT_TRUE(end.distances.isApprox(here.distances + change, 1e-15));
  EXPECT_TRUE(end.velocity.isZero());
}

TEST_F(WholeHand, GraspMatrixRecoversARigidMotion) {
  const std::array<Eigen::Vector3d, 3> tips = {Eigen::Vector3d(0.03, 0.01, 0.1), Eigen::Vector3d(-0.02, 0.03, 0.09),
                                               Eigen::Vector3d(0.0, -0.03, 0.11)};
  const Matrix9d grasp = WholeHandTask::graspMatrix(tips);
  const Eigen::Vector3d centre = (tips[0] + tips[1] + tips[2]) / 3;
  const Eigen::Vector3d v(0.1, -0.2, 0.3), w(-0.5, 0.7, 0.2);
  Eigen::Matrix<double, 9, 1> tip_velocities;
  for (int k = 0; k < 3; ++k) tip_velocities.segment<3>(3 * k) = v + w.cross(tips[k] - centre);
  const Eigen::Matrix<double, 9, 1> object = grasp * tip_velocities;
  EXPECT_LE((object.head<3>() - v).norm(), 1e-14);
  EXPECT_LE((object.segment<3>(3) - w).norm(), 1e-14);
  EXPECT_LE(object.tail<3>().norm(), 1e-14);
  EXPECT_GT(std::abs(grasp.determinant()), 0.0);  // G⁻¹ of eq. 24 exists
  const std::array<Eigen::Vector3d, 3> collinear = {Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(),
                                                    2 * Eigen::Vector3d::UnitX()};
  EXPECT_THROW(WholeHandTask::graspMatrix(collinear), std::invalid_argument);
}

// One controller step and a short kinematic run with a fixed behaviour, for the cases below.
struct CaseResult {
  Eigen::VectorXd qdot_a, qdot_s, q_end;
  Eigen::MatrixXd jacobian;
  double initial_error = 0, final_error = 0;
};

CaseResult runCase(const model::Model& model, const WholeHandTask& task, Behaviour behaviour, const Eigen::VectorXd& q,
                   const Target& target) {
  HandArmControllerOptions options;
  options.schedule.behaviour = behaviour;
  HandArmController controller(model, task, JointPartition(model, "arm", "hand"), options);
  CaseResult result;
  result.qdot_s.resize(model.nq());
  controller.step(0.0, q, target, result.qdot_s);
  result.qdot_a = controller.redundancy().qdotA();
  result.jacobian = controller.taskJacobian();
  result.initial_error = controller.error().norm();
  // Hold the goal for 1 s.
  struct Fixed : TaskTrajectory {
    explicit Fixed(const Target& held) : goal(held) {}
    void sample(double, Target& out) const override { out = goal; }
    Target goal;
  } fixed(target);
  KinematicLoopOptions loop;
  loop.duration = 1.0;
  const KinematicRun run = runKinematicLoop(controller, fixed, q, loop);
  result.q_end = run.samples.back().q;
  Eigen::VectorXd unused(model.nq());
  controller.step(0.0, result.q_end, target, unused);
  result.final_error = controller.error().norm();
  return result;
}

// 4.6.1: the object moved by the hand alone (P_H): the arm stands still, the task motion is q̇_A's.
TEST_F(WholeHand, Case1ObjectMovedByTheHandOnly) {
  const Eigen::VectorXd q = graspPosture();
  Target target = currentTarget(q);
  target.pose.translation() += Eigen::Vector3d(0.002, -0.001, 0.001);
  target.pose.linear() = Eigen::AngleAxisd(0.01, Eigen::Vector3d(1, 1, 0).normalized()) * target.pose.linear();
  const CaseResult result = runCase(model_, *task_, Behaviour::kHandOnly, q, target);
  for (const int joint : task_->armJoints()) EXPECT_EQ(result.qdot_s[joint], 0.0);
  const Eigen::VectorXd motion_s = result.jacobian * result.qdot_s, motion_a = result.jacobian * result.qdot_a;
  EXPECT_LE((motion_s - motion_a).norm(), 1e-10 * motion_a.norm());
  EXPECT_EQ((result.q_end.head<6>() - q.head<6>()).norm(), 0.0);
  std::printf("[ case 4.6.1 ] hand only: |e| %.2e -> %.2e in 1 s, arm unchanged\n", result.initial_error,
              result.final_error);
  EXPECT_LT(result.final_error, 0.1 * result.initial_error);  // the JT converges slowly on this mixed-unit task
}

// 4.6.2: the object moved by the arm alone (P_P): the hand stands still, the object rows are tracked
// and d cannot change.
TEST_F(WholeHand, Case2ObjectMovedByTheArmOnly) {
  const Eigen::VectorXd q = graspPosture();
  Target target = currentTarget(q);
  const Eigen::Vector3d start_distances = target.distances;
  target.pose.translation() += Eigen::Vector3d(0.002, -0.001, 0.001);
  target.pose.linear() = Eigen::AngleAxisd(0.01, Eigen::Vector3d(1, 1, 0).normalized()) * target.pose.linear();
  const CaseResult result = runCase(model_, *task_, Behaviour::kArmOnly, q, target);
  for (const int joint : task_->handJoints()) EXPECT_EQ(result.qdot_s[joint], 0.0);
  const Eigen::VectorXd motion_s = result.jacobian * result.qdot_s, motion_a = result.jacobian * result.qdot_a;
  EXPECT_LE((motion_s - motion_a).head<6>().norm(), 1e-10 * motion_a.norm());
  EXPECT_EQ(motion_s.tail<3>().norm(), 0.0);
  EXPECT_EQ((result.q_end.tail<9>() - q.tail<9>()).norm(), 0.0);
  Eigen::Isometry3d end_pose;
  Eigen::Vector3d end_distances;
  value(result.q_end, end_pose, end_distances);
  EXPECT_LE((end_distances - start_distances).norm(), 1e-15);
  std::printf("[ case 4.6.2 ] arm only: |e| %.2e -> %.2e in 1 s, hand unchanged\n", result.initial_error,
              result.final_error);
  EXPECT_LT(result.final_error, 0.1 * result.initial_error);  // the JT converges slowly on this mixed-unit task
}

// 4.6.3: deforming the grasp triangle: with the hand blocked (P_P) ḋ = 0 — "nothing can be done for ḋ" —
// while P_H (the hand moves) produces it.
TEST_F(WholeHand, Case3TheArmCannotDeformTheGraspTriangle) {
  const Eigen::VectorXd q = graspPosture();
  Target target = currentTarget(q);
  target.distances += Eigen::Vector3d(0.002, -0.001, 0.0);
  const Eigen::Vector3d distance_error = target.distances - currentTarget(q).distances;

  const CaseResult arm_only = runCase(model_, *task_, Behaviour::kArmOnly, q, target);
  const Eigen::VectorXd arm_motion = arm_only.jacobian * arm_only.qdot_s;
  EXPECT_EQ(arm_motion.tail<3>().norm(), 0.0);
  EXPECT_GT((arm_only.jacobian * arm_only.qdot_a).tail<3>().norm(), 0.0);  // what q̇_A asked for
  EXPECT_GT(arm_only.final_error, 0.9 * arm_only.initial_error);           // and never gets

  const CaseResult hand_only = runCase(model_, *task_, Behaviour::kHandOnly, q, target);
  const Eigen::VectorXd hand_motion = hand_only.jacobian * hand_only.qdot_s;
  EXPECT_GT(hand_motion.tail<3>().dot(distance_error), 0.0);
  EXPECT_LE((hand_motion - hand_only.jacobian * hand_only.qdot_a).norm(), 1e-10 * hand_motion.norm());
  std::printf("[ case 4.6.3 ] d error %.1f mm: arm only |e| %.2e -> %.2e, hand only %.2e -> %.2e in 1 s\n",
              distance_error.norm() * 1e3, arm_only.initial_error, arm_only.final_error, hand_only.initial_error,
              hand_only.final_error);
  EXPECT_LT(hand_only.final_error, 0.8 * hand_only.initial_error);
}

TEST_F(WholeHand, BadConstructionAndUnreachableGoalsAreReported) {
  using Fingers = std::array<GraspFinger, 3>;
  const Fingers fingers{GraspFinger{"finger1", "f1_tip"}, GraspFinger{"finger2", "f2_tip"},
                        GraspFinger{"thumb", "thumb_tip"}};
  auto message = [&](const std::string& arm, const std::string& hand, const Fingers& f) {
    try {
      WholeHandTask(model_, arm, hand, f);
    } catch (const std::exception& error) {
      return std::string(error.what());
    }
    return std::string("no exception");
  };
  EXPECT_NE(message("hand", "palm", fingers).find("does not move the hand frame 'palm'"), std::string::npos);
  Fingers wrong_tip = fingers;
  wrong_tip[1].tip_frame = "f1_tip";
  EXPECT_NE(message("arm", "palm", wrong_tip).find("does not move its tip frame 'f1_tip'"), std::string::npos);
  Fingers twice = fingers;
  twice[2] = fingers[0];
  EXPECT_NE(message("arm", "palm", twice).find("belongs to two fingers"), std::string::npos);
  std::string why;
  Target target = currentTarget(graspPosture());
  EXPECT_TRUE(task_->withinReach(target, 0.0, why)) << why;
  target.distances = Eigen::Vector3d(0.01, 0.01, 0.05);
  EXPECT_FALSE(task_->withinReach(target, 0.0, why));
  EXPECT_NE(why.find("not the sides of a triangle"), std::string::npos);
  target = currentTarget(graspPosture());
  target.pose.translation() = Eigen::Vector3d(5, 0, 0);
  EXPECT_FALSE(task_->withinReach(target, 0.0, why));
}

}  // namespace
}  // namespace handarm::ik
