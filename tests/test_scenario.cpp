// Run configs: the shipped ones load with the values they say, and every file of the bad-config
// catalogue (tests/data/bad_configs, each naming its expected message on its first line) is refused
// with a message that names the file, the line and the key (or, what only the plant can see, by the
// plant built from it).
#include <filesystem>
#include <fstream>
#include <regex>

#include <gtest/gtest.h>

#include "handarm/config/robot_config.hpp"
#include "handarm/config/scenario.hpp"
#include "handarm/sim/plant.hpp"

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

TEST(Scenario, EveryShippedConfigLoads) {
  int configs = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kConfigs)) {
    if (entry.path().extension() != ".yaml") continue;
    EXPECT_NO_THROW(loadScenario(entry.path().string())) << entry.path();
    ++configs;
  }
  EXPECT_GE(configs, 1);
}

std::string expectedMessage(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::string first;
  std::getline(in, first);
  const std::string prefix = "# expect: ";
  return first.rfind(prefix, 0) == 0 ? first.substr(prefix.size()) : "";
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
        const sim::Plant plant(loadRobotOrUrdf(scenario.robot), scenario.plant);
        ADD_FAILURE() << path << " was accepted";
      } catch (const sim::PlantError& e) {
        EXPECT_NE(std::string(e.what()).find(expectedMessage(entry.path())), std::string::npos) << path << ": " << e.what();
      }
    } catch (const ConfigError& e) {
      const std::string message = e.what();
      // file:line:col, or for a file that is no YAML text at all, the file and the offending byte
      const bool located = message.rfind(path + ":", 0) == 0 &&
                           (std::regex_search(message.substr(path.size()), std::regex("^:[0-9]+:[0-9]+: ")) ||
                            message.find(": not a text file") == path.size());
      EXPECT_TRUE(located) << path << ": " << message;
      EXPECT_NE(message.find(expectedMessage(entry.path())), std::string::npos) << path << ": " << message;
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
    loadScenario("/dev/zero");  // endless, with no size to check first
    FAIL() << "accepted /dev/zero";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "/dev/zero: the file holds more than the 1048576 bytes a config may");
  }
  try {
    loadScenario("/nonexistent/run.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/run.yaml: cannot open the file");
  }
}

}  // namespace
}  // namespace handarm::config
