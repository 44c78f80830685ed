// Every user mistake in building or querying a model gets a typed error with a message that names
// the input, the element and the value.
#include <cmath>
#include <fstream>

#include <gtest/gtest.h>

#include "handarm/config/robot_config.hpp"
#include "handarm/model/kinematics.hpp"
#include "test_support.hpp"

namespace handarm::model {
namespace {

using Code = ModelError::Code;

std::string link(const std::string& name, const std::string& inertial = "") {
  return "<link name='" + name + "'>" + inertial + "</link>";
}

std::string joint(const std::string& name, const std::string& parent, const std::string& child,
                  const std::string& type = "revolute",
                  const std::string& limit = "<limit lower='-1' upper='1' effort='1' velocity='1'/>") {
  return "<joint name='" + name + "' type='" + type + "'><parent link='" + parent + "'/><child link='" + child +
         "'/><axis xyz='0 0 1'/>" + limit + "</joint>";
}

std::string robot(const std::string& body) { return "<robot name='test'>" + body + "</robot>"; }

const std::string kTwoLinks = robot(link("base") + link("arm") + link("tip") + joint("shoulder", "base", "arm") +
                                    joint("wrist", "arm", "tip"));

// Runs `action`, expects a ModelError of `code` whose message contains every one of `parts`.
template <typename Action>
void expectModelError(Action action, Code code, std::initializer_list<const char*> parts) {
  try {
    action();
    FAIL() << "no error thrown";
  } catch (const ModelError& e) {
    EXPECT_EQ(static_cast<int>(e.code()), static_cast<int>(code)) << e.what();
    for (const char* part : parts) EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

TEST(ModelErrors, MissingFileNamesThePath) {
  expectModelError([] { Model::fromUrdfFile("/nonexistent/robot.urdf"); }, Code::kFileNotFound,
                   {"/nonexistent/robot.urdf: cannot open URDF file"});
}

TEST(ModelErrors, MalformedXmlNamesTheSource) {
  expectModelError([] { Model::fromUrdfString("<robot name='x'><link name='a'>", {}, "broken.urdf"); },
                   Code::kMalformedUrdf, {"broken.urdf: malformed URDF"});
  expectModelError([] { Model::fromUrdfString("", {}, "empty.urdf"); }, Code::kMalformedUrdf, {"empty.urdf"});
}

TEST(ModelErrors, JointNamingAMissingLinkIsMalformed) {
  expectModelError([] { Model::fromUrdfString(robot(link("base") + joint("j", "base", "ghost")), {}, "m.urdf"); },
                   Code::kMalformedUrdf, {"m.urdf", "ghost"});
}

TEST(ModelErrors, JointsThatFormALoopAreRejected) {
  // base -> a -> b -> a: link a has two parents.
  const std::string two_parents = robot(link("base") + link("a") + link("b") + joint("j1", "base", "a") +
                                        joint("j2", "a", "b") + joint("j3", "b", "a"));
  expectModelError([&] { Model::fromUrdfString(two_parents, {}, "loop.urdf"); }, Code::kLoop, {"loop.urdf"});
  // a <-> b with no link left as root.
  const std::string no_root = robot(link("a") + link("b") + joint("j1", "a", "b") + joint("j2", "b", "a"));
  expectModelError([&] { Model::fromUrdfString(no_root, {}, "noroot.urdf"); }, Code::kNoRoot, {"noroot.urdf"});
}

TEST(ModelErrors, NegativeMassOrIndefiniteInertiaIsRejected) {
  const std::string negative_mass =
      robot(link("base") + link("arm", "<inertial><mass value='-1'/><inertia ixx='1' iyy='1' izz='1' ixy='0' "
                                       "ixz='0' iyz='0'/></inertial>") +
            joint("j", "base", "arm"));
  expectModelError([&] { Model::fromUrdfString(negative_mass, {}, "mass.urdf"); }, Code::kInvalidInertia,
                   {"mass.urdf", "'arm'", "-1"});
  const std::string indefinite =
      robot(link("base") + link("arm", "<inertial><mass value='1'/><inertia ixx='1' iyy='-1' izz='1' ixy='0' "
                                       "ixz='0' iyz='0'/></inertial>") +
            joint("j", "base", "arm"));
  expectModelError([&] { Model::fromUrdfString(indefinite, {}, "inertia.urdf"); }, Code::kInvalidInertia,
                   {"inertia.urdf", "'arm'", "not positive semi-definite"});
}

TEST(ModelErrors, RevoluteJointWithoutLimitsIsRejected) {
  expectModelError(
      [] { Model::fromUrdfString(robot(link("base") + link("arm") + joint("j", "base", "arm", "revolute", "")), {}, "nolimit.urdf"); },
      Code::kMalformedUrdf, {"nolimit.urdf"});
}

TEST(ModelErrors, InvertedLimitsAreImpossible) {
  const std::string inverted = robot(link("base") + link("arm") +
                                     joint("j", "base", "arm", "revolute",
                                           "<limit lower='1' upper='-1' effort='1' velocity='1'/>"));
  expectModelError([&] { Model::fromUrdfString(inverted, {}, "limits.urdf"); }, Code::kInvalidLimits,
                   {"limits.urdf: joint 'j' has impossible limits (lower 1, upper -1, velocity 1, effort 1)"});
}

TEST(ModelErrors, UnknownFrameJointAndGroupNameWhatExists) {
  const Model model = Model::fromUrdfString(kTwoLinks, {{"arm", {"shoulder"}, "", ""}}, "two.urdf");
  expectModelError([&] { model.frameIndex("hand"); }, Code::kUnknownFrame,
                   {"two.urdf: unknown frame 'hand' (frames: arm, base, tip)"});
  expectModelError([&] { model.jointIndex("elbow"); }, Code::kUnknownJoint,
                   {"two.urdf: unknown joint 'elbow' (moving joints: shoulder, wrist)"});
  expectModelError([&] { model.group("finger"); }, Code::kUnknownGroup,
                   {"two.urdf: unknown joint group 'finger' (groups: arm)"});
}

TEST(ModelErrors, ConfigurationOfWrongSizeOrWithNaNIsRejected) {
  const Model model = Model::fromUrdfString(kTwoLinks, {}, "two.urdf");
  Data data(model);
  expectModelError([&] { forwardKinematics(model, data, Eigen::VectorXd::Zero(3)); }, Code::kWrongSize,
                   {"q has 3 values but model 'test' has 2 moving joints"});
  Eigen::VectorXd q = Eigen::VectorXd::Zero(2);
  q[1] = std::nan("");
  expectModelError([&] { forwardKinematics(model, data, q); }, Code::kNotFinite,
                   {"q[1] (joint 'wrist') is nan, not a finite number"});
  q[1] = INFINITY;
  expectModelError([&] { forwardKinematics(model, data, q); }, Code::kNotFinite, {"is inf"});
}

TEST(ModelErrors, GroupsMustBeWellFormed) {
  expectModelError([] { Model::fromUrdfString(kTwoLinks, {{"g", {}, "", ""}}, "two.urdf"); }, Code::kInvalidGroup,
                   {"joint group 'g' needs either a list of joints or a chain (from, to), not neither"});
  expectModelError([] { Model::fromUrdfString(kTwoLinks, {{"g", {"wrist"}, "base", "tip"}}, "two.urdf"); },
                   Code::kInvalidGroup, {"not both"});
  expectModelError([] { Model::fromUrdfString(kTwoLinks, {{"g", {}, "tip", "base"}}, "two.urdf"); },
                   Code::kInvalidGroup, {"'tip' is not an ancestor of 'base'"});
  expectModelError([] { Model::fromUrdfString(kTwoLinks, {{"g", {"wrist", "wrist"}, "", ""}}, "two.urdf"); },
                   Code::kInvalidGroup, {"names a joint twice"});
  expectModelError([] { Model::fromUrdfString(kTwoLinks, {{"g", {"elbow"}, "", ""}}, "two.urdf"); },
                   Code::kUnknownJoint, {"unknown joint 'elbow'"});
}

TEST(ModelGroups, ChainAndListGroupsResolveToSortedJointIndices) {
  const Model model =
      Model::fromUrdfString(kTwoLinks, {{"all", {}, "base", "tip"}, {"list", {"wrist", "shoulder"}, "", ""}});
  EXPECT_EQ(model.group("all"), (std::vector<int>{0, 1}));
  EXPECT_EQ(model.group("list"), (std::vector<int>{0, 1}));
}

std::string writeFile(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

TEST(RobotDescription, LoadsGroupsFromYaml) {
  const std::string urdf = writeFile("two.urdf", kTwoLinks);
  const std::string yaml = writeFile("two.yaml", "urdf: two.urdf\ngroups:\n  arm: {from: base, to: arm}\n  hand: [wrist]\n");
  const Model model = config::loadRobot(yaml);
  EXPECT_EQ(model.group("arm"), (std::vector<int>{0}));
  EXPECT_EQ(model.group("hand"), (std::vector<int>{1}));
}

void expectConfigError(const std::string& yaml_text, const std::string& expected) {
  writeFile("two.urdf", kTwoLinks);
  const std::string path = writeFile("bad.yaml", yaml_text);
  try {
    config::loadRobot(path);
    FAIL() << "no error for " << yaml_text;
  } catch (const config::ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), path + expected);
  }
}

TEST(RobotDescription, ErrorsNameFileLineColumnAndKey) {
  expectConfigError("urdf: two.urdf\ncolour: red\n", ":2:1: colour: unknown key (expected urdf, groups)");
  expectConfigError("groups: {}\n", ":1:1: (top level): missing key 'urdf'");
  expectConfigError("urdf: two.urdf\ngroups:\n  arm: {from: base, too: arm}\n",
                    ":3:21: groups.arm.too: unknown key (expected from, to)");
  expectConfigError("urdf: two.urdf\ngroups:\n  arm: 3\n",
                    ":3:8: groups.arm: expected a list of joint names or {from: LINK, to: LINK}");
  expectConfigError("urdf: [two.urdf\n", ":2:1: end of sequence flow not found");
  expectConfigError("urdf: two.urdf\ngroups:\n  arm: [elbow]\n",
                    ": " + ::testing::TempDir() + "two.urdf: unknown joint 'elbow' (moving joints: shoulder, wrist)");
}

}  // namespace
}  // namespace handarm::model
