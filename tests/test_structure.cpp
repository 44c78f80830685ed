// The structure of a model's tree (handarm-kin describe): its leaves and chains, the hands found in it and
// the joint groups suggested for them, checked by building a model with those groups.
#include "handarm/model/structure.hpp"

#include <functional>

#include <gtest/gtest.h>

#include "test_support.hpp"

namespace handarm::test {
namespace {

using model::Model;
using model::Structure;
using model::SuggestedGroup;

std::string link(const std::string& name) { return "<link name='" + name + "'/>"; }

std::string joint(const std::string& name, const std::string& parent, const std::string& child,
                  const std::string& type = "revolute", const std::string& extra = "") {
  return "<joint name='" + name + "' type='" + type + "'><parent link='" + parent + "'/><child link='" + child +
         "'/><axis xyz='0 0 1'/><limit lower='-1' upper='1' effort='2' velocity='3'/>" + extra + "</joint>";
}

// A link and the joint that carries it.
std::string carried(const std::string& name, const std::string& joint_name, const std::string& parent,
                    const std::string& type = "revolute", const std::string& extra = "") {
  return link(name) + joint(joint_name, parent, name, type, extra);
}

std::string robot(const std::string& body) { return "<robot name='r'>" + body + "</robot>"; }

std::vector<std::string> names(const Model& model, const std::vector<int>& q_indices) {
  std::vector<std::string> out;
  for (const int q : q_indices) out.push_back(model.jointName(q));
  return out;
}

struct Expected {
  const char* name;
  SuggestedGroup::Kind kind;
  const char* from;
  const char* to;
  std::vector<std::string> joints;
};

using Rebuild = std::function<Model(const std::vector<model::GroupSpec>&)>;

Rebuild fromFile(const std::string& path) {
  return [path](const std::vector<model::GroupSpec>& groups) { return Model::fromUrdfFile(path, groups); };
}

Rebuild fromXml(const std::string& xml) {
  return [xml](const std::vector<model::GroupSpec>& groups) { return Model::fromUrdfString(xml, groups); };
}

// The suggestion is as expected, and the model built again with its groups (as a robot description pasted
// from describe's YAML builds it) holds those joints in those groups.
void expectGroups(const Model& model, const Structure& structure, const std::vector<Expected>& expected,
                  const Rebuild& rebuild) {
  ASSERT_EQ(structure.groups.size(), expected.size());
  std::vector<model::GroupSpec> specs;
  for (size_t i = 0; i < expected.size(); ++i) {
    const SuggestedGroup& group = structure.groups[i];
    EXPECT_EQ(group.spec.name, expected[i].name);
    EXPECT_EQ(group.kind, expected[i].kind) << expected[i].name;
    EXPECT_EQ(group.spec.chain_from, expected[i].from) << expected[i].name;
    EXPECT_EQ(group.spec.chain_to, expected[i].to) << expected[i].name;
    EXPECT_TRUE(group.spec.joints.empty());
    EXPECT_EQ(names(model, group.joints), expected[i].joints) << expected[i].name;
    specs.push_back(group.spec);
  }
  const Model grouped = rebuild(specs);
  ASSERT_EQ(grouped.groups().size(), expected.size());
  for (const Expected& group : expected) EXPECT_EQ(names(grouped, grouped.group(group.name)), group.joints);
}

const SuggestedGroup::Kind kArm = SuggestedGroup::Kind::kArm;
const SuggestedGroup::Kind kFinger = SuggestedGroup::Kind::kFinger;
const std::vector<std::string> kPumaJoints = {"joint1", "joint2", "joint3", "joint4", "joint5", "joint6"};

TEST(Structure, PumaWithTheSalisburyHandIsAnArmToThePalmAndThreeFingers) {
  const Model model = Model::fromUrdfFile(robotPath("puma560_salisbury.urdf"));
  const Structure structure = model::analyzeStructure(model);
  ASSERT_EQ(structure.hands.size(), 1u);
  EXPECT_EQ(model.frame(structure.hands[0]).name, "palm");
  ASSERT_EQ(structure.chains.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(model.frame(structure.chains[i].leaf).name,
              std::vector<std::string>({"f1_tip", "f2_tip", "thumb_tip"})[i]);
    EXPECT_EQ(structure.chains[i].joint_frames.size(), 9u);
  }
  EXPECT_EQ(model.frame(structure.chains[2].joint_frames.back()).joint_name, "thumb_joint3");
  expectGroups(model, structure,
               {{"arm", kArm, "base_link", "palm", kPumaJoints},
                {"f1", kFinger, "palm", "f1_tip", {"f1_joint1", "f1_joint2", "f1_joint3"}},
                {"f2", kFinger, "palm", "f2_tip", {"f2_joint1", "f2_joint2", "f2_joint3"}},
                {"thumb", kFinger, "palm", "thumb_tip", {"thumb_joint1", "thumb_joint2", "thumb_joint3"}}},
               fromFile(robotPath("puma560_salisbury.urdf")));
  EXPECT_TRUE(structure.ungrouped.empty());
}

TEST(Structure, APlainArmIsOneGroupToItsLeaf) {
  const Model model = Model::fromUrdfFile(robotPath("puma560.urdf"));
  const Structure structure = model::analyzeStructure(model);
  EXPECT_TRUE(structure.hands.empty());
  ASSERT_EQ(structure.chains.size(), 1u);
  EXPECT_EQ(model.frame(structure.chains[0].leaf).name, "flange");
  expectGroups(model, structure, {{"arm", kArm, "base_link", "flange", kPumaJoints}},
               fromFile(robotPath("puma560.urdf")));
}

TEST(Structure, AHandWithoutAnArmIsItsFingersOnly) {
  const Model model = Model::fromUrdfFile(robotPath("salisbury_hand.urdf"));
  const Structure structure = model::analyzeStructure(model);
  ASSERT_EQ(structure.hands, std::vector<int>{0});
  expectGroups(model, structure,
               {{"f1", kFinger, "palm", "f1_tip", {"f1_joint1", "f1_joint2", "f1_joint3"}},
                {"f2", kFinger, "palm", "f2_tip", {"f2_joint1", "f2_joint2", "f2_joint3"}},
                {"thumb", kFinger, "palm", "thumb_tip", {"thumb_joint1", "thumb_joint2", "thumb_joint3"}}},
               fromFile(robotPath("salisbury_hand.urdf")));
}

// A lift carrying a two-jaw gripper whose right jaw mimics the left one, and a sensor on the base.
const std::string kGripper =
    robot(link("base") + carried("carriage", "lift", "base", "prismatic") +
          carried("sensor", "sensor_mount", "base", "fixed") + carried("palm", "wrist", "carriage", "fixed") +
          carried("left_jaw_link", "left_jaw", "palm") +
          carried("right_jaw_link", "right_jaw", "palm", "revolute",
                  "<mimic joint='left_jaw' multiplier='-1' offset='0.1'/>"));

TEST(Structure, AJawThatMimicsIsNoBranchOfItsOwnAndItsChainHoldsItsLeader) {
  const Model model = Model::fromUrdfString(kGripper);
  ASSERT_EQ(model.mimicFrames().size(), 1u);
  const model::Frame& jaw = model.frame(model.mimicFrames()[0]);
  EXPECT_EQ(jaw.joint_name, "right_jaw");
  EXPECT_EQ(jaw.mimic_of, "left_jaw");
  EXPECT_EQ(jaw.multiplier, -1.0);
  EXPECT_EQ(jaw.offset, 0.1);
  EXPECT_EQ(jaw.q_index, model.jointIndex("left_jaw"));
  const Structure structure = model::analyzeStructure(model);
  EXPECT_TRUE(structure.hands.empty());  // the right jaw has no coordinate of its own
  ASSERT_EQ(structure.chains.size(), 3u);
  EXPECT_EQ(model.frame(structure.chains[0].leaf).name, "left_jaw_link");
  EXPECT_EQ(model.frame(structure.chains[1].leaf).name, "right_jaw_link");
  EXPECT_EQ(model.frame(structure.chains[1].joint_frames.back()).joint_name, "right_jaw");
  EXPECT_EQ(model.frame(structure.chains[2].leaf).name, "sensor");
  EXPECT_TRUE(structure.chains[2].joint_frames.empty());
  expectGroups(model, structure, {{"arm", kArm, "base", "left_jaw_link", {"lift", "left_jaw"}}}, fromXml(kGripper));
  EXPECT_EQ(model.chainJoints("palm", "right_jaw_link"), std::vector<int>{model.jointIndex("left_jaw")});
}

// A waist carrying two arms, each with a two-finger hand; a leg and a head beside them.
std::string side(const std::string& s) {
  return carried(s + "_upper", s + "_shoulder", "chest") + carried(s + "_forearm", s + "_elbow", s + "_upper") +
         carried(s + "_palm", s + "_palm_mount", s + "_forearm", "fixed") +
         carried(s + "_thumb_1_link", s + "_thumb_1", s + "_palm") +
         carried(s + "_thumb_2_link", s + "_thumb_2", s + "_thumb_1_link") +
         carried(s + "_index_link", s + "_index", s + "_palm") +
         carried(s + "_index_tip", s + "_index_tip_mount", s + "_index_link", "fixed");
}
const std::string kTwoHands =
    robot(link("pelvis") + carried("chest", "waist", "pelvis") + carried("thigh", "hip", "pelvis") +
          carried("head", "neck", "chest", "fixed") + side("left") + side("right"));

TEST(Structure, TwoHandsGiveTwoArmsFromTheRootAndTheirFingers) {
  const Model model = Model::fromUrdfString(kTwoHands);
  const Structure structure = model::analyzeStructure(model);
  ASSERT_EQ(structure.hands.size(), 2u);
  EXPECT_EQ(model.frame(structure.hands[0]).name, "left_palm");
  EXPECT_EQ(model.frame(structure.hands[1]).name, "right_palm");
  expectGroups(model, structure,
               {{"left_arm", kArm, "pelvis", "left_palm", {"waist", "left_shoulder", "left_elbow"}},
                {"left_index", kFinger, "left_palm", "left_index_tip", {"left_index"}},
                {"left_thumb", kFinger, "left_palm", "left_thumb_2_link", {"left_thumb_1", "left_thumb_2"}},
                {"right_arm", kArm, "pelvis", "right_palm", {"waist", "right_shoulder", "right_elbow"}},
                {"right_index", kFinger, "right_palm", "right_index_tip", {"right_index"}},
                {"right_thumb", kFinger, "right_palm", "right_thumb_2_link", {"right_thumb_1", "right_thumb_2"}}},
               fromXml(kTwoHands));
  EXPECT_EQ(names(model, structure.ungrouped), std::vector<std::string>{"hip"});
  int head_chain = -1;
  for (size_t i = 0; i < structure.chains.size(); ++i) {
    if (model.frame(structure.chains[i].leaf).name == "head") head_chain = static_cast<int>(i);
  }
  ASSERT_GE(head_chain, 0);
  EXPECT_EQ(structure.chains[head_chain].joint_frames, std::vector<int>{model.frameIndex("chest")});
}

// Fingers told apart by their numbers alone keep them; a name that starts with a digit gets a "g"; one
// that is still taken gets a number.
TEST(Structure, GroupNamesAreValidAndUnique) {
  const std::string xml =
      robot(link("palm") + carried("a_1", "j1", "palm") + carried("a_2", "j2", "palm") +
            carried("3_tip", "j3", "palm") + carried("x_end", "j4", "palm") + carried("x_tip", "j5", "palm"));
  const Model model = Model::fromUrdfString(xml);
  const Structure structure = model::analyzeStructure(model);
  expectGroups(model, structure,
               {{"a_1", kFinger, "palm", "a_1", {"j1"}},
                {"a_2", kFinger, "palm", "a_2", {"j2"}},
                {"g3", kFinger, "palm", "3_tip", {"j3"}},
                {"x", kFinger, "palm", "x_end", {"j4"}},
                {"x_2", kFinger, "palm", "x_tip", {"j5"}}},
               fromXml(xml));
}

TEST(Structure, ARobotWithoutMovingJointsSuggestsNoGroup) {
  const Model model = Model::fromUrdfString(robot(link("base") + carried("tool", "mount", "base", "fixed")));
  const Structure structure = model::analyzeStructure(model);
  EXPECT_TRUE(structure.groups.empty());
  ASSERT_EQ(structure.chains.size(), 1u);
  EXPECT_TRUE(structure.chains[0].joint_frames.empty());
}

}  // namespace
}  // namespace handarm::test
