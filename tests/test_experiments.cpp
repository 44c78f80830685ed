// Runs as experiments, end to end through handarm-run: --set overrides (checked exactly like the file,
// errors naming the override, the resolved config in run.yaml) and sweeps over a grid of them (one run
// and folder per point, sweep.csv, the plot, the job lists for Slurm and GNU parallel).
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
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
// The keys a config's controller may have, as an unknown key's error lists them.
const std::string kControllerKeys =
    "scheme, period, arm_group, hand_group, gain, gain_directions, lambda, feed_forward, restoring_gain, "
    "hand_reference, limit_velocity, hand_keeps_remainder, schedule, solver, max_step, max_joint_step, "
    "increment_evaluation, switch_distance, stack, stack_damping";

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
                "--set controller.restoring_gainz=1: controller.restoring_gainz: unknown key, did you mean "
                "'restoring_gain'? (expected " +
                    kControllerKeys + ")");
  expectRefused("task.frame=palm", "--set task.frame=palm: task.frame: unknown frame 'palm' in " + kConfigs +
                                       "/robots/planar4.yaml (frames: base_link, link1, link2, link3, link4, tip)");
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

// The dynamic rule of the schedule (memo §7): its fractions below 1, one acceleration limit per hand joint, the
// latch it needs, each refused naming its key.
TEST_F(Experiments, TheDynamicRulesKeysAreCheckedWithTheKeyNamed) {
  expectRefused("controller.schedule.velocity_fraction=1",
                "--set controller.schedule.velocity_fraction=1: controller.schedule.velocity_fraction: 1 is out of "
                "range [0, 0.999]");
  expectRefused("controller.schedule.acceleration_limit=[1, 2, 3]",
                "--set controller.schedule.acceleration_limit=[1, 2, 3]: controller.schedule.acceleration_limit: "
                "expected one value or 2 (one per joint of group 'finger'), got 3");
  const CommandResult unlatched =
      runCommand({kRun, "check", planar(0.1), "--set", "controller.schedule.velocity_fraction=0.8", "--set",
                  "controller.schedule.latch=false"});
  EXPECT_EQ(unlatched.exit_code, 2);
  EXPECT_EQ(unlatched.err,
            "handarm-run: --set controller.schedule.latch=false: controller.schedule.latch: false: velocity_fraction "
            "and acceleration_fraction need latch: true (without the latch the hand would take the task back at the "
            "next step)\n");
}

// A stack of tasks below the config's (controller.stack): each item checked against the robot, naming it.
TEST_F(Experiments, TheStackOfTasksIsCheckedItemByItem) {
  expectRefused("controller.stack=[{kind: speed, frame: tip}]",
                "--set controller.stack=[{kind: speed, frame: tip}]: controller.stack[0].kind: 'speed' is not one of "
                "position, orientation, pose, posture");
  expectRefused("controller.stack=[{kind: orientation, frame: palm}]",
                "--set controller.stack=[{kind: orientation, frame: palm}]: controller.stack[0].frame: unknown frame "
                "'palm' in " +
                    kConfigs + "/robots/planar4.yaml (frames: base_link, link1, link2, link3, link4, tip)");
  expectRefused("controller.stack=[{kind: posture}]",
                "--set controller.stack=[{kind: posture}]: controller.stack[0]: a posture task needs its group or its "
                "joints (one)");
  expectRefused("controller.stack=[{kind: posture, joints: [joint1, jointX]}]",
                "--set controller.stack=[{kind: posture, joints: [joint1, jointX]}]: controller.stack[0].joints[1]: "
                "unknown joint 'jointX' in " +
                    kConfigs +
                    "/robots/planar4.yaml (joints: joint1, joint2, joint3, "
                    "joint4)");
  expectRefused("controller.stack=[{kind: posture, group: finger, posture: [1]}]",
                "--set controller.stack=[{kind: posture, group: finger, posture: [1]}]: controller.stack[0].posture: "
                "expected 2 values (one per joint: joint3, joint4), got 1");
  expectRefused("controller.stack=[{kind: position, frame: tip, priority: 1}]",
                "--set controller.stack=[{kind: position, frame: tip, priority: 1}]: controller.stack[0].priority: 1 "
                "is out of range [2, 100]");
}

// Fig. 8's planar line with the tip's orientation held below it: held within 0.01 rad (the four joints have room
// for it); with the arm's posture held above it (priority 2, the orientation 3) the orientation gives way, and
// figure.csv says by how much.
TEST_F(Experiments, ARunWithAStackReportsEachLowerTasksErrorInTheFigureTable) {
  const auto peak = [&](const std::string& stack, const std::string& column) {
    const std::string output = folder_ + "/stack";
    const CommandResult r = runCommand({kRun, planar(3.0), "--inproc", "--output", output, "--set", stack});
    EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
    const std::vector<std::string> rows = lines(readFile(output + "/figure.csv"));
    std::vector<std::string> header;
    std::stringstream names(rows.at(0));
    for (std::string name; std::getline(names, name, ',');) header.push_back(name);
    const auto at = std::find(header.begin(), header.end(), column);
    EXPECT_NE(at, header.end()) << rows.at(0);
    double largest = 0.0;
    for (size_t k = 1; k < rows.size() && at != header.end(); ++k) {
      std::stringstream fields(rows[k]);
      std::string field;
      for (auto i = header.begin(); i <= at; ++i) std::getline(fields, field, ',');
      largest = std::max(largest, std::stod(field));
    }
    return largest;
  };
  EXPECT_LT(peak("controller.stack=[{kind: orientation, frame: tip}]", "stack1_orientation_tip_error_rad"), 0.01);
  EXPECT_GT(peak("controller.stack=[{kind: posture, group: arm}, {kind: orientation, frame: tip, priority: 3}]",
                 "stack2_orientation_tip_error_rad"),
            0.1);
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

// The fields of a CSV row without quotes (the sweep's values here hold no comma).
std::vector<std::string> fields(const std::string& row) {
  std::vector<std::string> cells;
  std::istringstream in(row);
  for (std::string cell; std::getline(in, cell, ',');) cells.push_back(cell);
  if (!row.empty() && row.back() == ',') cells.emplace_back();
  return cells;
}

TEST_F(Experiments, SweepRunsEveryPointInItsOwnFolderAndTabulatesThem) {
  const std::string config = planar(0.05);
  const std::string output = folder_ + "/sweep";
  const CommandResult r = runCommand({kRun, "sweep", config, "--grid", "controller.restoring_gain=0.5,2", "--grid",
                                      "trajectory.displacement=[0, 0.3, 0],[0, 0.1, 0]", "--jobs", "2", "--output",
                                      output, "--plot", "max_error_m:trajectory.displacement"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const std::vector<std::string> rows = lines(readFile(output + "/sweep.csv"));
  ASSERT_EQ(rows.size(), 5u) << readFile(output + "/sweep.csv");
  EXPECT_EQ(rows[0],
            "point_name,controller.restoring_gain,trajectory.displacement,status_name,exit_code,wall_duration_s,"
            "max_error_m,rms_error_m,force_error_n,switch_count,first_switch_s,last_switch_s");
  const std::vector<std::string> names = {
      "0_restoring_gain-0.5_displacement-0__0.3__0", "1_restoring_gain-0.5_displacement-0__0.1__0",
      "2_restoring_gain-2_displacement-0__0.3__0", "3_restoring_gain-2_displacement-0__0.1__0"};
  std::vector<std::string> run_ids;
  for (size_t i = 0; i < names.size(); ++i) {
    const std::string row = rows[i + 1];
    EXPECT_EQ(
        row.rfind(names[i] + "," + (i < 2 ? "0.5" : "2") + ",\"[0, 0." + (i % 2 ? "1" : "3") + ", 0]\",completed,0,",
                  0),
        0u)
        << row;
    const fs::path point = fs::path(output) / "sweep" / names[i];
    EXPECT_EQ(lines(readFile(point / "state.csv")).size(), 1u + 11u) << point;
    EXPECT_NE(readFile(point / "run.yaml").find("restoring_gain: " + std::string(i < 2 ? "0.5" : "2")),
              std::string::npos);
    run_ids.push_back(lines(readFile(point / "state.csv"))[1]);
    // The tracking error is the summary's (its headline in mm, the table in m).
    const std::vector<std::string> cells = fields(row.substr(row.find("completed")));
    ASSERT_EQ(cells.size(), 9u) << row;
    EXPECT_GE(std::stod(cells[3]), std::stod(cells[4])) << "max below RMS: " << row;
    EXPECT_EQ(cells[5], "") << "no force loop, no force error: " << row;
  }
  EXPECT_NE(run_ids[0], run_ids[1]);  // each point a run id of its own (in state.csv's run_id column)
  EXPECT_NE(r.out.find("plot.py: " + output +
                       "/sweep_max_error_m.png: 2 curves of max_error_m against "
                       "trajectory.displacement"),
            std::string::npos)
      << r.out;
  EXPECT_GT(fs::file_size(output + "/sweep_max_error_m.png"), 5000u);
}

// The whole planar line (6 s): the schedule switches to the arm, at the time summary.txt says.
TEST_F(Experiments, SweepTabulatesTheScheduleSwitchesOfTheSummary) {
  const std::string output = folder_ + "/sweep";
  const CommandResult r = runCommand(
      {kRun, "sweep", planar(6.0), "--grid", "controller.schedule.max_error=0.005,0.01", "--output", output});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const std::vector<std::string> rows = lines(readFile(output + "/sweep.csv"));
  ASSERT_EQ(rows.size(), 3u);
  for (const std::string& row : {rows[1], rows[2]}) {
    const std::vector<std::string> cells = fields(row);
    ASSERT_EQ(cells.size(), 11u) << row;
    EXPECT_EQ(cells[8], "1") << "one switch: " << row;
    const std::string summary = readFile(output + "/sweep/" + cells[0] + "/summary.txt");
    std::smatch at;
    ASSERT_TRUE(std::regex_search(summary, at, std::regex("to arm at ([0-9.]+) s"))) << summary;
    EXPECT_NEAR(std::stod(cells[9]), std::stod(at[1]), 5e-4) << row;
    EXPECT_EQ(cells[9], cells[10]);
  }
}

// --isolated: each point as the four processes in its own network namespace, with the numbers of the
// in-process run.
TEST_F(Experiments, IsolatedSweepPointsRunAsProcessesAndMatchTheInProcessSweep) {
  const std::string config = planar(0.05);
  const std::vector<std::string> grid = {"--grid", "controller.restoring_gain=0.5,2", "--jobs", "2"};
  std::vector<std::string> isolated = {kRun, "sweep", config, "--isolated", "--output", folder_ + "/iso"};
  std::vector<std::string> inproc = {kRun, "sweep", config, "--output", folder_ + "/inproc"};
  isolated.insert(isolated.end(), grid.begin(), grid.end());
  inproc.insert(inproc.end(), grid.begin(), grid.end());
  const CommandResult a = runCommand(isolated);
  ASSERT_EQ(a.exit_code, 0) << a.out << a.err;
  ASSERT_EQ(runCommand(inproc).exit_code, 0);
  EXPECT_NE(readFile(folder_ + "/iso/sweep/0_restoring_gain-0.5.log").find(" on udpm://"), std::string::npos);
  const std::vector<std::string> a_rows = lines(readFile(folder_ + "/iso/sweep.csv"));
  const std::vector<std::string> b_rows = lines(readFile(folder_ + "/inproc/sweep.csv"));
  ASSERT_EQ(a_rows.size(), 3u);
  ASSERT_EQ(b_rows.size(), 3u);
  for (size_t i = 1; i < 3; ++i) {
    std::vector<std::string> x = fields(a_rows[i]), y = fields(b_rows[i]);
    x.erase(x.begin() + 4);  // wall_duration_s
    y.erase(y.begin() + 4);
    EXPECT_EQ(x, y) << a_rows[i] << '\n' << b_rows[i];
  }
}

TEST_F(Experiments, ASweepPointThatFailsIsNamedAndTheSweepExits1) {
  const std::string config = planar(0.05);
  const std::string output = folder_ + "/sweep";
  // Another run holds the folder of point 1: that point is refused, the others run.
  const fs::path held = fs::path(output) / "sweep" / "1_restoring_gain-2";
  fs::create_directories(held);
  const int lock = ::open((held / ".lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_EQ(flock(lock, LOCK_EX), 0);
  const CommandResult r =
      runCommand({kRun, "sweep", config, "--grid", "controller.restoring_gain=0.5,2", "--output", output});
  close(lock);
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("handarm-run: sweep point 1_restoring_gain-2: bad_input (exit 2), see " + output +
                       "/sweep/1_restoring_gain-2.log"),
            std::string::npos)
      << r.err;
  const std::vector<std::string> rows = lines(readFile(output + "/sweep.csv"));
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[1].rfind("0_restoring_gain-0.5,0.5,completed,0,", 0), 0u) << rows[1];
  EXPECT_EQ(rows[2].rfind("1_restoring_gain-2,2,bad_input,2,", 0), 0u) << rows[2];
}

TEST_F(Experiments, EveryPointIsCheckedBeforeAnyStartsAndABadGridIsNamed) {
  const std::string config = planar(0.05);
  const std::string output = folder_ + "/sweep";
  const auto expectRefused = [&](const std::vector<std::string>& arguments, const std::string& message) {
    std::vector<std::string> command = {kRun, "sweep", config, "--output", output};
    command.insert(command.end(), arguments.begin(), arguments.end());
    const CommandResult r = runCommand(command);
    EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
    EXPECT_EQ(r.err, "handarm-run: " + message + "\n");
    EXPECT_FALSE(fs::exists(output)) << "a point started";
  };
  expectRefused({"--grid", "controller.restoring_gain=0.5,1", "--grid", "controller.schedule.max_error=0.01,-1"},
                "--grid controller.schedule.max_error=0.01,-1 (point 1_restoring_gain-0.5_max_error--1): "
                "controller.schedule.max_error: -1 must be positive");
  expectRefused({"--grid", "controller.restoring_gainz=1,2"},
                "--grid controller.restoring_gainz=1,2 (point 0_restoring_gainz-1): controller.restoring_gainz: "
                "unknown key, did you mean 'restoring_gain'? (expected " +
                    kControllerKeys + ")");
  expectRefused({"--grid", "controller.restoring_gain"},
                "--grid controller.restoring_gain: expected KEY.PATH=V1,V2,... (e.g. --grid "
                "controller.restoring_gain=0.5,1,2)");
  expectRefused({"--grid", "controller.restoring_gain=1,,2"},
                "--grid controller.restoring_gain=1,,2: value 2 is empty");
  expectRefused({"--grid", "run.duration=0.05,0.1", "--grid", "run.duration=0.2"},
                "--grid run.duration=0.2: run.duration has a --grid already");
  expectRefused({"--grid", "run.duration=0.05,0.1", "--plot", "max_errors"},
                "--plot max_errors: unknown metric 'max_errors' (metrics: max_error_m, rms_error_m, force_error_n, "
                "switch_count, first_switch_s, last_switch_s)");
  expectRefused({"--grid", "run.duration=0.05,0.1", "--plot", "max_error_m:run.output"},
                "--plot max_error_m:run.output: 'run.output' is no --grid's key path");
}

TEST_F(Experiments, EmitWritesTheJobListsOfASchedulerInsteadOfRunning) {
  const std::string config = planar(0.05);
  const std::string output = folder_ + "/sweep";
  const CommandResult parallel = runCommand({kRun, "sweep", config, "--grid", "controller.restoring_gain=0.5,2",
                                             "--set", "run.duration=0.1", "--emit", "parallel", "--output", output});
  ASSERT_EQ(parallel.exit_code, 0) << parallel.err;
  EXPECT_FALSE(fs::exists(output + "/sweep.csv"));
  const std::vector<std::string> jobs = lines(readFile(output + "/sweep.parallel"));
  ASSERT_EQ(jobs.size(), 2u);
  EXPECT_EQ(jobs[1], "'" + kRun + "' '" + config + "' --set 'run.duration=0.1' --set 'controller.restoring_gain=2' " +
                         "--run-id 'planar-1' --output '" + output + "/sweep/1_restoring_gain-2' --inproc");
  const CommandResult slurm = runCommand({kRun, "sweep", config, "--grid", "controller.restoring_gain=0.5,2", "--jobs",
                                          "2", "--emit", "slurm", "--output", output});
  ASSERT_EQ(slurm.exit_code, 0) << slurm.err;
  const std::string script = readFile(output + "/sweep.slurm");
  EXPECT_NE(script.find("#SBATCH --array=0-1%2\n"), std::string::npos) << script;
  // The array task runs its point as the job list's line does.
  const CommandResult task = runCommand({"/usr/bin/env", "SLURM_ARRAY_TASK_ID=1", output + "/sweep.slurm"});
  EXPECT_EQ(task.exit_code, 0) << task.out << task.err;
  EXPECT_EQ(lines(readFile(output + "/sweep/1_restoring_gain-2/state.csv")).size(), 1u + 11u);
  EXPECT_FALSE(fs::exists(output + "/sweep/0_restoring_gain-0.5/state.csv"));
}

// Clusters refuse a job without their sbatch options: --sbatch passes them through, one CPU per task unless told.
// After the tasks ran, `sweep collect` writes sweep.csv from the points' folders and names the points that are
// missing (a task not run, or killed) or failed; the table equals the one the sweep writes when it runs them.
TEST_F(Experiments, SlurmJobsTakeSbatchOptionsAndCollectGathersTheirResults) {
  const std::string config = planar(0.05);
  const std::string output = folder_ + "/cluster";
  const std::vector<std::string> sweep = {
      kRun,       "sweep", config, "--grid", "controller.restoring_gain=0.5,2", "--set", "run.duration=0.1",
      "--output", output};
  std::vector<std::string> emit = sweep;
  emit.insert(emit.end(), {"--emit", "slurm", "--sbatch", "time=00:10:00", "--sbatch", "partition=short"});
  const CommandResult slurm = runCommand(emit);
  ASSERT_EQ(slurm.exit_code, 0) << slurm.err;
  EXPECT_NE(slurm.out.find("then handarm-run sweep collect " + output), std::string::npos) << slurm.out;
  const std::string script = readFile(output + "/sweep.slurm");
  EXPECT_NE(script.find("#SBATCH --time=00:10:00\n#SBATCH --partition=short\n#SBATCH --cpus-per-task=1\n"),
            std::string::npos)
      << script;
  EXPECT_NE(script.find("# Each node needs, at these paths: " + kRun), std::string::npos) << script;
  std::vector<std::string> four_cpus = emit;
  four_cpus.insert(four_cpus.end(), {"--sbatch", "cpus-per-task=4"});
  ASSERT_EQ(runCommand(four_cpus).exit_code, 0);
  EXPECT_EQ(readFile(output + "/sweep.slurm").find("--cpus-per-task=1"), std::string::npos);
  for (const std::string bad : {"time", "=1", "time=", "-time=1", "time=1\n#SBATCH --x=y"}) {
    std::vector<std::string> refused = sweep;
    refused.insert(refused.end(), {"--emit", "slurm", "--sbatch", bad});
    const CommandResult result = runCommand(refused);
    EXPECT_EQ(result.exit_code, 2) << bad;
    EXPECT_NE(result.err.find("expected KEY=VALUE, an sbatch option without its dashes"), std::string::npos)
        << result.err;
  }

  // Only task 1 has run: point 0 is missing.
  ASSERT_EQ(runCommand({"/usr/bin/env", "SLURM_ARRAY_TASK_ID=1", output + "/sweep.slurm"}).exit_code, 0);
  const CommandResult partial = runCommand({kRun, "sweep", "collect", output});
  EXPECT_EQ(partial.exit_code, 1) << partial.out << partial.err;
  EXPECT_NE(partial.err.find("sweep point 0_restoring_gain-0.5: missing: no run.json in its folder"), std::string::npos)
      << partial.err;
  std::vector<std::string> rows = lines(readFile(output + "/sweep.csv"));
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[1].rfind("0_restoring_gain-0.5,0.5,not_started,,", 0), 0u) << rows[1];
  EXPECT_EQ(rows[2].rfind("1_restoring_gain-2,2,completed,0,", 0), 0u) << rows[2];
  ASSERT_EQ(runCommand({"/usr/bin/env", "SLURM_ARRAY_TASK_ID=0", output + "/sweep.slurm"}).exit_code, 0);
  const CommandResult collected = runCommand({kRun, "sweep", "collect", output});
  EXPECT_EQ(collected.exit_code, 0) << collected.out << collected.err;
  const std::vector<std::string> collected_rows = lines(readFile(output + "/sweep.csv"));
  // The same numbers as a sweep that runs the points itself (the wall durations aside).
  const std::string here = folder_ + "/here";
  std::vector<std::string> run_here = sweep;
  run_here.back() = here;
  ASSERT_EQ(runCommand(run_here).exit_code, 0);
  const std::vector<std::string> here_rows = lines(readFile(here + "/sweep.csv"));
  ASSERT_EQ(collected_rows.size(), here_rows.size());
  const auto without_wall = [](const std::string& row) {
    return std::regex_replace(row, std::regex("^((?:[^,]*,){4})[^,]*"), "$1");
  };
  for (size_t i = 0; i < here_rows.size(); ++i) EXPECT_EQ(without_wall(collected_rows[i]), without_wall(here_rows[i]));

  EXPECT_EQ(runCommand({kRun, "sweep", "collect", folder_}).err,
            "handarm-run: sweep collect: " + folder_ +
                "/sweep.points.json: no such file (collect reads the folder that `sweep --emit` or a sweep wrote)\n");
  std::ofstream(output + "/sweep.points.json") << "{\"grids\": 3}";
  const CommandResult damaged = runCommand({kRun, "sweep", "collect", output});
  EXPECT_EQ(damaged.exit_code, 2);
  EXPECT_NE(damaged.err.find(output + "/sweep.points.json: not a point list of handarm-run"), std::string::npos)
      << damaged.err;
}

TEST_F(Experiments, PlotDrawsARunsTableAgainstTimeOrSaysWhatIsWrong) {
  const std::string output = folder_ + "/run";
  ASSERT_EQ(runCommand({kRun, planar(0.05), "--inproc", "--output", output}).exit_code, 0);
  // The joint angles: every column that ends in _rad (q1_rad or q_joint1_rad, as the vocabulary has them).
  const CommandResult r = runCommand({kRun, "plot", output, "--y", "q*_rad", "--output", folder_ + "/q.png"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("plot.py: " + folder_ + "/q.png: 4 curves of " + output + "/state.csv against t_s"),
            std::string::npos)
      << r.out;
  EXPECT_GT(fs::file_size(folder_ + "/q.png"), 5000u);
  const CommandResult table = runCommand({kRun, "plot", output, "--table", "states"});
  EXPECT_EQ(table.exit_code, 2);
  EXPECT_EQ(table.err, "plot.py: " + output +
                           ": no table 'states' (its tables: command, figure, force, gains, ik_status, run_control, "
                           "setpoint, state)\n");
  const CommandResult column = runCommand({kRun, "plot", output, "--y", "zz_*"});
  EXPECT_EQ(column.exit_code, 2);
  EXPECT_EQ(column.err.rfind("plot.py: " + output +
                                 "/state.csv: --y 'zz_*' matches no number column (its number "
                                 "columns: ",
                             0),
            0u)
      << column.err;
}

}  // namespace
}  // namespace handarm::test
