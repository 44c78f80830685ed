// Run configs: the shipped ones load with the values they say, and every file of the bad-config
// catalogue (tests/data/bad_configs, each naming parts of its expected message on its first lines) is refused
// with a message that names the file, the line and the key (or, what only the plant can see, by the
// plant built from it).
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "handarm/config/robot_config.hpp"
#include "handarm/config/scenario.hpp"
#include "handarm/model/kinematics.hpp"
#include "handarm/sim/plant.hpp"
#include "test_files.hpp"

namespace handarm::config {
namespace {

const std::string kConfigs = std::string(HANDARM_ROBOTS_DIR) + "/..";
const std::string kBadConfigs = std::string(HANDARM_TEST_DATA_DIR) + "/bad_configs";

TEST(Scenario, DefaultConfigIsThePumaFingerStraightLine) {
  const Scenario s = loadScenario(kConfigs + "/default.yaml");
  EXPECT_EQ(s.name, "puma_finger_line");
  EXPECT_EQ(std::filesystem::path(s.robot).filename(), "puma560_finger.yaml");
  EXPECT_EQ(s.task.kind, TaskKind::kPosition);
  EXPECT_EQ(s.task.frame, "f1_tip");
  EXPECT_EQ(s.controller.scheme, ControlScheme::kHandArm);
  EXPECT_EQ(s.controller.hand_group, "finger");
  EXPECT_EQ(s.controller.hand_arm.schedule.behaviour, ik::Behaviour::kHandFirstThenArm);
  EXPECT_TRUE(s.controller.hand_arm.schedule.latch);
  EXPECT_DOUBLE_EQ(s.controller.hand_arm.schedule.max_error, 0.002);
  EXPECT_DOUBLE_EQ(s.plant.dt, 0.005);  // a tick is a control period ...
  EXPECT_EQ(s.plant.substeps, 5);       // ... of five 1 ms physics steps
  EXPECT_EQ(s.ticks(), 1000);
  EXPECT_EQ(s.plant.initial_q.size(), 9);
  EXPECT_EQ(s.trajectory.displacement, Eigen::Vector3d(0, 0.12, 0));
  ASSERT_EQ(s.plant.sensors.size(), 1u);
  EXPECT_EQ(s.plant.sensors[0].link, "f1_tip");
  EXPECT_EQ(s.run.clock, ClockMode::kLockstep);
  EXPECT_EQ(s.run.output, "out/puma_finger_line");
}

TEST(Scenario, WholeHandConfigNamesTheHandTheThreeFingersAndTheDistanceChange) {
  const Scenario s = loadScenario(kConfigs + "/whole_hand_case3.yaml");
  EXPECT_EQ(s.task.kind, TaskKind::kWholeHand);
  EXPECT_EQ(s.task.dimension(), 9);
  EXPECT_EQ(s.task.hand_frame, "palm");
  EXPECT_EQ(s.task.fingers[0].group, "finger1");
  EXPECT_EQ(s.task.fingers[2].group, "thumb");
  EXPECT_EQ(s.task.fingers[2].tip_frame, "thumb_tip");
  EXPECT_EQ(s.task.fingers[2].point, Eigen::Vector3d::Zero());
  EXPECT_EQ(s.trajectory.distance_change, Eigen::Vector3d(0.003, -0.002, 0.0));
  EXPECT_EQ(s.trajectory.displacement, Eigen::Vector3d::Zero());
  EXPECT_EQ(s.controller.hand_group, "hand");
  EXPECT_EQ(s.controller.hand_arm.schedule.behaviour, ik::Behaviour::kArmOnly);
}

TEST(Scenario, FingerFigureConfigStepsToTheGoalWithOneSolverStepPerTick) {
  const Scenario s = loadScenario(kConfigs + "/finger_fig2.yaml");
  EXPECT_EQ(std::filesystem::path(s.robot).filename(), "shadow_index_unlimited.urdf");
  EXPECT_DOUBLE_EQ(s.plant.initial_q[0], -3.0);  // outside shadow_index.urdf's knuckle range
  EXPECT_EQ(s.controller.scheme, ControlScheme::kSolver);
  EXPECT_EQ(s.controller.solver, "switched");
  EXPECT_DOUBLE_EQ(s.controller.solver_settings.switched.near.dx_allowable, 0.001);  // Δx_max
  EXPECT_DOUBLE_EQ(s.controller.solver_settings.msdls.dx_allowable, 0.001);
  EXPECT_DOUBLE_EQ(s.controller.solver_settings.switched.switch_distance, 0.005);
  EXPECT_EQ(s.trajectory.duration, 0.0);  // a step
  EXPECT_EQ(s.plant.gravity, Eigen::Vector3d::Zero());
}

// controller.max_joint_step and increment_evaluation (the finger paper's eq. 7) reach msdls, jt-msdls and both
// phases of switched; by default Δq_max = π/4, evaluated every iteration.
TEST(Scenario, MaxJointStepAndIncrementEvaluationReachTheSolversOfEquation7) {
  const Scenario plain = loadScenario(kConfigs + "/finger_fig2.yaml");
  EXPECT_DOUBLE_EQ(plain.controller.solver_settings.switched.near.max_joint_step, M_PI / 4);
  EXPECT_EQ(plain.controller.solver_settings.msdls.increment_evaluation, ik::IncrementEvaluation::kEveryIteration);
  const Scenario s =
      loadScenario(kConfigs + "/finger_fig2.yaml", "",
                   {{"", "controller.max_joint_step", "0.01"}, {"", "controller.increment_evaluation", "once"}});
  const ik::SolverSettings& settings = s.controller.solver_settings;
  for (const double step :
       {settings.msdls.max_joint_step, settings.jt_msdls.max_joint_step, settings.switched.near.max_joint_step}) {
    EXPECT_DOUBLE_EQ(step, 0.01);
  }
  for (const ik::IncrementEvaluation evaluation :
       {settings.msdls.increment_evaluation, settings.jt_msdls.increment_evaluation,
        settings.switched.near.increment_evaluation}) {
    EXPECT_EQ(evaluation, ik::IncrementEvaluation::kOnce);
  }
}

// The memo's line with the whole Puma + Salisbury hand: the hand-arm scheme moves the arm and finger 1, so
// finger 2 and the thumb are held where initial_q (a map by joint name) puts them, and are no joints of the run.
TEST(Scenario, JointsInNeitherHandArmGroupAreHeldAtTheirStart) {
  std::string text = test::readFile(kConfigs + "/default.yaml");
  const auto replace = [&](const std::string& from, const std::string& to) {
    const size_t at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, text.find('\n', at) - at, to);
  };
  replace("robot:", "robot: " + std::string(HANDARM_ROBOTS_DIR) + "/puma560_salisbury.yaml");
  replace("initial_q:",
          "initial_q: {joint2: 0.7854, joint3: -3.1416, joint5: 0.7854, f1_joint2: 0.6, f1_joint3: 0.9, "
          "f2_joint2: 0.5, thumb_joint1: 0.3}");
  replace("hand_group:", "hand_group: finger1");
  const std::string path = test::temporaryDirectory("held") + "/line.yaml";
  std::ofstream(path) << text;
  const Scenario s = loadScenario(path);
  const model::Model& model = *s.model;
  ASSERT_EQ(model.nq(), 9);
  EXPECT_EQ(model.jointName(6), "f1_joint1");
  ASSERT_EQ(model.heldFrames().size(), 6u);
  const model::Frame& held = model.frame(model.frameIndex(model.frame(model.heldFrames()[1]).name));
  EXPECT_EQ(held.joint_name, "f2_joint2");
  EXPECT_EQ(held.held_type, model::JointType::kRevolute);
  EXPECT_DOUBLE_EQ(held.held_value, 0.5);
  Eigen::VectorXd expected_start = Eigen::VectorXd::Zero(9);
  expected_start << 0, 0.7854, -3.1416, 0, 0.7854, 0, 0, 0.6, 0.9;
  EXPECT_EQ(s.plant.initial_q, expected_start);
  // The held fingers stand where the whole robot puts them at the start.
  const model::Model whole = loadRobot(std::string(HANDARM_ROBOTS_DIR) + "/puma560_salisbury.yaml");
  Eigen::VectorXd whole_start = Eigen::VectorXd::Zero(whole.nq());
  for (int j = 0; j < model.nq(); ++j) whole_start[whole.jointIndex(model.jointName(j))] = s.plant.initial_q[j];
  whole_start[whole.jointIndex("f2_joint2")] = 0.5;
  whole_start[whole.jointIndex("thumb_joint1")] = 0.3;
  model::Data data(model), whole_data(whole);
  model::forwardKinematics(model, data, s.plant.initial_q);
  model::forwardKinematics(whole, whole_data, whole_start);
  for (const char* tip : {"f1_tip", "f2_tip", "thumb_tip"}) {
    EXPECT_LT((data.oMf[model.frameIndex(tip)].matrix() - whole_data.oMf[whole.frameIndex(tip)].matrix()).norm(), 1e-12)
        << tip;
  }
}

TEST(Scenario, EveryShippedConfigLoads) {
  int configs = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kConfigs)) {
    if (entry.path().extension() != ".yaml") continue;
    EXPECT_NO_THROW(loadScenario(entry.path().string())) << entry.path();
    ++configs;
  }
  EXPECT_GE(configs, 1);
}

// The parts of its message a bad config names on its first lines ("# expect: PART"), each to be found in it.
std::vector<std::string> expectedParts(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  const std::string prefix = "# expect: ";
  std::vector<std::string> parts;
  for (std::string line; std::getline(in, line) && line.rfind(prefix, 0) == 0;)
    parts.push_back(line.substr(prefix.size()));
  return parts;
}

void expectParts(const std::filesystem::path& file, const std::string& message) {
  const std::vector<std::string> parts = expectedParts(file);
  EXPECT_FALSE(parts.empty()) << file << " names no part of its message (# expect: ...)";
  for (const std::string& part : parts) EXPECT_NE(message.find(part), std::string::npos) << file << ": " << message;
}

TEST(Scenario, EveryBadConfigIsRefusedNamingFileLineAndKey) {
  int cases = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kBadConfigs)) {
    if (entry.path().extension() != ".yaml") continue;
    ++cases;
    const std::string path = entry.path().string();
    try {
      const Scenario scenario = loadScenario(path);
      try {  // a robot that starts inside an obstacle: handarm-run adds the file name
        const auto plant = sim::makePlant(*scenario.model, scenario.plant);  // the plant plant.type names
        ADD_FAILURE() << path << " was accepted";
      } catch (const sim::PlantError& e) {
        expectParts(entry.path(), e.what());
      }
    } catch (const ConfigError& e) {
      const std::string message = e.what();
      // file:line:col, or for a file that is no YAML text at all, the file and the offending byte
      const bool located = message.rfind(path + ":", 0) == 0 &&
                           (std::regex_search(message.substr(path.size()), std::regex("^:[0-9]+:[0-9]+: ")) ||
                            message.find(": not a text file") == path.size());
      EXPECT_TRUE(located) << path << ": " << message;
      expectParts(entry.path(), message);
    }
  }
  EXPECT_GE(cases, 30);
}

TEST(Scenario, OversizedAndMissingFilesAreRefusedBeforeParsing) {
  const std::string big = ::testing::TempDir() + "big.yaml";
  {
    std::ofstream out(big);
    out << "name: big\npadding: [";
    for (int i = 0; i < 2'000'000; ++i) out << "0, ";
    out << "0]\n";
  }
  try {
    loadScenario(big);
    FAIL() << "accepted a 10 MB config";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(big + ": the file holds"), std::string::npos) << e.what();
  }
  try {
    loadScenario("/nonexistent/run.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/run.yaml: cannot open the file (No such file or directory)");
  }
}

std::string refusal(const std::string& path) {
  try {
    loadScenario(path);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "accepted";
}

// A FIFO would block the reader until a writer comes, a device (/dev/zero) never ends.
TEST(Scenario, AConfigThatIsNotARegularFileIsRefusedBeforeReading) {
  const std::string fifo = ::testing::TempDir() + "fifo.yaml";
  std::filesystem::remove(fifo);
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(refusal(fifo), fifo + ": cannot open the file: not a regular file (a FIFO)");
  EXPECT_EQ(refusal("/dev/zero"), "/dev/zero: cannot open the file: not a regular file (a character device)");
  EXPECT_EQ(refusal(kConfigs), kConfigs + ": cannot open the file: not a regular file (a directory)");
  std::filesystem::remove(fifo);
}

// planar_line.yaml with its robot's path made absolute, `replace` replaced by `with`.
std::string planarLine(const std::string& replace = "", const std::string& with = "") {
  std::ifstream in(kConfigs + "/planar_line.yaml");
  std::stringstream text;
  text << in.rdbuf();
  std::string config = std::regex_replace(text.str(), std::regex("robot: "), "robot: " + kConfigs + "/");
  if (!replace.empty()) {
    const size_t at = config.find(replace);
    if (at == std::string::npos) throw std::invalid_argument("planar_line.yaml holds no '" + replace + "'");
    config.replace(at, replace.size(), with);
  }
  return config;
}

std::string writeConfig(const std::string& file, const std::string& text) {
  const std::string path = ::testing::TempDir() + file;
  std::ofstream(path) << text;
  return path;
}

TEST(Scenario, WithoutANameTheFileNameGivesOneMadeValid) {
  const std::string config = std::regex_replace(planarLine(), std::regex("\nname: [^\n]*"), "");
  const Scenario s = loadScenario(writeConfig("my run.yaml", config));
  EXPECT_EQ(s.name, "my_run");
  EXPECT_EQ(s.run.output, "out/my_run");
  const std::string long_name = std::string(60, 'a') + ".yaml";
  EXPECT_NE(refusal(writeConfig(long_name, config))
                .find(": (top level): no key 'name', and the file's name '" + std::string(43, 'a') +
                      "...' has 60 characters, more than the 43 a run's channel names leave (LCM's end at 63): "
                      "give a shorter name"),
            std::string::npos);
}

// LCM channel names end at 63 characters: a long name failed only after the processes had started.
TEST(Scenario, ANameLongerThanTheChannelNamesLeaveIsRefusedShortened) {
  const std::string name(900'000, 'n');
  const std::string path = writeConfig("long_name.yaml", planarLine("name: planar_line", "name: " + name));
  const std::string message = refusal(path);
  EXPECT_EQ(message, path + ":6:7: name: '" + std::string(43, 'n') +
                         "...' has 900000 characters, more than the 43 a "
                         "run's channel names leave (LCM's end at 63)");
  EXPECT_EQ(
      loadScenario(writeConfig("longest_name.yaml", planarLine("name: planar_line", "name: " + name.substr(0, 43))))
          .name.size(),
      43u);
}

// Each alias level repeats the one before ten times: walked through every alias, the check for repeated
// keys would visit 10^40 nodes.
TEST(Scenario, NestedAliasesAreCheckedForRepeatedKeysOnce) {
  std::string text = "a0: &a0 [{x: 1}, {x: 1}, {x: 1}, {x: 1}, {x: 1}, {x: 1}, {x: 1}, {x: 1}, {x: 1}, {x: 1}]\n";
  for (int level = 1; level <= 40; ++level) {
    const std::string previous = "*a" + std::to_string(level - 1);
    text += "a" + std::to_string(level) + ": &a" + std::to_string(level) + " [" + previous;
    for (int i = 1; i < 10; ++i) text += ", " + previous;
    text += "]\n";
  }
  const std::string path = writeConfig("aliases.yaml", text);
  EXPECT_EQ(refusal(path), path +
                               ":1:1: a0: unknown key (expected name, robot, initial_q, task, trajectory, force, "
                               "controller, plant, run)");
}

// A 900,000-character frame name gave a 900,157-character message: every value a config error quotes is cut to
// its first 80 characters and its length.
TEST(Scenario, AHugeValueIsQuotedByItsFirstCharactersAndItsLength) {
  const std::string huge(900'000, 'n');
  const std::string shown = "'" + std::string(80, 'n') + "...' (900000 characters)";
  for (const auto& [replace, with] :
       std::vector<std::pair<std::string, std::string>>{{"frame: tip", "frame: " + huge},
                                                        {"type: position", "type: " + huge},
                                                        {"duration: 6.0", "duration: " + huge}}) {
    const std::string message = refusal(writeConfig("huge_value.yaml", planarLine(replace, with)));
    EXPECT_NE(message.find(shown), std::string::npos) << message.substr(0, 300);
    EXPECT_LT(message.size(), 400u) << message.substr(0, 300);
  }
}

// yaml-cpp said only "bad file" of lists and maps nested deeper than it reads.
TEST(Scenario, DeeplyNestedYamlIsSaidToBeNestedTooDeeplyWithTheLimit) {
  const std::string nested = std::string(1000, '[') + std::string(1000, ']');
  const std::string path = writeConfig("nested.yaml", planarLine("run:\n", "deep: " + nested + "\nrun:\n"));
  const std::string message = refusal(path);
  EXPECT_EQ(message.rfind(path + ":", 0), 0u) << message;
  EXPECT_NE(message.find(": lists and maps nested too deeply (yaml-cpp stops at 500 levels)"), std::string::npos)
      << message;
  try {
    loadScenario(writeConfig("flat.yaml", planarLine()), "", {parseOverride("plant.gravity=" + nested)});
    ADD_FAILURE() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(": plant.gravity: the value is not YAML: lists and maps nested too deeply "
                                         "(yaml-cpp stops at 500 levels)"),
              std::string::npos)
        << e.what();
  }
}

TEST(Scenario, AnEmptyLcmUrlMeansTheDefault) {
  const Scenario s = loadScenario(writeConfig("empty_url.yaml", planarLine("run:\n", "run:\n  lcm_url: \"\"\n")));
  EXPECT_EQ(s.run.lcm_url, "");
}

}  // namespace
}  // namespace handarm::config
