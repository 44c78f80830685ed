// Every user mistake in building or querying a model gets a typed error with a message that names
// the input, the element and the value.
#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "handarm/config/robot_config.hpp"
#include "handarm/model/kinematics.hpp"
#include "handarm/sim/plant.hpp"
#include "test_support.hpp"

#include "test_files.hpp"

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

// An <inertial> of `mass` with the principal moments ixx, iyy, izz.
std::string inertial(const std::string& mass, const std::string& ixx, const std::string& iyy, const std::string& izz) {
  return "<inertial><mass value='" + mass + "'/><inertia ixx='" + ixx + "' iyy='" + iyy + "' izz='" + izz +
         "' ixy='0' ixz='0' iyz='0'/></inertial>";
}

const std::string kTwoLinks =
    robot(link("base") + link("arm") + link("tip") + joint("shoulder", "base", "arm") + joint("wrist", "arm", "tip"));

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
                   {"/nonexistent/robot.urdf: cannot open URDF file (No such file or directory)"});
}

// A FIFO would block the reader until a writer comes, a device never ends: neither is opened for reading.
TEST(ModelErrors, AFileThatIsNotARegularFileIsRefusedBeforeReading) {
  const std::string folder = test::temporaryDirectory("model-fifo");
  const std::string fifo = folder + "/robot.urdf";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  expectModelError([&] { Model::fromUrdfFile(fifo); }, Code::kFileNotFound,
                   {(fifo + ": cannot open URDF file: not a regular file (a FIFO)").c_str()});
  expectModelError([] { Model::fromUrdfFile("/dev/zero"); }, Code::kFileNotFound,
                   {"/dev/zero: cannot open URDF file: not a regular file (a character device)"});
  expectModelError([&] { Model::fromUrdfFile(folder); }, Code::kFileNotFound,
                   {(folder + ": cannot open URDF file: not a regular file (a directory)").c_str()});
  std::filesystem::remove_all(folder);
}

TEST(ModelErrors, AnOversizedFileIsRefusedBeforeReading) {
  const std::string folder = test::temporaryDirectory("model-big");
  const std::string big = folder + "/big.urdf";
  std::ofstream(big).close();
  std::filesystem::resize_file(big, 64 * 1024 * 1024 + 1);  // sparse: nothing written
  expectModelError([&] { Model::fromUrdfFile(big); }, Code::kMalformedUrdf,
                   {(big + ": URDF file holds more than 67108864 bytes").c_str()});
  std::filesystem::remove_all(folder);
}

// A 10,000-link chain overflowed the stack of the recursive walk; the walk has its own stack now, and
// a model of more than 256 links is refused before it is walked.
TEST(ModelErrors, AModelOfMoreLinksThanTheLimitIsRefusedAndOneAtTheLimitLoads) {
  const std::string folder = test::temporaryDirectory("model-chain");
  test::writeChainUrdf(folder + "/huge.urdf", 10'000);
  expectModelError([&] { Model::fromUrdfFile(folder + "/huge.urdf"); }, Code::kMalformedUrdf,
                   {(folder + "/huge.urdf: 10000 links, more than a robot may have (256)").c_str()});
  test::writeChainUrdf(folder + "/largest.urdf", 256);
  const Model largest = Model::fromUrdfFile(folder + "/largest.urdf");
  EXPECT_EQ(largest.nq(), 255);
  EXPECT_EQ(largest.frame(largest.nframes() - 1).name, "l255");  // depth first: the chain in order
  std::filesystem::remove_all(folder);
}

TEST(ModelErrors, PhysicalQuantitiesOutsideTheirRangesAreRefused) {
  const auto with_arm = [](const std::string& arm_link) {
    return robot(link("base") + arm_link + joint("shoulder", "base", "arm"));
  };
  expectModelError(
      [&] { Model::fromUrdfString(with_arm(link("arm", inertial("1e300", "1", "1", "1"))), {}, "m.urdf"); },
      Code::kInvalidInertia, {"m.urdf: link 'arm' has the mass 1e+300 kg", "in [0, 10000] kg"});
  expectModelError(
      [&] { Model::fromUrdfString(with_arm(link("arm", inertial("1", "1e300", "1", "1"))), {}, "i.urdf"); },
      Code::kInvalidInertia, {"i.urdf: link 'arm' has the mass 1 kg and inertia (ixx 1e+300"});
  const std::string far_joint = robot(link("base") + link("arm") +
                                      "<joint name='shoulder' type='revolute'><parent link='base'/><child link='arm'/>"
                                      "<origin xyz='1e300 0 0'/><axis xyz='0 0 1'/>"
                                      "<limit lower='-1' upper='1' effort='1' velocity='1'/></joint>");
  expectModelError([&] { Model::fromUrdfString(far_joint, {}, "o.urdf"); }, Code::kMalformedUrdf,
                   {"o.urdf: joint 'shoulder' has the origin (1e+300 0 0) m, outside [-1000, 1000] m"});
  const std::string huge_box = "<collision><geometry><box size='1e300 1 1'/></geometry></collision>";
  expectModelError([&] { Model::fromUrdfString(with_arm(link("arm", huge_box)), {}, "b.urdf"); }, Code::kMalformedUrdf,
                   {"b.urdf: link 'arm' has a collision shape of size 1e+300 m, more than 1000 m"});
}

TEST(ModelErrors, ANegativeEffortOrVelocityLimitIsRefusedNotTakenAsNone) {
  const auto limited = [](const std::string& effort, const std::string& velocity) {
    return robot(link("base") + link("arm") +
                 joint("shoulder", "base", "arm", "revolute",
                       "<limit lower='-1' upper='1' effort='" + effort + "' velocity='" + velocity + "'/>"));
  };
  expectModelError(
      [&] { Model::fromUrdfString(limited("-5", "1"), {}, "e.urdf"); }, Code::kInvalidLimits,
      {"e.urdf: joint 'shoulder' has the velocity limit 1 and effort limit -5: a limit cannot be negative"});
  expectModelError([&] { Model::fromUrdfString(limited("5", "-1"), {}, "v.urdf"); }, Code::kInvalidLimits,
                   {"v.urdf: joint 'shoulder' has the velocity limit -1 and effort limit 5"});
  EXPECT_TRUE(std::isinf(Model::fromUrdfString(limited("0", "0")).limits(0).effort));  // 0: no limit
}

TEST(ModelErrors, AMeshThatIsNotThereIsRefused) {
  const std::string folder = test::temporaryDirectory("model-mesh");
  const auto with_mesh = [](const std::string& file) {
    return robot(link("base", "<collision><geometry><mesh filename='" + file + "'/></geometry></collision>"));
  };
  { std::ofstream(folder + "/robot.urdf") << with_mesh("meshes/base.stl"); }
  expectModelError([&] { Model::fromUrdfFile(folder + "/robot.urdf"); }, Code::kFileNotFound,
                   {"robot.urdf: link 'base' has the mesh 'meshes/base.stl': no such file", "/meshes/base.stl"});
  std::filesystem::create_directory(folder + "/meshes");
  std::ofstream(folder + "/meshes/base.stl") << "solid base\nendsolid base\n";
  EXPECT_NO_THROW(Model::fromUrdfFile(folder + "/robot.urdf"));  // found next to the URDF
  expectModelError(
      [&] { Model::fromUrdfString(with_mesh("package://robot/base.stl"), {}, "p.urdf", PackageResolver()); },
      Code::kFileNotFound, {"p.urdf: link 'base' has the mesh 'package://robot/base.stl': package 'robot' not found"});
  std::filesystem::remove_all(folder);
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

TEST(ModelErrors, JointNamingAMissingParentIsMalformed) {
  expectModelError(
      [] { Model::fromUrdfString(robot(link("base") + link("arm") + joint("j", "ghost", "arm")), {}, "p.urdf"); },
      Code::kMalformedUrdf, {"p.urdf: malformed URDF", "parent link [ghost] of joint [j] not found"});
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
      robot(link("base") + link("arm", inertial("-1", "1", "1", "1")) + joint("j", "base", "arm"));
  expectModelError([&] { Model::fromUrdfString(negative_mass, {}, "mass.urdf"); }, Code::kInvalidInertia,
                   {"mass.urdf", "'arm'", "-1"});
  const std::string indefinite =
      robot(link("base") + link("arm", inertial("1", "1", "-1", "1")) + joint("j", "base", "arm"));
  expectModelError([&] { Model::fromUrdfString(indefinite, {}, "inertia.urdf"); }, Code::kInvalidInertia,
                   {"inertia.urdf", "'arm'", "not positive semi-definite"});
}

// urdfdom logs these and carries on without the element (the link would load massless, or without
// its collision shape): the loader refuses them.
TEST(ModelErrors, AnElementUrdfdomCannotParseIsRejectedNotDropped) {
  for (const char* mass : {"nan", "inf", "heavy"}) {
    expectModelError(
        [&] {
          Model::fromUrdfString(
              robot(link("base") + link("arm", inertial(mass, "1", "1", "1")) + joint("j", "base", "arm")), {},
              "m.urdf");
        },
        Code::kMalformedUrdf, {"m.urdf: malformed URDF", "mass [", "inertial element for Link [arm]"});
  }
  const std::string no_radius = "<collision><geometry><sphere/></geometry></collision>";
  expectModelError(
      [&] {
        Model::fromUrdfString(robot(link("base") + link("arm", no_radius) + joint("j", "base", "arm")), {}, "c.urdf");
      },
      Code::kMalformedUrdf, {"c.urdf: malformed URDF", "collision element for Link [arm]"});
}

// Kinematics needs no mass: a massless link loads (URDFs use them for tool and sensor frames). The
// plant, which does, refuses a moving one, still naming the file and the link.
TEST(ModelErrors, ZeroMassOrInertiaLoadsButThePlantRefusesItOnAMovingLink) {
  const Model zero_mass = Model::fromUrdfString(
      robot(link("base") + link("arm", inertial("0", "1", "1", "1")) + joint("j", "base", "arm")), {}, "zero.urdf");
  ASSERT_EQ(zero_mass.nq(), 1);
  EXPECT_EQ(zero_mass.frame(1).inertial.mass, 0.0);
  const Model zero_inertia = Model::fromUrdfString(
      robot(link("base") + link("arm", inertial("1", "0", "0", "0")) + joint("j", "base", "arm")), {}, "zero.urdf");
  const auto plantError = [](const Model& model) -> std::string {
    try {
      sim::Plant plant(model);
    } catch (const sim::PlantError& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_EQ(plantError(zero_mass),
            "zero.urdf: link 'arm' moves (joint 'j') but has mass 0 kg; a moving link needs a positive mass");
  EXPECT_EQ(plantError(zero_inertia),
            "zero.urdf: link 'arm' moves (joint 'j') but its inertia is not positive definite (principal moments "
            "(0, 0, 0) kg m^2); a moving link needs every principal moment positive");
}

TEST(ModelErrors, RevoluteOrPrismaticJointWithoutLimitsIsRejected) {
  for (const char* type : {"revolute", "prismatic"}) {
    expectModelError(
        [&] {
          Model::fromUrdfString(robot(link("base") + link("arm") + joint("j", "base", "arm", type, "")), {},
                                "nolimit.urdf");
        },
        Code::kMalformedUrdf, {"nolimit.urdf: malformed URDF", "Joint [j]", "limits"});
    // urdfdom reads a missing lower and upper as 0, which would freeze the joint.
    expectModelError(
        [&] {
          Model::fromUrdfString(
              robot(link("base") + link("arm") + joint("j", "base", "arm", type, "<limit effort='1' velocity='1'/>")),
              {}, "nolimit.urdf");
        },
        Code::kInvalidLimits, {"nolimit.urdf: joint 'j' has the empty range [0, 0]: its <limit> needs lower < upper"});
  }
}

TEST(ModelErrors, ContinuousJointNeedsNoLimits) {
  const Model model =
      Model::fromUrdfString(robot(link("base") + link("arm") + joint("j", "base", "arm", "continuous", "")));
  ASSERT_EQ(model.nq(), 1);
  EXPECT_EQ(model.limits(0).lower, -INFINITY);
  EXPECT_EQ(model.limits(0).upper, INFINITY);
}

TEST(ModelErrors, InvertedLimitsAreImpossible) {
  const std::string inverted =
      robot(link("base") + link("arm") +
            joint("j", "base", "arm", "revolute", "<limit lower='1' upper='-1' effort='1' velocity='1'/>"));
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
  expectModelError(
      [] {
        Model::fromUrdfString(kTwoLinks, {{"g", {}, "", ""}}, "two.urdf");
      },
      Code::kInvalidGroup, {"joint group 'g' needs either a list of joints or a chain (from, to), not neither"});
  expectModelError(
      [] {
        Model::fromUrdfString(kTwoLinks, {{"g", {"wrist"}, "base", "tip"}}, "two.urdf");
      },
      Code::kInvalidGroup, {"not both"});
  expectModelError(
      [] {
        Model::fromUrdfString(kTwoLinks, {{"g", {}, "tip", "base"}}, "two.urdf");
      },
      Code::kInvalidGroup, {"'tip' is not an ancestor of 'base'"});
  expectModelError(
      [] {
        Model::fromUrdfString(kTwoLinks, {{"g", {"wrist", "wrist"}, "", ""}}, "two.urdf");
      },
      Code::kInvalidGroup, {"names a joint twice"});
  expectModelError(
      [] {
        Model::fromUrdfString(kTwoLinks, {{"g", {"elbow"}, "", ""}}, "two.urdf");
      },
      Code::kUnknownJoint, {"unknown joint 'elbow'"});
}

TEST(ModelGroups, ChainAndListGroupsResolveToSortedJointIndices) {
  const Model model =
      Model::fromUrdfString(kTwoLinks, {{"all", {}, "base", "tip"}, {"list", {"wrist", "shoulder"}, "", ""}});
  EXPECT_EQ(model.group("all"), (std::vector<int>{0, 1}));
  EXPECT_EQ(model.group("list"), (std::vector<int>{0, 1}));
}

// A folder of this process's own: ctest may run this file's tests in parallel processes, which would
// otherwise overwrite each other's two.urdf.
const std::string& testFolder() {
  static const std::string folder = test::temporaryDirectory("model") + "/";
  return folder;
}

std::string writeFile(const std::string& name, const std::string& text) {
  const std::string path = testFolder() + name;
  std::ofstream(path) << text;
  return path;
}

TEST(RobotDescription, LoadsGroupsFromYaml) {
  const std::string urdf = writeFile("two.urdf", kTwoLinks);
  const std::string yaml =
      writeFile("two.yaml", "urdf: two.urdf\ngroups:\n  arm: {from: base, to: arm}\n  hand: [wrist]\n");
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
  expectConfigError("urdf: two.urdf\ncolour: red\n",
                    ":2:1: colour: unknown key (expected urdf, package_paths, attach, groups)");
  expectConfigError("groups: {}\n", ":1:1: (top level): missing key 'urdf'");
  expectConfigError("urdf: two.urdf\ngroups:\n  arm: {from: base, too: arm}\n",
                    ":3:21: groups.arm.too: unknown key, did you mean 'to'? (expected from, to)");
  expectConfigError("urdf: two.urdf\ngroups:\n  arm: 3\n",
                    ":3:8: groups.arm: expected a list of joint names or {from: LINK, to: LINK}");
  expectConfigError("urdf: [two.urdf\n", ":2:1: end of sequence flow not found");
  expectConfigError("urdf: two.urdf\ngroups:\n  arm: [elbow]\n",
                    ": " + testFolder() + "two.urdf: unknown joint 'elbow' (moving joints: shoulder, wrist)");
}

}  // namespace
}  // namespace handarm::model
