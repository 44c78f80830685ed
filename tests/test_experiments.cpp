// Runs as experiments, end to end through handarm-run: --set overrides (checked exactly like the file,
// errors naming the override, the resolved config in run.yaml) and sweeps over a grid of them (one run
// and folder per point, sweep.csv, the plot, the job lists for Slurm and GNU parallel).
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "run_command.hpp"
#include "test_files.hpp"

namespace handarm::test {
namespace {

namespace fs = std::filesystem;

const std::string kRun = std::string(HANDARM_BIN_DIR) + "/handarm-run";
const std::string kConfigs = HANDARM_CONFIGS_DIR;

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> result;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) result.push_back(line);
  return result;
}

class Experiments : public ::testing::Test {
 protected:
  const std::string folder_ = temporaryDirectory("experiments");

  // configs/planar_line.yaml shortened to `duration` s (its robot path made absolute).
  std::string planar(double duration) {
    std::string text = readFile(kConfigs + "/planar_line.yaml");
    text = std::regex_replace(text, std::regex("robot: robots/"), "robot: " + kConfigs + "/robots/");
    text = std::regex_replace(text, std::regex("  duration: 6.0"), "  duration: " + std::to_string(duration));
    const std::string path = folder_ + "/planar.yaml";
    std::ofstream(path) << text;
    return path;
  }

  // `handarm-run check CONFIG --set SETTING`: exit 2 and this message.
  void expectRefused(const std::string& setting, const std::string& message) {
    const CommandResult r = runCommand({kRun, "check", planar(0.1), "--set", setting});
    EXPECT_EQ(r.exit_code, 2) << setting << '\n' << r.out << r.err;
    EXPECT_EQ(r.err, "handarm-run: " + message + "\n") << setting;
  }
};

TEST_F(Experiments, SetIsCheckedExactlyLikeTheFileAndErrorsNameTheOverride) {
  expectRefused("controller.restoring_gain=abc",
                "--set controller.restoring_gain=abc: controller.restoring_gain: 'abc' is not a number");
  expectRefused("controller.restoring_gain=-1",
                "--set controller.restoring_gain=-1: controller.restoring_gain: -1 is out of range [0, 1e+06]");
  expectRefused("controller.restoring_gainz=1",
                "--set controller.restoring_gainz=1: controller.restoring_gainz: unknown key (expected scheme, "
                "period, arm_group, hand_group, gain, lambda, feed_forward, restoring_gain, hand_reference, "
                "limit_velocity, schedule, solver, max_step, switch_distance)");
  expectRefused("task.frame=palm",
                "--set task.frame=palm: task.frame: unknown frame 'palm' in " + kConfigs + "/robots/planar4.yaml");
  expectRefused("run.duration=0.0123",
                "--set run.duration=0.0123: run.duration: not a whole number of control periods (0.005 s): take "
                "0.01 or 0.015 s");
  // A section the file does not have is made by the override, and is then checked as a whole.
  expectRefused("force.sensor=tip", "--set force.sensor=tip: force: missing key 'desired'");
  expectRefused("plant.sensors[0].link=elbow",
                "--set plant.sensors[0].link=elbow: plant.sensors[0].link: unknown link 'elbow' in " + kConfigs +
                    "/robots/planar4.yaml");
  expectRefused("plant.sensors[3].link=tip", "--set plant.sensors[3].link=tip: plant.sensors[3]: " + folder_ +
                                                 "/planar.yaml has no such item (plant.sensors has 1 items)");
  expectRefused("run.duration.x=1", "--set run.duration.x=1: run.duration.x: run.duration in " + folder_ +
                                        "/planar.yaml is not a map, it holds no keys");
  expectRefused("run.duration", "--set run.duration: expected key.path=value (e.g. --set run.duration=2)");
  expectRefused("run..duration=1",
                "--set run..duration=1: 'run..duration' is not a key path (keys separated by '.', list items as [i]: "
                "plant.sensors[0].link)");
  expectRefused("task.point=[1, 2",
                "--set task.point=[1, 2: task.point: the value is not YAML: end of sequence flow not found");
  // The file's own errors still name the file, line and column.
  const std::string config = planar(0.1);
  std::ofstream(config, std::ios::app) << "  priority: 200\n";
  const CommandResult file_error = runCommand({kRun, "check", config, "--set", "run.duration=0.2"});
  EXPECT_EQ(file_error.exit_code, 2);
  EXPECT_EQ(file_error.err, "handarm-run: " + config + ":36:13: run.priority: 200 is out of range [0, 99]\n");
  const CommandResult twice =
      runCommand({kRun, "check", planar(0.1), "--set", "run.duration=0.2", "--set", "run.duration=0.3"});
  EXPECT_EQ(twice.err,
            "handarm-run: --set run.duration=0.3: run.duration: given twice (also --set run.duration=0.2)\n");
}

TEST_F(Experiments, SetChangesTheRunAndTheResolvedConfigIsSavedAsRunYaml) {
  const std::string config = planar(0.1);
  const CommandResult check = runCommand({kRun, "check", config, "--set", "run.duration=0.25"});
  EXPECT_EQ(check.exit_code, 0) << check.err;
  EXPECT_NE(check.out.find("50 ticks of 0.005 s"), std::string::npos) << check.out;
  const std::string output = folder_ + "/out";
  const CommandResult r =
      runCommand({kRun, config, "--inproc", "--output", output, "--set", "run.duration=0.05", "--set",
                  "controller.restoring_gain=[0.5, 1]", "--set", "controller.schedule.max_error=0.01"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(lines(readFile(output + "/state.csv")).size(), 1u + 11u);  // header, ticks 0..10
  const std::string saved = readFile(output + "/run.yaml");
  EXPECT_EQ(lines(saved).front(), "# " + config +
                                      " --set run.duration=0.05 --set controller.restoring_gain=[0.5, 1] --set "
                                      "controller.schedule.max_error=0.01");
  EXPECT_NE(saved.find("duration: 0.05\n"), std::string::npos) << saved;
  EXPECT_NE(saved.find("max_error: 0.01\n"), std::string::npos) << saved;
  // The saved file is a config of its own: it checks, and runs as the original with the overrides.
  const CommandResult again = runCommand({kRun, "check", output + "/run.yaml"});
  EXPECT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.out.find("10 ticks of 0.005 s"), std::string::npos) << again.out;
}

}  // namespace
}  // namespace handarm::test
