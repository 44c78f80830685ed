// An arm and a hand from two URDFs as one model (model::mount, a robot description's `attach:`): the Puma with
// the Salisbury hand mounted on its flange is the robot puma560_salisbury.urdf describes in one file.
#include <fstream>
#include <random>

#include <gtest/gtest.h>

#include "handarm/config/robot_config.hpp"
#include "handarm/model/compose.hpp"
#include "handarm/model/kinematics.hpp"
#include "test_files.hpp"
#include "test_support.hpp"

namespace handarm::model {
namespace {

using test::robotPath;

// Two jaws, the right one mirroring the left (a mimic joint).
Model mimicGripper() {
  return Model::fromUrdfString(
      "<robot name='gripper'><link name='base'/><link name='left'/><link name='right'/>"
      "<joint name='left_joint' type='prismatic'><parent link='base'/><child link='left'/><axis xyz='0 1 0'/>"
      "<limit lower='0' upper='0.04' effort='10' velocity='0.1'/></joint>"
      "<joint name='right_joint' type='prismatic'><parent link='base'/><child link='right'/><axis xyz='0 -1 0'/>"
      "<limit lower='0' upper='0.04' effort='10' velocity='0.1'/><mimic joint='left_joint'/></joint></robot>");
}

void expectSameRobot(const Model& composed, const Model& whole) {
  ASSERT_EQ(composed.nq(), whole.nq());
  ASSERT_EQ(composed.nframes(), whole.nframes());
  for (int i = 0; i < whole.nq(); ++i) {
    EXPECT_EQ(composed.jointName(i), whole.jointName(i));
    EXPECT_EQ(composed.limits(i).upper, whole.limits(i).upper);
  }
  std::mt19937 rng(7);
  Data data(composed), reference(whole);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = test::randomConfiguration(whole, rng);
    forwardKinematics(composed, data, q);
    forwardKinematics(whole, reference, q);
    for (int f = 0; f < whole.nframes(); ++f) {
      const int g = composed.frameIndex(whole.frame(f).name);
      EXPECT_LT((data.oMf[g].matrix() - reference.oMf[f].matrix()).cwiseAbs().maxCoeff(), 1e-12) << whole.frame(f).name;
    }
  }
}

TEST(Compose, ThePumaWithTheHandOnItsFlangeIsTheMemosFifteenJointRobot) {
  const Model arm = Model::fromUrdfFile(robotPath("puma560.urdf"));
  const Model hand = Model::fromUrdfFile(robotPath("salisbury_hand.urdf"));
  Mount at;
  at.link = "flange";
  at.origin.translation() = Eigen::Vector3d(0, 0, 0.1);
  const Model composed = mount(arm, hand, at, {{"finger1", {}, "palm", "f1_tip"}});
  expectSameRobot(composed, Model::fromUrdfFile(robotPath("puma560_salisbury.urdf")));
  EXPECT_EQ(composed.frame(composed.frameIndex("palm")).joint_name, "palm_mount");
  EXPECT_EQ(composed.group("finger1").size(), 3u);
}

TEST(Compose, ARobotDescriptionAttachesAPartFromItsOwnUrdf) {
  const Model composed = config::loadRobot(std::string(HANDARM_TEST_DATA_DIR) + "/robots/puma_salisbury_attached.yaml");
  expectSameRobot(composed, Model::fromUrdfFile(robotPath("puma560_salisbury.urdf")));
  EXPECT_EQ(composed.group("arm").size(), 6u);
}

TEST(Compose, APrefixRenamesThePartsLinksJointsAndMimicLeaders) {
  const Model arm = Model::fromUrdfFile(robotPath("puma560.urdf"));
  const Model gripper = mimicGripper();
  const Model composed = mount(arm, gripper, {"flange", Eigen::Isometry3d::Identity(), "grip_"});
  EXPECT_EQ(composed.nq(), 7);
  EXPECT_EQ(composed.jointName(6), "grip_left_joint");
  const Frame& right = composed.frame(composed.frameIndex("grip_right"));
  EXPECT_EQ(right.mimic_of, "grip_left_joint");
  EXPECT_EQ(right.q_index, 6);
  EXPECT_EQ(composed.frame(composed.frameIndex("grip_base")).parent, composed.frameIndex("flange"));
}

TEST(Compose, ASharedNameOrAMissingLinkIsRefusedNamingIt) {
  const Model arm = Model::fromUrdfFile(robotPath("puma560.urdf"));
  try {
    mount(arm, arm, {"flange", Eigen::Isometry3d::Identity(), ""});
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_EQ(e.code(), ModelError::Code::kMalformedUrdf);
    EXPECT_NE(std::string(e.what()).find(": the link 'base_link' is in both (give the mounted part a prefix)"),
              std::string::npos)
        << e.what();
  }
  const std::string folder = test::temporaryDirectory("attach");
  std::ofstream(folder + "/robot.yaml") << "urdf: " << robotPath("puma560.urdf")
                                        << "\nattach:\n  - urdf: " << robotPath("salisbury_hand.urdf")
                                        << "\n    to: flang\n";
  try {
    config::loadRobot(folder + "/robot.yaml");
    FAIL();
  } catch (const config::ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(
                  folder + "/robot.yaml: attach[0]: " + robotPath("puma560.urdf") + ": unknown frame 'flang'", 0),
              0u)
        << e.what();
  }
}

// A solve for one fingertip of a tree needs its chain only: the same pose of the tip at the chain's joint values.
void expectChainPoses(const Model& model, const std::string& tip, size_t chain_joints) {
  const Chain chain = chainTo(model, model.frameIndex(tip));
  ASSERT_EQ(chain.joints.size(), chain_joints);
  ASSERT_EQ(chain.model.nq(), static_cast<int>(chain_joints));
  std::mt19937 rng(3);
  Data data(model), chain_data(chain.model);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = test::randomConfiguration(model, rng);
    Eigen::VectorXd chain_q(chain.model.nq());
    for (size_t i = 0; i < chain.joints.size(); ++i) {
      EXPECT_EQ(chain.model.jointName(static_cast<int>(i)), model.jointName(chain.joints[i]));
      chain_q[static_cast<Eigen::Index>(i)] = q[chain.joints[i]];
    }
    forwardKinematics(model, data, q);
    forwardKinematics(chain.model, chain_data, chain_q);
    EXPECT_LT((data.oMf[model.frameIndex(tip)].matrix() - chain_data.oMf[chain.model.frameIndex(tip)].matrix())
                  .cwiseAbs()
                  .maxCoeff(),
              1e-15);
  }
}

TEST(Compose, TheChainOfAFingertipHasItsPathsJointsAndPosesOnly) {
  const Model hand_arm = Model::fromUrdfFile(robotPath("puma560_salisbury.urdf"));
  expectChainPoses(hand_arm, "thumb_tip", 9);
  EXPECT_LT(chainTo(hand_arm, hand_arm.frameIndex("thumb_tip")).model.nframes(), hand_arm.nframes());
  // A jaw that mimics the other one, off its path: the chain keeps the leader's coordinate.
  const Model gripper = mimicGripper();
  expectChainPoses(gripper, "right", 1);
}

}  // namespace
}  // namespace handarm::model
