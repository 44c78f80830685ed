// handarm-kin describe: what a URDF holds, as text and as JSON; its suggested groups pasted into a
// robot description load; bad input exits 2 naming the file.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "run_command.hpp"
#include "test_files.hpp"
#include "test_support.hpp"

namespace handarm::test {
namespace {

using nlohmann::json;

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// The lines after the one equal to `header`, up to the first that does not start with two spaces.
std::vector<std::string> section(const std::string& text, const std::string& header) {
  const std::vector<std::string> all = lines(text);
  std::vector<std::string> out;
  bool in = false;
  for (const std::string& line : all) {
    if (in && line.rfind("  ", 0) != 0) break;
    if (in) out.push_back(line);
    in = in || line == header;
  }
  return out;
}

bool hasLine(const std::string& text, const std::string& wanted) {
  for (const std::string& line : lines(text)) {
    if (line == wanted) return true;
  }
  return false;
}

TEST(HandarmKinDescribe, APumaWithOneFingerIsOneArmToTheFingertip) {
  const CommandResult r = kin({"describe", robotPath("puma560_finger.urdf")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(lines(r.out).front(), "model puma560_finger");
  EXPECT_TRUE(hasLine(r.out, "  moving joints  9 (nq)")) << r.out;
  EXPECT_TRUE(hasLine(r.out, "  mimic joints   0")) << r.out;
  EXPECT_TRUE(hasLine(r.out, "suggested groups (no hand), to paste into a robot description:")) << r.out;
  EXPECT_EQ(section(r.out, "groups:"), std::vector<std::string>{"  arm: {from: base_link, to: f1_tip}"}) << r.out;
  EXPECT_TRUE(hasLine(r.out, "joints in no suggested group: none")) << r.out;
  EXPECT_TRUE(hasLine(r.out,
                      "  base_link -> f1_tip  9 joints: joint1, joint2, joint3, joint4, joint5, joint6, "
                      "f1_joint1, f1_joint2, f1_joint3"))
      << r.out;
  EXPECT_TRUE(hasLine(r.out, "  flange     link6      link6_to_flange (fixed)")) << r.out;
}

// The YAML printed for the Puma with the Salisbury hand, pasted under a `urdf:` line, is a robot
// description whose groups are the arm and the three fingers.
TEST(HandarmKinDescribe, TheSuggestedGroupsPastedIntoARobotDescriptionLoad) {
  const std::string urdf = robotPath("puma560_salisbury.urdf");
  const CommandResult r = kin({"describe", urdf});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<std::string> groups = section(r.out, "groups:");
  EXPECT_EQ(groups,
            (std::vector<std::string>{"  arm: {from: base_link, to: palm}", "  f1: {from: palm, to: f1_tip}",
                                      "  f2: {from: palm, to: f2_tip}", "  thumb: {from: palm, to: thumb_tip}"}))
      << r.out;
  EXPECT_TRUE(hasLine(r.out, "suggested groups (hand palm), to paste into a robot description:")) << r.out;
  const std::string folder = temporaryDirectory("describe");
  {
    std::ofstream description(folder + "/robot.yaml");
    description << "urdf: " << urdf << "\ngroups:\n";
    for (const std::string& line : groups) description << line << '\n';
  }
  const CommandResult listed = kin({"fk", "--urdf", folder + "/robot.yaml", "--list-joints"});
  ASSERT_EQ(listed.exit_code, 0) << listed.err;
  const json loaded = json::parse(listed.out)["groups"];
  EXPECT_EQ(loaded.size(), 4u);
  EXPECT_EQ(loaded["arm"], json({"joint1", "joint2", "joint3", "joint4", "joint5", "joint6"}));
  EXPECT_EQ(loaded["thumb"], json({"thumb_joint1", "thumb_joint2", "thumb_joint3"}));
  // Described again, the description's own groups are shown too.
  const CommandResult again = kin({"describe", folder + "/robot.yaml"});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(section(again.out, "groups of the robot description:").size(), 4u) << again.out;
  EXPECT_TRUE(hasLine(again.out, "  source         " + urdf + " (from " + folder + "/robot.yaml)")) << again.out;
  std::filesystem::remove_all(folder);
}

TEST(HandarmKinDescribe, JsonHoldsTheSameAsOneObject) {
  const CommandResult r = kin({"describe", robotPath("puma560_salisbury.urdf"), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(lines(r.out).size(), 1u);
  const json d = json::parse(r.out);
  EXPECT_EQ(d["model"], "puma560_salisbury");
  EXPECT_EQ(d["nq"], 15);
  EXPECT_EQ(d["nmimic"], 0);
  EXPECT_EQ(d["nframes"], d["frames"].size());
  ASSERT_EQ(d["joints"].size(), 15u);
  const json& first = d["joints"][0];
  EXPECT_EQ(first["name"], "joint1");
  EXPECT_EQ(first["type"], "revolute");
  EXPECT_EQ(first["parent"], "base_link");
  EXPECT_EQ(first["child"], "link1");
  EXPECT_EQ(first["q_index"], 0);
  EXPECT_LT(first["lower"].get<double>(), first["upper"].get<double>());
  EXPECT_TRUE(first["mimic"].is_null());
  ASSERT_EQ(d["chains"].size(), 3u);
  EXPECT_EQ(d["chains"][2]["leaf"], "thumb_tip");
  EXPECT_EQ(d["chains"][2]["joints"].size(), 9u);
  EXPECT_EQ(d["hands"], json::array({"palm"}));
  ASSERT_EQ(d["suggested_groups"].size(), 4u);
  EXPECT_EQ(d["suggested_groups"][0], json({{"name", "arm"},
                                            {"kind", "arm"},
                                            {"from", "base_link"},
                                            {"to", "palm"},
                                            {"joints", {"joint1", "joint2", "joint3", "joint4", "joint5", "joint6"}}}));
  EXPECT_EQ(d["suggested_groups"][3]["kind"], "finger");
  EXPECT_EQ(d["suggested_groups_yaml"],
            "groups:\n  arm: {from: base_link, to: palm}\n  f1: {from: palm, to: f1_tip}\n"
            "  f2: {from: palm, to: f2_tip}\n  thumb: {from: palm, to: thumb_tip}\n");
  EXPECT_EQ(d["ungrouped_joints"], json::array());
  EXPECT_TRUE(d["frames"][0]["parent"].is_null());
}

TEST(HandarmKinDescribe, ContinuousJointsAreUnboundedAndMimicJointsSayWhomTheyFollow) {
  const CommandResult continuous = kin({"describe", robotPath("shadow_index_unlimited.urdf")});
  ASSERT_EQ(continuous.exit_code, 0) << continuous.err;
  EXPECT_NE(continuous.out.find("continuous  "), std::string::npos) << continuous.out;
  EXPECT_NE(continuous.out.find("unbounded (continuous)"), std::string::npos) << continuous.out;
  const json unbounded = json::parse(kin({"describe", robotPath("shadow_index_unlimited.urdf"), "--json"}).out);
  EXPECT_TRUE(unbounded["joints"][0]["lower"].is_null());
  EXPECT_TRUE(unbounded["joints"][0]["upper"].is_null());

  const std::string folder = temporaryDirectory("describe-mimic");
  const auto joint = [](const std::string& name, const std::string& child, const std::string& extra) {
    return "<link name='" + child + "'/><joint name='" + name + "' type='revolute'><parent link='base'/><child link='" +
           child + "'/><axis xyz='0 0 1'/><limit lower='-1' upper='1' effort='2' velocity='3'/>" + extra + "</joint>";
  };
  std::ofstream(folder + "/gripper.urdf")
      << "<robot name='gripper'><link name='base'/>" << joint("left_jaw", "left", "")
      << joint("right_jaw", "right", "<mimic joint='left_jaw' multiplier='-1' offset='0.1'/>") << "</robot>";
  const CommandResult r = kin({"describe", folder + "/gripper.urdf"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(hasLine(r.out, "  mimic joints   1")) << r.out;
  EXPECT_TRUE(hasLine(r.out, "joints (1 in q order, then 1 mimic):")) << r.out;
  EXPECT_TRUE(hasLine(r.out, "  -  right_jaw  revolute  base -> right    mimics left_jaw x -1 + 0.1")) << r.out;
  // The leader's range keeps its follower within [-1, 1]: -q + 0.1 <= 1 for q >= -0.9.
  EXPECT_TRUE(hasLine(r.out, "  0  left_jaw   revolute  base -> left     -0.9 .. 1 rad  3 rad/s   2 N m")) << r.out;
  const json d = json::parse(kin({"describe", folder + "/gripper.urdf", "--json"}).out);
  EXPECT_EQ(d["nmimic"], 1);
  EXPECT_TRUE(d["joints"][1]["q_index"].is_null());
  EXPECT_EQ(d["joints"][1]["mimic"], json({{"leader", "left_jaw"}, {"multiplier", -1.0}, {"offset", 0.1}}));
  std::filesystem::remove_all(folder);
}

TEST(HandarmKinDescribe, PackagePathFindsTheMeshes) {
  const std::string folder = temporaryDirectory("describe-package");
  std::filesystem::create_directories(folder + "/packages/gripper");
  std::ofstream(folder + "/packages/gripper/base.stl") << "solid base\nendsolid base\n";
  std::ofstream(folder + "/robot.urdf") << "<robot name='meshy'><link name='base'><collision><geometry><mesh "
                                           "filename='package://gripper/base.stl'/></geometry></collision></link>"
                                           "</robot>";
  const CommandResult without = kin({"describe", folder + "/robot.urdf"});
  EXPECT_EQ(without.exit_code, 2) << without.out;
  EXPECT_NE(without.err.find("package 'gripper' not found"), std::string::npos) << without.err;
  const CommandResult with = kin({"describe", folder + "/robot.urdf", "--package-path", folder + "/packages"});
  ASSERT_EQ(with.exit_code, 0) << with.err;
  EXPECT_EQ(lines(with.out).front(), "model meshy");
  EXPECT_TRUE(hasLine(with.out, "suggested groups (no hand): none, the model has no joint of its own")) << with.out;
  std::filesystem::remove_all(folder);
}

TEST(HandarmKinDescribe, BadInputExits2NamingTheFile) {
  const CommandResult missing = kin({"describe", "/nonexistent/robot.urdf"});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("/nonexistent/robot.urdf"), std::string::npos) << missing.err;
  EXPECT_TRUE(missing.out.empty()) << missing.out;
  const std::string folder = temporaryDirectory("describe-bad");
  std::ofstream(folder + "/broken.urdf") << "<robot name='x'><link name='a'>";
  const CommandResult broken = kin({"describe", folder + "/broken.urdf", "--json"});
  EXPECT_EQ(broken.exit_code, 2);
  EXPECT_NE(broken.err.find(folder + "/broken.urdf: malformed URDF"), std::string::npos) << broken.err;
  EXPECT_TRUE(broken.out.empty()) << broken.out;
  const CommandResult none = kin({"describe"});
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("ROBOT is required"), std::string::npos) << none.err;
  std::filesystem::remove_all(folder);
}

}  // namespace
}  // namespace handarm::test
