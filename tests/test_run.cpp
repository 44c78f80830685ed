// handarm-run end to end: the four real processes on real UDP multicast inside the private network
// namespace ctest gives this test (tools/in-netns.sh), against the in-process run, two runs at once,
// a run split across two launchers (--only), replay of the .lcmlog, kill -9 of every process and of
// the launcher, and the catalogue of bad configs.
#include <dirent.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sched.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "handarm/config/robot_config.hpp"
#include "handarm/runtime/run_plan.hpp"
#include "handarm/transport/bus.hpp"
#include "handarm/transport/channels.hpp"
#include "handarm/transport/event_log.hpp"
#include "handarm/transport/messages.hpp"
#include "handarm/transport/udpm_receiver.hpp"
#include "lcm_samples.hpp"
#include "run_command.hpp"
#include "test_files.hpp"

namespace handarm::test {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

const std::string kRun = std::string(HANDARM_BIN_DIR) + "/handarm-run";
const std::string kConfigs = HANDARM_CONFIGS_DIR;

// The per-tick tables that must not depend on how the run was split (run_control.csv holds the
// launcher's START and wall-clock stamps; ik_status.csv the solver's wall time).
const std::vector<std::string> kTickTables = {"state.csv", "command.csv", "setpoint.csv",
                                              "gains.csv", "force.csv",   "figure.csv"};

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> result;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) result.push_back(line);
  return result;
}

// The column `name` of a CSV file, header excluded.
std::vector<std::string> column(const fs::path& path, const std::string& name) {
  const std::vector<std::string> rows = lines(readFile(path));
  std::vector<std::string> values;
  if (rows.empty()) return values;
  const auto fields = [](const std::string& row) {
    std::vector<std::string> cells;
    std::istringstream in(row);
    for (std::string cell; std::getline(in, cell, ',');) cells.push_back(cell);
    return cells;
  };
  const std::vector<std::string> header = fields(rows[0]);
  const auto index = static_cast<size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  for (size_t r = 1; r < rows.size(); ++r) {
    const std::vector<std::string> cells = fields(rows[r]);
    values.push_back(index < cells.size() ? cells[index] : "<missing>");
  }
  return values;
}

// ik_status.csv without its solver_us column (wall time).
std::string withoutSolverTime(const fs::path& path) {
  std::string text;
  for (const std::string& row : lines(readFile(path)))
    text += std::regex_replace(row, std::regex("^(([^,]*,){5})[^,]*,"), "$1") + '\n';
  return text;
}

// A copy of configs/<name>.yaml in `folder` with the robot path made absolute and run.duration and
// controller.period replaced, for runs long enough to be interrupted.
std::string configVariant(const std::string& name, const std::string& folder, double duration) {
  std::string text = readFile(kConfigs + "/" + name + ".yaml");
  text = std::regex_replace(text, std::regex("robot: robots/"), "robot: " + kConfigs + "/robots/");
  const size_t run = text.find("\nrun:");
  const size_t at = text.find("duration:", run);
  const size_t end = text.find('\n', at);
  text.replace(at, end - at, "duration: " + std::to_string(duration));
  const std::string path = folder + "/" + name + "_long.yaml";
  std::ofstream(path) << text;
  return path;
}

// `config` with `keys` ("name: value" lines) added to its run block.
std::string withRunKeys(const std::string& config, const std::string& keys) {
  std::string text = readFile(config);
  text.replace(text.find("\nrun:\n") + 6, 0, keys);
  const std::string path = config.substr(0, config.size() - 5) + "_keys.yaml";
  std::ofstream(path) << text;
  return path;
}

// handarm-run and its programs in a folder of their own, with a supervisor that refuses its start as on
// bad input (exit 2): a start that fails after handarm-run's own checks passed.
std::string runWithARefusingSupervisor(const std::string& folder) {
  const fs::path bin = fs::path(folder) / "bin";
  fs::create_directories(bin);
  for (const char* program : {"handarm-run", "handarm-logger", "handarm-plant", "handarm-ik"}) {
    std::error_code error;
    fs::create_hard_link(fs::path(HANDARM_BIN_DIR) / program, bin / program, error);
    if (error) fs::copy_file(fs::path(HANDARM_BIN_DIR) / program, bin / program);
  }
  std::ofstream(bin / "handarm-supervisor") << "#!/bin/sh\necho 'handarm-supervisor: refused' >&2\nexit 2\n";
  fs::permissions(bin / "handarm-supervisor", fs::perms::owner_all);
  return (bin / "handarm-run").string();
}

// The tables a clean run and a run with lost or hostile messages share exactly (ik_status counts the
// dropped inputs, run_control holds wall-clock stamps).
void expectSameLoopTables(const fs::path& a, const fs::path& b) {
  for (const std::string& table : kTickTables) {
    ASSERT_TRUE(fs::exists(a / table)) << a / table;
    EXPECT_EQ(readFile(a / table), readFile(b / table)) << table << " differs between " << a << " and " << b;
  }
}

void expectSameTickTables(const fs::path& a, const fs::path& b) {
  expectSameLoopTables(a, b);
  EXPECT_EQ(withoutSolverTime(a / "ik_status.csv"), withoutSolverTime(b / "ik_status.csv"));
}

// A launcher started in the background, its output in a file.
struct Background {
  pid_t pid = -1;
  std::string output;
};

// `ignore_hangup`: started as nohup starts it, SIGHUP ignored.
Background start(const std::vector<std::string>& argv, const std::string& output, bool ignore_hangup = false) {
  Background launched{fork(), output};
  if (launched.pid == 0) {
    if (ignore_hangup) signal(SIGHUP, SIG_IGN);
    const int fd = ::open(output.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  return launched;
}

// The exit code (128 + signal if killed), or -1 if it did not exit within `timeout`.
int waitFor(pid_t pid, std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  do {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    std::this_thread::sleep_for(5ms);
  } while (Clock::now() < deadline);
  return -1;
}

// Live (not zombie) processes whose parent is `parent`, by their command name (handarm-plant, ...).
std::vector<std::pair<pid_t, std::string>> childrenOf(pid_t parent) {
  std::vector<std::pair<pid_t, std::string>> children;
  for (const fs::directory_entry& entry : fs::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    const std::string stat = readFile(entry.path() / "stat");
    const size_t open = stat.find('('), close = stat.rfind(')');
    if (open == std::string::npos || close == std::string::npos) continue;
    std::istringstream rest(stat.substr(close + 2));
    char state = 0;
    pid_t ppid = 0;
    rest >> state >> ppid;
    if (ppid == parent && state != 'Z') children.emplace_back(std::stoi(name), stat.substr(open + 1, close - open - 1));
  }
  return children;
}

bool alive(pid_t pid) {
  const std::string stat = readFile("/proc/" + std::to_string(pid) + "/stat");
  if (stat.empty()) return false;
  return stat[stat.rfind(')') + 2] != 'Z';
}

size_t rowsIn(const fs::path& path) { return lines(readFile(path)).size(); }

// The errno of a bind of `port` without SO_REUSEADDR, as another launcher's choice of ports or a socket that the
// kernel gives a free port (ephemeral: an unbound socket's first send) would take it; 0 if the bind succeeds.
int plainBindError(int port) {
  const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_ANY);
  address.sin_port = htons(static_cast<uint16_t>(port));
  const int error = bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) == 0 ? 0 : errno;
  close(fd);
  return error;
}

// The UDP port of a run's URL, as its run.env says.
int runPort(const fs::path& output) {
  std::smatch port;
  const std::string env = readFile(output / "run.env");
  return std::regex_search(env, port, std::regex("LCM_DEFAULT_URL=udpm://[0-9.]+:([0-9]+)")) ? std::stoi(port[1]) : -1;
}

// The live processes whose command line names `text` (a test's folder: every process of a run or sweep there).
std::vector<std::pair<pid_t, std::string>> processesNaming(const std::string& text) {
  std::vector<std::pair<pid_t, std::string>> found;
  for (const fs::directory_entry& entry : fs::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::string command = readFile(entry.path() / "cmdline");
    if (command.find(text) == std::string::npos || !alive(std::stoi(name))) continue;
    std::replace(command.begin(), command.end(), '\0', ' ');
    found.emplace_back(std::stoi(name), command);
  }
  return found;
}

// Waits until the run's state table holds `rows` rows (and all four processes run).
void awaitRows(const Background& launcher, const fs::path& output, size_t rows) {
  const auto deadline = Clock::now() + 20s;
  while ((rowsIn(output / "state.csv") < rows || childrenOf(launcher.pid).size() < 4) && Clock::now() < deadline) {
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_GE(rowsIn(output / "state.csv"), rows) << readFile(launcher.output);
}

// Every row of the tick tables parses and the ticks run 0, 1, 2, ... without a gap.
void expectWholeTicks(const fs::path& output) {
  for (const std::string table : {"state.csv", "command.csv", "ik_status.csv"}) {
    const std::string text = readFile(output / table);
    ASSERT_FALSE(text.empty()) << table;
    EXPECT_EQ(text.back(), '\n') << table << " ends in a cut row";
    const std::vector<std::string> ticks = column(output / table, "tick");
    for (size_t k = 0; k < ticks.size(); ++k) ASSERT_EQ(ticks[k], std::to_string(k)) << table << " row " << k + 1;
  }
}

class HandarmRun : public ::testing::Test {
 protected:
  const std::string folder_ = temporaryDirectory("run");

  // A new run key for the launchers of a run across hosts, as a user makes one.
  std::string newKeyFile(const std::string& name) const {
    const std::string path = folder_ + "/" + name + ".key";
    const CommandResult made = runCommand({kRun, "key", path});
    EXPECT_EQ(made.exit_code, 0) << made.out << made.err;
    return path;
  }
};

TEST_F(HandarmRun, DefaultRunAsFourProcessesEqualsTheInProcessRunByteForByte) {
  const CommandResult processes =
      runCommand({kRun, kConfigs + "/default.yaml", "--run-id", "e2e", "--output", folder_ + "/processes"});
  ASSERT_EQ(processes.exit_code, 0) << processes.out << processes.err;
  EXPECT_NE(processes.out.find("run puma_finger_line (run id e2e): completed"), std::string::npos) << processes.out;
  for (const char* name : {"plant | ", "ik | ", "supervisor | ", "logger | "}) {
    EXPECT_NE(processes.out.find(name), std::string::npos) << name << " has no prefixed output:\n" << processes.out;
  }
  const CommandResult inproc =
      runCommand({kRun, kConfigs + "/default.yaml", "--inproc", "--run-id", "e2e", "--output", folder_ + "/inproc"});
  ASSERT_EQ(inproc.exit_code, 0) << inproc.out << inproc.err;
  expectSameTickTables(folder_ + "/processes", folder_ + "/inproc");
  EXPECT_EQ(rowsIn(folder_ + "/processes/state.csv"), 1u + 1001u);  // header + ticks 0..1000 of 5 s at 5 ms
  expectWholeTicks(folder_ + "/processes");
  for (const char* log : {"plant.log", "ik.log", "supervisor.log", "logger.log"}) {
    EXPECT_TRUE(fs::exists(fs::path(folder_) / "processes" / log)) << log;
  }
  EXPECT_EQ(readFile(folder_ + "/processes/summary.txt"),
            processes.out.substr(processes.out.find("run puma_finger_line")));
}

// The header of a CSV file, split at its commas.
std::vector<std::string> headerOf(const fs::path& path) {
  std::vector<std::string> names;
  std::istringstream in(lines(readFile(path)).at(0));
  for (std::string name; std::getline(in, name, ',');) names.push_back(name);
  return names;
}

// run.json of a four-process and of an in-process run: what the config, the robot and the tables say.
TEST_F(HandarmRun, RunJsonSaysWhatTheRunWasAsTheConfigAndTheTablesDo) {
  const std::string config = configVariant("planar_line", folder_, 0.5);
  for (const std::string mode : {"processes", "inproc"}) {
    SCOPED_TRACE(mode);
    const fs::path output = fs::path(folder_) / mode;
    std::vector<std::string> argv = {kRun, config, "--run-id", "record", "--output", output.string()};
    if (mode == "inproc") argv.push_back("--inproc");
    const double before = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
    const CommandResult r = runCommand(argv);
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
    const nlohmann::json record = nlohmann::json::parse(readFile(output / "run.json"));
    EXPECT_EQ(record.at("format"), "handarm-run/1");
    EXPECT_EQ(record.at("run_id"), "record");
    EXPECT_EQ(record.at("scenario"), "planar_line");
    EXPECT_EQ(record.at("mode"), mode);
    // The hash of the validated copy's bytes, as sha256sum says.
    const CommandResult sum = runCommand({"/usr/bin/sha256sum", (output / "run.yaml").string()});
    EXPECT_EQ(record.at("config").at("sha256"), sum.out.substr(0, 64));
    EXPECT_EQ(record.at("config").at("resolved").at("controller").at("period"), 0.005);
    EXPECT_EQ(record.at("config").at("resolved").at("run").at("duration"), 0.5);
    // The robot's joints in the order and with the names of the state table's columns.
    std::vector<std::string> joints;
    for (const auto& joint : record.at("robot").at("joints")) {
      joints.push_back(joint.at("name"));
      EXPECT_EQ(joint.at("type"), "revolute");
      EXPECT_LT(joint.at("lower").get<double>(), joint.at("upper").get<double>());
    }
    std::vector<std::string> state_positions;
    for (const std::string& name : headerOf(output / "state.csv")) {
      if (name.rfind("q_", 0) == 0) state_positions.push_back(name.substr(2, name.size() - 6));
    }
    EXPECT_EQ(joints, state_positions);
    EXPECT_EQ(joints, (std::vector<std::string>{"joint1", "joint2", "joint3", "joint4"}));
    EXPECT_EQ(record.at("robot").at("groups").at("arm"), (std::vector<std::string>{"joint1", "joint2"}));
    EXPECT_EQ(record.at("robot").at("groups").at("finger"), (std::vector<std::string>{"joint3", "joint4"}));
    EXPECT_NE(std::find(record.at("robot").at("frames").begin(), record.at("robot").at("frames").end(), "tip"),
              record.at("robot").at("frames").end());
    EXPECT_TRUE(
        std::regex_match(record.at("versions").at("handarm").get<std::string>(), std::regex("\\d+\\.\\d+\\.\\d+")));
    EXPECT_EQ(record.at("versions").at("lcm"), "1.3.1");
    for (const char* library : {"ode", "eigen"})
      EXPECT_FALSE(record.at("versions").at(library).get<std::string>().empty());
    const double start = record.at("start_wall_time_s"), end = record.at("end_wall_time_s");
    EXPECT_GE(start, before - 1);
    EXPECT_LE(start, end);
    EXPECT_EQ(record.at("exit").at("code"), 0);
    EXPECT_EQ(record.at("exit").at("name"), "completed");
    // The summary's numbers: the ticks of the IK's table, its largest tracking error.
    const nlohmann::json& summary = record.at("summary");
    EXPECT_EQ(summary.at("ticks_count").get<size_t>(), rowsIn(output / "ik_status.csv") - 1);
    EXPECT_EQ(summary.at("expected_ticks_count"), 101);
    double max_error = 0;
    for (const std::string& value : column(output / "ik_status.csv", "tracking_error_m"))
      max_error = std::max(max_error, std::stod(value));
    EXPECT_DOUBLE_EQ(summary.at("max_tracking_error_m").get<double>(), max_error);
    EXPECT_EQ(summary.at("ik_dropped_messages_count"), 0);
    EXPECT_TRUE(summary.at("gaps").empty());
    EXPECT_FALSE(summary.contains("real_time"));  // lockstep
    std::vector<std::string> files;
    for (const auto& entry : fs::directory_iterator(output)) {
      if (entry.path().filename().string()[0] != '.') files.push_back(entry.path().filename().string());
    }
    std::sort(files.begin(), files.end());
    EXPECT_EQ(record.at("files"), files);
    // The wall clock in wall_time_s, t_s the simulated time of the tick.
    const std::vector<std::string> starts = column(output / "run_control.csv", "t_s");
    if (mode == "processes") {
      ASSERT_FALSE(starts.empty());
      EXPECT_EQ(starts.front(), "0");
      EXPECT_GE(std::stod(column(output / "run_control.csv", "wall_time_s").front()), before - 1);
    }
    const std::vector<std::string> beats = column(output / "heartbeat.csv", "t_s");
    const std::vector<std::string> beat_ticks = column(output / "heartbeat.csv", "tick");
    for (size_t i = 0; i < beats.size(); ++i) {
      if (beat_ticks[i] == "-1") {
        EXPECT_EQ(beats[i], "nan");
      } else {
        EXPECT_NEAR(std::stod(beats[i]), std::stod(beat_ticks[i]) * 0.005, 1e-12);
      }
    }
  }
}

// As the README's first command runs it: the config by a path relative to the working folder (the
// processes resolve the robot from --config-dir, an absolute path: the same robot all the same).
TEST_F(HandarmRun, AConfigGivenByARelativePathRunsAsFourProcesses) {
  const std::string repository = fs::path(kConfigs).parent_path().string();
  const CommandResult r =
      runCommand({"/bin/sh", "-c",
                  "cd '" + repository + "' && '" + kRun + "' configs/planar_line.yaml --output '" + folder_ + "/run'"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(rowsIn(folder_ + "/run/state.csv"), 1u + 1201u);
}

// `config` (under configs/) as four processes and in process: the same tables, `ticks` rows each.
void expectProcessesEqualInProcess(const std::string& folder, const std::string& config, size_t ticks) {
  const CommandResult processes =
      runCommand({kRun, kConfigs + "/" + config, "--run-id", "e2e", "--output", folder + "/processes"});
  ASSERT_EQ(processes.exit_code, 0) << processes.out << processes.err;
  const CommandResult inproc =
      runCommand({kRun, kConfigs + "/" + config, "--inproc", "--run-id", "e2e", "--output", folder + "/inproc"});
  ASSERT_EQ(inproc.exit_code, 0) << inproc.out << inproc.err;
  expectSameTickTables(folder + "/processes", folder + "/inproc");
  EXPECT_EQ(rowsIn(folder + "/processes/state.csv"), 1u + ticks);
}

TEST_F(HandarmRun, PlanarRunAsFourProcessesEqualsTheInProcessRunByteForByte) {
  expectProcessesEqualInProcess(folder_, "planar_line.yaml", 1201);
}

// The whole hand's nine-valued set-points (object pose, fingertip distances) across the processes.
TEST_F(HandarmRun, WholeHandRunAsFourProcessesEqualsTheInProcessRunByteForByte) {
  expectProcessesEqualInProcess(folder_, "whole_hand_case3_hand.yaml", 1001);
  EXPECT_NE(readFile(folder_ + "/processes/figure.csv").find(",x_d12_m,"), std::string::npos);
}

// plant.type kinematic (the memo's ideal system) as four processes and in process: the same tables; the tip
// reaches the wall of Fig. 9 and the spring wall's force comes through the sensor messages and the logger.
TEST_F(HandarmRun, KinematicPlantRunsAsFourProcessesAndInProcess) {
  const std::vector<std::string> keys = {"--set", "plant.type=kinematic", "--set", "run.duration=5.0", "--run-id",
                                         "e2e"};
  std::vector<std::string> processes = {kRun, kConfigs + "/memo_fig9.yaml", "--output", folder_ + "/processes"};
  processes.insert(processes.end(), keys.begin(), keys.end());
  std::vector<std::string> inproc = {kRun, kConfigs + "/memo_fig9.yaml", "--inproc", "--output", folder_ + "/inproc"};
  inproc.insert(inproc.end(), keys.begin(), keys.end());
  const CommandResult four = runCommand(processes);
  ASSERT_EQ(four.exit_code, 0) << four.out << four.err;
  const CommandResult one = runCommand(inproc);
  ASSERT_EQ(one.exit_code, 0) << one.out << one.err;
  expectSameTickTables(folder_ + "/processes", folder_ + "/inproc");
  EXPECT_EQ(rowsIn(folder_ + "/processes/state.csv"), 1u + 1001u);
  const std::vector<std::string> force = column(folder_ + "/processes/force.csv", "tip_base_fx_n");
  EXPECT_EQ(force.front(), "0");
  EXPECT_LT(std::stod(force.back()), -1.0) << "the tip pushes on the wall at the end";
  EXPECT_NE(readFile(folder_ + "/processes/run.yaml").find("type: kinematic"), std::string::npos);
}

// run.priority: the plant, the IK and the supervisor (whose set-points the IK needs two ticks ahead) under
// SCHED_FIFO (their logs say so, the logger's does not); without CAP_SYS_NICE the launcher refuses it before
// anything starts or is written. In real time, as it is meant: three SCHED_FIFO processes in lockstep would
// take both CPUs of a 2-CPU machine from every other test while they run.
TEST_F(HandarmRun, RunPriorityPutsTheLoopsProcessesUnderSchedFifoOrIsRefusedFirst) {
  std::string text = readFile(configVariant("planar_line", folder_, 0.5));
  text = std::regex_replace(text, std::regex("clock: lockstep"), "clock: realtime");
  std::ofstream(folder_ + "/realtime.yaml") << text;
  const std::string config = withRunKeys(folder_ + "/realtime.yaml",
                                         "  priority: 10\n  max_missed_share: 1.0\n");  // a loaded machine misses steps
  const CommandResult refused =
      runCommand({"/usr/bin/setpriv", "--bounding-set=-sys_nice", kRun, config, "--output", folder_ + "/refused"});
  EXPECT_EQ(refused.exit_code, 2) << refused.out << refused.err;
  EXPECT_NE(refused.err.find(config + ": run.priority: 10: SCHED_FIFO refused (Operation not permitted)"),
            std::string::npos)
      << refused.err;
  EXPECT_FALSE(fs::exists(folder_ + "/refused"));
  if (geteuid() != 0) GTEST_SKIP() << "SCHED_FIFO needs root or CAP_SYS_NICE, which this test runs without";
  const CommandResult run = runCommand({kRun, config, "--output", folder_ + "/run"});
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  for (const char* log : {"plant.log", "ik.log", "supervisor.log"}) {
    EXPECT_NE(readFile(folder_ + "/run/" + log).find("scheduling: SCHED_FIFO priority 10"), std::string::npos) << log;
  }
  EXPECT_EQ(readFile(folder_ + "/run/logger.log").find("scheduling"), std::string::npos);
}

// run.cpus: each process the config names runs on its CPUs, as the kernel reports in the process itself
// (its /proc/self/status, in its log); the others keep every CPU.
TEST_F(HandarmRun, RunCpusPinsTheNamedProcessesToTheirCpus) {
  const std::string config =
      withRunKeys(configVariant("planar_line", folder_, 0.5), "  cpus: {plant: [0], ik: [0], logger: [0]}\n");
  const CommandResult run = runCommand({kRun, config, "--output", folder_ + "/run"});
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  for (const char* log : {"plant.log", "ik.log", "logger.log"}) {
    EXPECT_NE(readFile(folder_ + "/run/" + log).find("scheduling: CPUs 0 (Cpus_allowed_list 0)"), std::string::npos)
        << log << ": " << readFile(folder_ + "/run/" + log);
  }
  EXPECT_EQ(readFile(folder_ + "/run/supervisor.log").find("Cpus_allowed_list"), std::string::npos);
}

// A run's six ports are held from its plan on, before any process starts: no other launcher and no socket given
// an ephemeral port can take one before the run's processes bind them (a clean run failed once in about 40 with
// "Address already in use" in the supervisor), and the run's processes (SO_REUSEADDR) still bind every one.
TEST_F(HandarmRun, APlanHoldsItsSixPortsForItsProcessesAloneUntilItGoes) {
  std::vector<runtime::RunPlan> plans;
  std::set<int> held;
  for (int i = 0; i < 8; ++i) {
    runtime::RunOptions options;
    options.output = folder_ + "/plan" + std::to_string(i);
    plans.push_back(runtime::makeRunPlan(kConfigs + "/planar_line.yaml", options));
    const int port = transport::udpmPort(plans.back().url);
    for (int offset = 0; offset <= transport::kDeliveryPorts; ++offset) {
      EXPECT_TRUE(held.insert(port + offset).second) << "port " << port + offset << " is in two plans";
      EXPECT_EQ(plainBindError(port + offset), EADDRINUSE)
          << "port " << port + offset << " of " << plans.back().url << " is free for anyone to take";
    }
  }
  for (const runtime::RunPlan& plan : plans) {
    for (int offset = 0; offset <= transport::kDeliveryPorts; ++offset) {
      const std::string url = offset == 0 ? plan.url : transport::withPortOffset(plan.url, offset);
      EXPECT_NO_THROW(transport::UdpmReceiver{url}) << url;
    }
  }
  const int first = transport::udpmPort(plans.front().url);
  plans.clear();
  for (int offset = 0; offset <= transport::kDeliveryPorts; ++offset) {
    EXPECT_EQ(plainBindError(first + offset), 0) << "port " << first + offset << " outlived its plan";
  }
}

TEST_F(HandarmRun, EightRunsStartedSideBySideEachHaveTheirOwnPortsAndComplete) {
  std::vector<Background> runs;
  for (int i = 0; i < 8; ++i) {
    const std::string output = folder_ + "/run" + std::to_string(i);
    runs.push_back(start({kRun, kConfigs + "/planar_line.yaml", "--output", output}, output + ".out"));
  }
  std::set<int> ports;
  for (size_t i = 0; i < runs.size(); ++i) {
    EXPECT_EQ(waitFor(runs[i].pid, 120s), 0) << readFile(runs[i].output);
    const int port = runPort(folder_ + "/run" + std::to_string(i));
    ASSERT_GT(port, 0) << readFile(folder_ + "/run" + std::to_string(i) + "/run.env");
    for (int offset = 0; offset <= transport::kDeliveryPorts; ++offset) {
      EXPECT_TRUE(ports.insert(port + offset).second) << "port " << port + offset << " in two runs";
    }
    EXPECT_EQ(rowsIn(folder_ + "/run" + std::to_string(i) + "/state.csv"), 1u + 1201u);
  }
}

TEST_F(HandarmRun, TwoRunsAtOnceCompleteAndNeitherHearsTheOther) {
  const Background a = start({kRun, kConfigs + "/planar_line.yaml", "--run-id", "first", "--output", folder_ + "/a"},
                             folder_ + "/a.out");
  const Background b = start({kRun, kConfigs + "/planar_line.yaml", "--run-id", "second", "--output", folder_ + "/b"},
                             folder_ + "/b.out");
  EXPECT_EQ(waitFor(a.pid, 60s), 0) << readFile(a.output);
  EXPECT_EQ(waitFor(b.pid, 60s), 0) << readFile(b.output);
  for (const auto& [run, id] : {std::pair{"a", "first"}, std::pair{"b", "second"}}) {
    const fs::path output = fs::path(folder_) / run;
    for (const std::string table : {"state.csv", "command.csv", "heartbeat.csv", "ik_status.csv"}) {
      for (const std::string& value : column(output / table, "run_id")) ASSERT_EQ(value, id) << output / table;
    }
    EXPECT_NE(readFile(output / "logger.log").find(", 0 messages rejected"), std::string::npos);
    EXPECT_NE(readFile(output / "ik.log").find("inputs 0 rejected"), std::string::npos) << readFile(output / "ik.log");
  }
  EXPECT_EQ(rowsIn(folder_ + "/a/state.csv"), 1u + 1201u);
  EXPECT_EQ(rowsIn(folder_ + "/b/state.csv"), 1u + 1201u);
}

// Two launchers share one run as two hosts would (here on one host's loopback: ttl=0).
TEST_F(HandarmRun, OnlySplitsOneRunBetweenTwoLaunchers) {
  const std::string url = "udpm://239.255.76.67:7811?ttl=0";
  const std::string key = newKeyFile("split");
  const Background plant_side = start({kRun, kConfigs + "/planar_line.yaml", "--only", "logger,plant", "--lcm-url", url,
                                       "--run-id", "split", "--output", folder_ + "/plant_side", "--key-file", key},
                                      folder_ + "/plant_side.out");
  const Background ik_side = start({kRun, kConfigs + "/planar_line.yaml", "--only", "supervisor,ik", "--lcm-url", url,
                                    "--run-id", "split", "--output", folder_ + "/ik_side", "--key-file", key},
                                   folder_ + "/ik_side.out");
  EXPECT_EQ(waitFor(plant_side.pid, 60s), 0) << readFile(plant_side.output);
  EXPECT_EQ(waitFor(ik_side.pid, 60s), 0) << readFile(ik_side.output);
  const CommandResult inproc = runCommand(
      {kRun, kConfigs + "/planar_line.yaml", "--inproc", "--run-id", "split", "--output", folder_ + "/inproc"});
  ASSERT_EQ(inproc.exit_code, 0) << inproc.out << inproc.err;
  expectSameTickTables(folder_ + "/plant_side", folder_ + "/inproc");
  EXPECT_FALSE(fs::exists(folder_ + "/ik_side/state.csv"));  // its logger ran on the other side
}

// examples/plant in the plant's place for planar_line (its initial q and planar4's limits) on `url`, for
// `duration` s at the config's 5 ms period, signing with the key in `key_file`.
Background startExamplePlant(const std::string& url, const std::string& duration, const std::string& output,
                             const std::string& key_file) {
  const model::Model model = config::loadRobotOrUrdf(kConfigs + "/robots/planar4.yaml");
  const auto list = [](const Eigen::VectorXd& values) {
    std::ostringstream text;
    text.precision(17);
    for (Eigen::Index i = 0; i < values.size(); ++i) text << (i ? "," : "") << values[i];
    return text.str();
  };
  return start({std::string(HANDARM_BIN_DIR) + "/example_plant",
                "--run-id",
                "example",
                "--prefix",
                "EXAMPLE_",
                "--lcm-url",
                url,
                "--period",
                "0.005",
                "--duration",
                duration,
                "--initial-q",
                "0.785398163,-1.570796327,1.047197551,1.047197551",  // planar_line.yaml's initial_q
                "--lower",
                list(model.lowerLimits()),
                "--upper",
                list(model.upperLimits()),
                "--max-velocity",
                list(model.velocityLimits()),
                "--sensors",
                "tip",
                "--key-file",
                key_file},
               output);
}

// docs/plant-contract.md proved by a second implementation: examples/plant's robot (LCM and the message
// types only, a first-order lag) in the plant's place, the other three processes started by handarm-run.
TEST_F(HandarmRun, AnExamplePlantOutsideTheSimulatorTakesThePlantsPlace) {
  const std::string config = configVariant("planar_line", folder_, 1.0);
  const std::string url = "udpm://239.255.76.67:7813?ttl=0";
  const std::string key = newKeyFile("example");
  const Background plant = startExamplePlant(url, "1.0", folder_ + "/plant.out", key);
  const CommandResult run = runCommand({kRun, config, "--only", "logger,supervisor,ik", "--lcm-url", url, "--run-id",
                                        "example", "--output", folder_ + "/run", "--key-file", key});
  EXPECT_EQ(run.exit_code, 0) << run.out << run.err;
  EXPECT_NE(run.out.find("run planar_line (run id example): completed\n  ticks            201 of 201"),
            std::string::npos)
      << run.out;
  EXPECT_EQ(waitFor(plant.pid, 60s), 0) << readFile(plant.output);
  EXPECT_NE(readFile(plant.output)
                .find("example_plant: completed tick 200; 0 commands rejected, 0 states re-sent, 0 messages without "
                      "the run's MAC"),
            std::string::npos)
      << readFile(plant.output);
  EXPECT_NE(run.out.find("authentication   every message signed with the run's key; refused for their MAC: none"),
            std::string::npos)
      << run.out;
  for (const std::string& table : kTickTables) {  // the set-points go one tick further
    EXPECT_EQ(rowsIn(folder_ + "/run/" + table), table == "setpoint.csv" ? 1u + 202u : 1u + 201u) << table;
  }
  EXPECT_NE(readFile(folder_ + "/run/logger.log").find(", 0 messages rejected"), std::string::npos);
}

// With --only, a process elsewhere that dies in the middle of the run (the example plant, SIGKILL: no last
// heartbeat) falls silent: the run fails within the heartbeat timeout, naming it, instead of waiting forever.
TEST_F(HandarmRun, AProcessElsewhereThatFallsSilentFailsTheRunNamingIt) {
  const std::string config = configVariant("planar_line", folder_, 1000.0);
  const std::string url = "udpm://239.255.76.67:7814?ttl=0";
  const std::string key = newKeyFile("example");
  const Background plant = startExamplePlant(url, "1000", folder_ + "/plant.out", key);
  const Background run = start({kRun, config, "--only", "logger,supervisor,ik", "--lcm-url", url, "--run-id", "example",
                                "--output", folder_ + "/run", "--key-file", key},
                               folder_ + "/run.out");
  // Killed once the run has heard it: a heartbeat of the plant in the logger's table was in the launcher's
  // socket too (the plant's first one went out before either listened).
  const auto heard = [&] { return readFile(folder_ + "/run/heartbeat.csv").find(",plant,") != std::string::npos; };
  const auto deadline = Clock::now() + 60s;
  while (!heard() && Clock::now() < deadline) std::this_thread::sleep_for(10ms);
  ASSERT_TRUE(heard()) << readFile(run.output);
  ::kill(plant.pid, SIGKILL);
  EXPECT_EQ(waitFor(plant.pid, 10s), 128 + SIGKILL);
  const int code = waitFor(run.pid, 60s);
  if (code == -1) ::kill(run.pid, SIGKILL);
  EXPECT_EQ(code, 1) << readFile(run.output);
  EXPECT_NE(readFile(run.output).find("FAILED: plant (elsewhere) stalled: no heartbeat for 2000 ms"), std::string::npos)
      << readFile(run.output);
}

TEST_F(HandarmRun, OnlySaysWhichProcessesItWaitsFor) {
  const std::string url = "udpm://239.255.76.67:7814?ttl=0";
  const Background launcher =
      start({kRun, kConfigs + "/planar_line.yaml", "--only", "supervisor,ik", "--lcm-url", url, "--run-id", "lonely",
             "--output", folder_ + "/run", "--key-file", newKeyFile("lonely")},
            folder_ + "/run.out");
  const std::string expected =
      "handarm-run: waiting for plant, logger (started elsewhere on " + url + " with --run-id lonely)\n";
  const auto deadline = Clock::now() + 20s;
  while (readFile(launcher.output).find(expected) == std::string::npos && Clock::now() < deadline) {
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_NE(readFile(launcher.output).find(expected), std::string::npos) << readFile(launcher.output);
  kill(launcher.pid, SIGTERM);
  EXPECT_EQ(waitFor(launcher.pid, 30s), 130) << readFile(launcher.output);
}

TEST_F(HandarmRun, OnlyWithoutTheSharedUrlAndRunIdIsRefused) {
  const CommandResult r =
      runCommand({kRun, kConfigs + "/planar_line.yaml", "--only", "plant", "--output", folder_ + "/o"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--only needs --lcm-url"), std::string::npos) << r.err;
  const CommandResult unknown =
      runCommand({kRun, kConfigs + "/planar_line.yaml", "--only", "camera", "--lcm-url",
                  "udpm://239.255.76.67:7812?ttl=0", "--run-id", "x", "--output", folder_ + "/o"});
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find("--only: unknown process 'camera' (processes: logger, supervisor, ik, plant)"),
            std::string::npos)
      << unknown.err;
  // The processes on the other hosts sign with the run's key: a launcher cannot make one up.
  const CommandResult keyless =
      runCommand({kRun, kConfigs + "/planar_line.yaml", "--only", "plant", "--lcm-url",
                  "udpm://239.255.76.67:7812?ttl=0", "--run-id", "x", "--output", folder_ + "/o"});
  EXPECT_EQ(keyless.exit_code, 2);
  EXPECT_EQ(keyless.err,
            "handarm-run: --only needs --key-file: the processes on every host sign with the run's key (make one with "
            "'handarm-run key FILE', copy it to each host, mode 0600, and give --key-file FILE on each)\n");
  EXPECT_FALSE(fs::exists(folder_ + "/o"));
}

TEST_F(HandarmRun, ReplayOfTheLcmlogWritesTheSameTables) {
  const CommandResult run = runCommand(
      {kRun, kConfigs + "/planar_line.yaml", "--lcmlog", "--run-id", "logged", "--output", folder_ + "/run"});
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  const CommandResult replay = runCommand({kRun, "replay", folder_ + "/run/run.lcmlog", "--config",
                                           kConfigs + "/planar_line.yaml", "--output", folder_ + "/replay"});
  ASSERT_EQ(replay.exit_code, 0) << replay.out << replay.err;
  EXPECT_NE(replay.out.find("(prefix LOGGED_)"), std::string::npos) << replay.out;
  expectSameTickTables(folder_ + "/run", folder_ + "/replay");
  const CommandResult missing = runCommand({kRun, "replay", folder_ + "/none.lcmlog"});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("cannot open LCM log '" + folder_ + "/none.lcmlog'"), std::string::npos) << missing.err;
}

// The run description in the .lcmlog: once, from the supervisor; replay names the joints from it (no
// --config needed), and refuses a log without it (an older handarm's) unless --config names them.
TEST_F(HandarmRun, TheLcmlogCarriesTheRunDescriptionAndReplayNamesTheJointsFromIt) {
  const std::string config = configVariant("planar_line", folder_, 0.5);
  const CommandResult run =
      runCommand({kRun, config, "--lcmlog", "--run-id", "described", "--output", folder_ + "/run"});
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  int descriptions = 0;
  {
    transport::EventLogReader log(folder_ + "/run/run.lcmlog");
    transport::EventLogWriter old_log(folder_ + "/old.lcmlog");  // as a handarm without the description wrote it
    while (log.next([&](const transport::RawMessage& raw) {
      if (raw.channel != "DESCRIBED_DESCRIPTION") {
        old_log.write(raw);
        return;
      }
      ++descriptions;
      handarm::run_description_t description;
      ASSERT_TRUE(transport::decodeExactly(description, raw.data, raw.size));
      EXPECT_EQ(description.run_id, "described");
      EXPECT_EQ(description.scenario, "planar_line");
      EXPECT_EQ(description.joint_names, (std::vector<std::string>{"joint1", "joint2", "joint3", "joint4"}));
      EXPECT_EQ(description.joint_types, std::vector<std::string>(4, "revolute"));
      EXPECT_EQ(description.group_names, (std::vector<std::string>{"arm", "finger"}));
      EXPECT_EQ(description.group_joints, (std::vector<std::string>{"joint1,joint2", "joint3,joint4"}));
      EXPECT_EQ(description.tick_period, 0.005);
      EXPECT_EQ(description.last_tick, 100);
      const CommandResult sum = runCommand({"/usr/bin/sha256sum", folder_ + "/run/run.yaml"});
      EXPECT_EQ(description.config_sha256, sum.out.substr(0, 64));
    })) {
    }
  }
  EXPECT_EQ(descriptions, 1);

  const CommandResult replay =
      runCommand({kRun, "replay", folder_ + "/run/run.lcmlog", "--output", folder_ + "/replay"});
  ASSERT_EQ(replay.exit_code, 0) << replay.out << replay.err;
  for (const char* table : {"state.csv", "command.csv", "setpoint.csv", "gains.csv", "force.csv", "run_control.csv"}) {
    EXPECT_EQ(readFile(folder_ + "/replay/" + table), readFile(folder_ + "/run/" + table)) << table;
  }
  EXPECT_EQ(headerOf(folder_ + "/replay/state.csv").at(3), "q_joint1_rad");
  EXPECT_FALSE(fs::exists(folder_ + "/replay/description.csv"));
  const nlohmann::json record = nlohmann::json::parse(readFile(folder_ + "/replay/run.json"));
  EXPECT_EQ(record.at("mode"), "replay");
  EXPECT_EQ(record.at("run_id"), "described");
  EXPECT_EQ(record.at("config").at("sha256"),
            nlohmann::json::parse(readFile(folder_ + "/run/run.json")).at("config").at("sha256"));
  EXPECT_EQ(record.at("robot").at("joints").at(3).at("name"), "joint4");
  EXPECT_EQ(record.at("robot").at("groups").at("finger"), (std::vector<std::string>{"joint3", "joint4"}));

  const CommandResult refused = runCommand({kRun, "replay", folder_ + "/old.lcmlog", "--output", folder_ + "/old"});
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find(folder_ + "/old.lcmlog: no run description in the log (a log of an older handarm): "
                                       "give the run's config with --config to name its joints"),
            std::string::npos)
      << refused.err;
  const CommandResult old =
      runCommand({kRun, "replay", folder_ + "/old.lcmlog", "--config", config, "--output", folder_ + "/old"});
  ASSERT_EQ(old.exit_code, 0) << old.out << old.err;
  expectSameTickTables(folder_ + "/run", folder_ + "/old");
}

TEST_F(HandarmRun, ReplayOfAFileThatIsNoLcmLogSaysSo) {
  const std::string csv = folder_ + "/state.csv";
  std::ofstream(csv) << "t_s,run_id,tick\n0,x,0\n";
  const CommandResult replay = runCommand({kRun, "replay", csv, "--output", folder_ + "/replay"});
  EXPECT_EQ(replay.exit_code, 2);
  EXPECT_EQ(replay.err, "handarm-run: '" + csv + "' is not an LCM log (it does not start with an LCM event)\n");
  EXPECT_FALSE(fs::exists(folder_ + "/replay"));
}

TEST_F(HandarmRun, SpyUsesTheRunsUrlAndTheTypesJar) {
  const CommandResult run = runCommand({kRun, kConfigs + "/planar_line.yaml", "--output", folder_ + "/run"});
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  const std::string env = readFile(folder_ + "/run/run.env");
  const std::string url = lines(env)[0];
  EXPECT_EQ(url.rfind("LCM_DEFAULT_URL=udpm://239.255.76.67:", 0), 0u) << env;
  EXPECT_NE(url.find("?ttl=0"), std::string::npos) << env;
  const CommandResult spy =
      runCommand({kRun, "spy", kConfigs + "/planar_line.yaml", "--output", folder_ + "/run", "--print"});
  ASSERT_EQ(spy.exit_code, 0) << spy.err;
  EXPECT_NE(spy.out.find(" LCM_DEFAULT_URL='" + url.substr(url.find('=') + 1) + "' "), std::string::npos) << spy.out;
  EXPECT_NE(spy.out.find("share/java/handarm_lcmtypes.jar"), std::string::npos) << spy.out;
  EXPECT_NE(spy.out.find("JAVA_TOOL_OPTIONS='-XX:+IgnoreUnrecognizedVMOptions'"), std::string::npos) << spy.out;
  const CommandResult no_run = runCommand({kRun, "spy", kConfigs + "/planar_line.yaml", "--output", folder_ + "/none"});
  EXPECT_EQ(no_run.exit_code, 2);
  EXPECT_NE(no_run.err.find(folder_ + "/none/run.env: no run found"), std::string::npos) << no_run.err;
}

// spy --print gave KEY=value lines and "lcm-spy", which pasted into a shell set no variable of lcm-spy's: one
// env command that works as pasted, whatever the values hold.
TEST_F(HandarmRun, SpyPrintsOneCommandThatWorksAsPasted) {
  const std::string url = "udpm://239.255.76.67:7667?ttl=0";
  std::ofstream(folder_ + "/run.env") << "LCM_DEFAULT_URL=" << url << "\nHANDARM_RUN_ID=x\nHANDARM_PREFIX=X_\n";
  const std::string classpath = folder_ + "/my jars/it's $HOME.jar";
  const CommandResult spy = runCommand({"/usr/bin/env", "CLASSPATH=" + classpath, kRun, "spy",
                                        kConfigs + "/planar_line.yaml", "--output", folder_, "--print"});
  ASSERT_EQ(spy.exit_code, 0) << spy.err;
  ASSERT_EQ(lines(spy.out).size(), 1u) << spy.out;
  EXPECT_EQ(spy.out.rfind("env ", 0), 0u) << spy.out;
  // Pasted into sh, with an lcm-spy that says what it was given.
  fs::create_directories(folder_ + "/bin");
  std::ofstream(folder_ + "/bin/lcm-spy")
      << "#!/bin/sh\nprintf '%s\\n' \"$CLASSPATH\" \"$LCM_DEFAULT_URL\" \"$JAVA_TOOL_OPTIONS\" \"$#\"\n";
  fs::permissions(folder_ + "/bin/lcm-spy", fs::perms::owner_all);
  const CommandResult pasted = runCommand({"/bin/sh", "-c", "PATH='" + folder_ + "/bin':\"$PATH\"\n" + spy.out}, "");
  ASSERT_EQ(pasted.exit_code, 0) << pasted.err;
  const std::string jar = fs::path(HANDARM_BIN_DIR).parent_path().string() + "/share/java/handarm_lcmtypes.jar";
  EXPECT_EQ(pasted.out, jar + ":" + classpath + "\n" + url + "\n-XX:+IgnoreUnrecognizedVMOptions\n0\n") << spy.out;
}

// Waits until the output file of `process` holds `text`.
void awaitOutput(const Background& process, const std::string& text) {
  const auto deadline = Clock::now() + 20s;
  while (readFile(process.output).find(text) == std::string::npos && Clock::now() < deadline) {
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_NE(readFile(process.output).find(text), std::string::npos) << readFile(process.output);
}

// spy --text needs no display: on a fixed URL, started before the run, it watches the run from its first tick,
// a line a second (stdout is no terminal); with the run's key it takes the run's messages, with another key it
// refuses each of them and says so.
TEST_F(HandarmRun, SpyTextWatchesARunFromItsStartWithTheRunsKey) {
  const std::string url = "udpm://239.255.76.67:7731?ttl=0";
  const std::string key = newKeyFile("run");
  const auto spy = [&](const std::string& name, const std::string& key_file) {
    return start({kRun, "spy", kConfigs + "/planar_line.yaml", "--text", "--lcm-url", url, "--key-file", key_file},
                 folder_ + "/" + name + ".out");
  };
  const Background right = spy("right", key), wrong = spy("wrong", newKeyFile("other"));
  awaitOutput(right, "Ctrl-C to stop\n");
  awaitOutput(wrong, "Ctrl-C to stop\n");
  const CommandResult run = runCommand({kRun, kConfigs + "/planar_line.yaml", "--lcm-url", url, "--key-file", key,
                                        "--output", folder_ + "/run", "--set", "run.duration=2", "--set",
                                        "run.clock=realtime", "--set", "run.max_missed_share=1"});
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  awaitOutput(right, "stopped: scenario complete");
  std::this_thread::sleep_for(1200ms);  // a line after the run's last message
  kill(right.pid, SIGINT);
  kill(wrong.pid, SIGINT);
  EXPECT_EQ(waitFor(right.pid, 10s), 0);
  EXPECT_EQ(waitFor(wrong.pid, 10s), 0);

  const std::vector<std::string> seen = lines(readFile(right.output));
  ASSERT_GE(seen.size(), 3u) << readFile(right.output);
  EXPECT_EQ(seen[0], "handarm-run: watching " + url + "; Ctrl-C to stop");
  EXPECT_TRUE(
      std::regex_match(seen.back(), std::regex("run planar_line-[0-9]+ \\(planar_line\\)  t 2\\.000 s  tick 400 of "
                                               "400  error [0-9]+\\.[0-9]{3} mm  phase [a-z_]+  [a-z_]+ α "
                                               "[0-9. ]+  stopped: scenario complete  COMMAND 0/s  .*  STATE "
                                               "0/s  refused: none")))
      << seen.back();
  // While the run went, its plant's states came at about its 200 Hz.
  int fastest = 0;
  for (const std::string& line : seen) {
    std::smatch rate;
    if (std::regex_search(line, rate, std::regex("  STATE ([0-9]+)/s")))
      fastest = std::max(fastest, std::stoi(rate[1]));
  }
  EXPECT_GE(fastest, 100) << readFile(right.output);
  EXPECT_LE(fastest, 300) << readFile(right.output);

  const std::string refused = readFile(wrong.output);
  EXPECT_EQ(refused.find("run planar_line"), std::string::npos) << refused;
  std::smatch forged;
  ASSERT_TRUE(
      std::regex_search(refused, forged, std::regex("waiting for a run's messages  refused: ([0-9]+) forged\n$")))
      << refused;
  EXPECT_GE(std::stoi(forged[1]), 400 * 3) << "states, commands and IK statuses of 400 ticks at least";
}

// On a terminal spy --text draws its screen in place each second: back to its first line, cleared, redrawn.
TEST_F(HandarmRun, SpyTextRedrawsInPlaceOnATerminal) {
  const std::string command =
      kRun + " spy " + kConfigs + "/planar_line.yaml --text --lcm-url 'udpm://239.255.76.67:7733?ttl=0'";
  const CommandResult shown =
      runCommand({"/usr/bin/script", "-qfec", "timeout --preserve-status -s INT 4.5 " + command, "/dev/null"});
  EXPECT_EQ(shown.exit_code, 0) << shown.out << shown.err;
  const std::string screen =
      "waiting for a run's messages\r\nprocesses: no heartbeat yet  (unverified: give "
      "--key-file to check the messages' MAC)\r\nchannel                          rate/s   "
      "messages  last tick\r\n";
  EXPECT_NE(shown.out.find("Ctrl-C to stop\r\n" + screen + "\x1b[3F\x1b[J" + screen), std::string::npos) << shown.out;
}

TEST_F(HandarmRun, KillingAnyProcessStopsTheRunWithinTwoSecondsAndKeepsEveryTickSoFar) {
  const std::string config = configVariant("planar_line", folder_, 600.0);
  for (const std::string victim : {"plant", "ik", "supervisor", "logger"}) {
    SCOPED_TRACE(victim);
    const fs::path output = fs::path(folder_) / victim;
    const Background launcher = start({kRun, config, "--output", output.string()}, folder_ + "/" + victim + ".out");
    awaitRows(launcher, output, 200);
    const auto children = childrenOf(launcher.pid);
    pid_t target = -1;
    const std::string comm = ("handarm-" + victim).substr(0, 15);  // the kernel keeps 15 characters
    for (const auto& [pid, name] : children) target = name == comm ? pid : target;
    ASSERT_GT(target, 0);
    ASSERT_EQ(kill(target, SIGKILL), 0);
    const int code = waitFor(launcher.pid, 2s);
    EXPECT_NE(code, 0);
    EXPECT_NE(code, -1) << "the launcher did not stop within 2 s";
    if (code == -1) kill(launcher.pid, SIGKILL), waitFor(launcher.pid, 5s);
    EXPECT_NE(readFile(launcher.output).find(victim + " killed by signal 9"), std::string::npos)
        << readFile(launcher.output);
    for (const auto& [pid, name] : children) EXPECT_FALSE(alive(pid)) << name << " outlived the launcher";
    expectWholeTicks(output);
  }
}

TEST_F(HandarmRun, KillingTheLauncherTakesEveryProcessWithItWithinOneSecond) {
  const std::string config = configVariant("planar_line", folder_, 600.0);
  const Background launcher = start({kRun, config, "--output", folder_ + "/run"}, folder_ + "/run.out");
  awaitRows(launcher, folder_ + "/run", 100);
  const auto children = childrenOf(launcher.pid);
  ASSERT_EQ(children.size(), 4u);
  ASSERT_EQ(kill(launcher.pid, SIGKILL), 0);
  waitFor(launcher.pid, 2s);
  const auto deadline = Clock::now() + 1s;
  const auto any_alive = [&] {
    return std::any_of(children.begin(), children.end(), [](const auto& child) { return alive(child.first); });
  };
  while (any_alive() && Clock::now() < deadline) std::this_thread::sleep_for(5ms);
  for (const auto& [pid, name] : children) EXPECT_FALSE(alive(pid)) << name << " outlived the launcher by 1 s";
  // The next run into the folder takes the killed run's files for the previous run's: one that fails
  // before its first tick leaves them (every row logged) as they are.
  const size_t rows = rowsIn(folder_ + "/run/state.csv");
  EXPECT_GE(rows, 100u);
  const std::string refused_run = runWithARefusingSupervisor(folder_);
  const CommandResult failed = runCommand({refused_run, config, "--run-id", "failed", "--output", folder_ + "/run"});
  EXPECT_EQ(failed.exit_code, 1) << failed.out << failed.err;
  EXPECT_EQ(rowsIn(folder_ + "/run/state.csv"), rows);
  EXPECT_EQ(readFile(folder_ + "/run/run.env").find("HANDARM_RUN_ID=failed"), std::string::npos);
  EXPECT_FALSE(fs::exists(folder_ + "/run/.previous"));
}

// kill -9 of a sweep left its points running to their end, re-parented to PID 1, and no sweep.csv: they die with
// it, as a run's processes die with their launcher, and an isolated point's four processes with their point.
// What the sweep leaves: sweep.csv with the row of each point that ended (rewritten as each starts and ends), the
// others "running", and each started point's folder with the rows logged so far.
TEST_F(HandarmRun, KillingASweepTakesItsPointsAndTheirProcessesWithIt) {
  // On the wall clock: a point of 1 s, then points that would take their 600 s.
  std::string text = readFile(configVariant("planar_line", folder_, 600.0));
  text = std::regex_replace(text, std::regex("clock: lockstep"), "clock: realtime");
  text.replace(text.find("\nrun:\n") + 6, 0, "  max_missed_share: 1.0\n");  // a loaded machine misses steps
  const std::string config = folder_ + "/planar_line_realtime.yaml";
  std::ofstream(config) << text;
  for (const std::string mode : {"in_process", "isolated"}) {
    SCOPED_TRACE(mode);
    const fs::path output = fs::path(folder_) / mode;
    std::vector<std::string> argv = {kRun,     "sweep", config,     "--grid",       "run.duration=1,600,601",
                                     "--jobs", "2",     "--output", output.string()};
    if (mode == "isolated") argv.push_back("--isolated");
    const Background sweep = start(argv, folder_ + "/" + mode + ".out");
    const fs::path point = output / "sweep" / "1_duration-600";
    // The first point ended and the third took its place.
    const auto first_ended = [&] {
      const std::vector<std::string> rows = lines(readFile(output / "sweep.csv"));
      return rows.size() == 4 && rows[1].rfind("0_duration-1,1,completed,0,", 0) == 0 &&
             rows[3].rfind("2_duration-601,601,running,", 0) == 0;
    };
    const auto running_by = Clock::now() + 90s;
    while ((rowsIn(point / "state.csv") < 100 || !first_ended()) && Clock::now() < running_by) {
      std::this_thread::sleep_for(10ms);
    }
    ASSERT_TRUE(first_ended()) << readFile(output / "sweep.csv") << readFile(sweep.output);
    ASSERT_GE(rowsIn(point / "state.csv"), 100u) << readFile(sweep.output);
    ASSERT_FALSE(processesNaming(output.string()).empty());
    ASSERT_EQ(kill(sweep.pid, SIGKILL), 0);
    EXPECT_EQ(waitFor(sweep.pid, 10s), 128 + SIGKILL);
    const auto gone_by = Clock::now() + 30s;
    while (!processesNaming(output.string()).empty() && Clock::now() < gone_by) std::this_thread::sleep_for(20ms);
    for (const auto& [pid, command] : processesNaming(output.string())) {
      ADD_FAILURE() << "outlived the sweep by 30 s: " << pid << " " << command;
      kill(pid, SIGKILL);
    }
    const std::vector<std::string> rows = lines(readFile(output / "sweep.csv"));
    ASSERT_EQ(rows.size(), 4u);
    EXPECT_EQ(rows[1].rfind("0_duration-1,1,completed,0,", 0), 0u) << rows[1];
    EXPECT_EQ(rows[2].rfind("1_duration-600,600,running,,,", 0), 0u) << rows[2];
    EXPECT_EQ(rows[3].rfind("2_duration-601,601,running,,,", 0), 0u) << rows[3];
    EXPECT_GE(rowsIn(point / "state.csv"), 100u);
  }
}

// SIGTERM to the sweep's pid alone (not its group, as a job scheduler or `kill PID` sends it): its running points
// stop too, each with its record, and sweep.csv says which were stopped and which never started.
TEST_F(HandarmRun, SigtermToTheSweepAloneStopsItsPointsAndWritesTheSweepTable) {
  std::string text = readFile(configVariant("planar_line", folder_, 600.0));
  text = std::regex_replace(text, std::regex("clock: lockstep"), "clock: realtime");
  text.replace(text.find("\nrun:\n") + 6, 0, "  max_missed_share: 1.0\n");
  const std::string config = folder_ + "/planar_line_realtime.yaml";
  std::ofstream(config) << text;
  const fs::path output = fs::path(folder_) / "sweep";
  const Background sweep = start({kRun, "sweep", config, "--grid", "controller.restoring_gain=0.5,1,2", "--jobs", "2",
                                  "--output", output.string()},
                                 folder_ + "/sweep.out");
  const fs::path point = output / "sweep" / "0_restoring_gain-0.5";
  const auto running_by = Clock::now() + 60s;
  while (rowsIn(point / "state.csv") < 100 && Clock::now() < running_by) std::this_thread::sleep_for(10ms);
  ASSERT_GE(rowsIn(point / "state.csv"), 100u) << readFile(sweep.output);
  ASSERT_EQ(kill(sweep.pid, SIGTERM), 0);
  const int code = waitFor(sweep.pid, 60s);
  if (code == -1) kill(sweep.pid, SIGKILL);
  EXPECT_EQ(code, 130) << readFile(sweep.output);
  const std::vector<std::string> rows = lines(readFile(output / "sweep.csv"));
  ASSERT_EQ(rows.size(), 4u) << readFile(sweep.output);
  EXPECT_EQ(rows[1].rfind("0_restoring_gain-0.5,0.5,stopped,130,", 0), 0u) << rows[1];
  EXPECT_EQ(rows[3].rfind("2_restoring_gain-2,2,not_started,", 0), 0u) << rows[3];
  EXPECT_NE(readFile(point / "summary.txt").find("FAILED: stopped by a signal"), std::string::npos);
  EXPECT_TRUE(processesNaming(output.string()).empty());
}

TEST_F(HandarmRun, SigintStopsTheRunCleanlyWithExit130) {
  const std::string config = configVariant("planar_line", folder_, 600.0);
  const Background launcher = start({kRun, config, "--output", folder_ + "/run"}, folder_ + "/run.out");
  awaitRows(launcher, folder_ + "/run", 100);
  const auto children = childrenOf(launcher.pid);
  ASSERT_EQ(kill(launcher.pid, SIGINT), 0);
  EXPECT_EQ(waitFor(launcher.pid, 5s), 130) << readFile(launcher.output);
  for (const auto& [pid, name] : children) EXPECT_FALSE(alive(pid)) << name;
  EXPECT_NE(readFile(folder_ + "/run/summary.txt").find("FAILED: stopped by a signal"), std::string::npos);
  expectWholeTicks(folder_ + "/run");
}

// A closed terminal (SIGHUP) gave exit 129 without the summary, summary.txt or run.json: it stops the run as
// SIGTERM does. Under nohup (SIGHUP ignored from the start) the run goes on.
TEST_F(HandarmRun, SighupStopsTheRunAsSigtermDoesUnlessIgnoredFromTheStart) {
  const std::string config = configVariant("planar_line", folder_, 600.0);
  const auto await_rows = [](const fs::path& output) {
    const auto deadline = Clock::now() + 20s;
    while (rowsIn(output / "state.csv") < 100 && Clock::now() < deadline) std::this_thread::sleep_for(10ms);
  };
  const Background launcher = start({kRun, config, "--inproc", "--output", folder_ + "/run"}, folder_ + "/run.out");
  await_rows(folder_ + "/run");
  ASSERT_EQ(kill(launcher.pid, SIGHUP), 0);
  EXPECT_EQ(waitFor(launcher.pid, 5s), 130) << readFile(launcher.output);
  EXPECT_NE(readFile(launcher.output).find("FAILED: stopped by a signal"), std::string::npos)
      << readFile(launcher.output);
  EXPECT_NE(readFile(folder_ + "/run/summary.txt").find("FAILED: stopped by a signal"), std::string::npos);
  const nlohmann::json record = nlohmann::json::parse(readFile(folder_ + "/run/run.json"));
  EXPECT_EQ(record["exit"]["code"], 130);
  EXPECT_EQ(record["exit"]["name"], "stopped");
  expectWholeTicks(folder_ + "/run");

  const Background nohup =
      start({kRun, config, "--inproc", "--output", folder_ + "/nohup"}, folder_ + "/nohup.out", true);
  await_rows(folder_ + "/nohup");
  ASSERT_EQ(kill(nohup.pid, SIGHUP), 0);
  EXPECT_EQ(waitFor(nohup.pid, 500ms), -1) << "a SIGHUP ignored from the start stopped the run";
  ASSERT_EQ(kill(nohup.pid, SIGTERM), 0);
  EXPECT_EQ(waitFor(nohup.pid, 5s), 130) << readFile(nohup.output);
}

// Real time: the plant keeps the wall clock (2 s of scenario take 2 s) and accounts for every step.
TEST_F(HandarmRun, RealTimeRunKeepsTheWallClockAndCountsEveryStep) {
  std::string text = readFile(configVariant("planar_line", folder_, 2.0));
  text = std::regex_replace(text, std::regex("clock: lockstep"), "clock: realtime");
  text.replace(text.find("\nrun:\n") + 6, 0, "  max_missed_share: 1.0\n");  // a loaded machine misses steps
  std::ofstream(folder_ + "/realtime.yaml") << text;
  const auto started = Clock::now();
  const CommandResult r = runCommand({kRun, folder_ + "/realtime.yaml", "--output", folder_ + "/run"});
  const double wall = std::chrono::duration<double>(Clock::now() - started).count();
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_GE(wall, 2.0);
  EXPECT_LT(wall, 4.0);
  // The late and missing steps in the summary (not only in plant.log) and in run.json.
  std::smatch counts;
  const std::string summary = readFile(folder_ + "/run/summary.txt");
  ASSERT_TRUE(std::regex_search(
      summary, counts,
      std::regex("real time        .*: (\\d+) steps on time, (\\d+) with a late command, (\\d+) without a new one")))
      << summary;
  EXPECT_EQ(std::stoi(counts[1]) + std::stoi(counts[2]) + std::stoi(counts[3]), 400);
  EXPECT_GT(std::stoi(counts[1]), 0);
  const nlohmann::json real_time =
      nlohmann::json::parse(readFile(folder_ + "/run/run.json")).at("summary").at("real_time");
  EXPECT_EQ(real_time.at("on_time_steps_count"), std::stoi(counts[1]));
  EXPECT_EQ(real_time.at("late_steps_count"), std::stoi(counts[2]));
  EXPECT_EQ(real_time.at("missing_steps_count"), std::stoi(counts[3]));
  EXPECT_NE(r.out.find("loop latency     state -> command p50"), std::string::npos) << r.out;
  EXPECT_TRUE(
      std::regex_search(r.out, std::regex("real time        \\d+\\.\\d % of the steps without an on-time command "
                                          "\\(run.max_missed_share 100.0 %\\)")))
      << r.out;
  EXPECT_EQ(rowsIn(folder_ + "/run/state.csv"), 1u + 401u);
}

// A real-time loop that misses more steps than run.max_missed_share (its IK stopped for a while) fails the
// run, exit 1, and the summary's headline says why (it said "plant exited with code 1", the reason two lines up).
TEST_F(HandarmRun, RealTimeRunMissingMoreThanMaxMissedShareFails) {
  std::string text = readFile(configVariant("planar_line", folder_, 2.0));
  text = std::regex_replace(text, std::regex("clock: lockstep"), "clock: realtime");
  std::ofstream(folder_ + "/realtime.yaml") << text;
  const Background launcher =
      start({kRun, folder_ + "/realtime.yaml", "--output", folder_ + "/run"}, folder_ + "/run.out");
  awaitRows(launcher, folder_ + "/run", 20);
  pid_t ik = -1;
  for (const auto& [pid, name] : childrenOf(launcher.pid)) ik = name == "handarm-ik" ? pid : ik;
  ASSERT_GT(ik, 0);
  ASSERT_EQ(kill(ik, SIGSTOP), 0);  // 0.5 s of the 2 s run without a command: 100 of 400 steps at least
  std::this_thread::sleep_for(500ms);
  ASSERT_EQ(kill(ik, SIGCONT), 0);
  EXPECT_EQ(waitFor(launcher.pid, 30s), 1) << readFile(launcher.output);
  const std::string output = readFile(launcher.output);
  EXPECT_TRUE(std::regex_search(output, std::regex("FAILED: real time: \\d+\\.\\d % of the steps without an on-time "
                                                   "command - more than run.max_missed_share 5.0 %\n")))
      << output;
  EXPECT_EQ(output.find("FAILED: plant exited with code 1"), std::string::npos) << output;
  EXPECT_TRUE(
      std::regex_search(output, std::regex("real time        \\d+\\.\\d % of the steps without an on-time command "
                                           "- more than run.max_missed_share 5.0 %")))
      << output;
}

// A lossy network (run.receive_loss: 3 % of the loop's messages dropped on reception): every lost reply
// is asked for again by tick, and the tables equal those of a clean run. In process there is no network
// to lose messages on: refused.
TEST_F(HandarmRun, LostMessagesAreAskedForAgainAndTheTablesEqualACleanRun) {
  const std::string config = withRunKeys(configVariant("planar_line", folder_, 1.0), "  reply_timeout: 0.02\n");
  const std::string lossy_config = withRunKeys(config, "  receive_loss: 0.03\n");
  const CommandResult lossy = runCommand({kRun, lossy_config, "--run-id", "lossy", "--output", folder_ + "/lossy"});
  ASSERT_EQ(lossy.exit_code, 0) << lossy.out << lossy.err;
  EXPECT_NE(lossy.out.find("  receive loss     3.0 % of the loop's received messages dropped on purpose "
                           "(run.receive_loss)\n"),
            std::string::npos)
      << lossy.out;
  const CommandResult inproc = runCommand({kRun, lossy_config, "--inproc", "--output", folder_ + "/inproc"});
  EXPECT_EQ(inproc.exit_code, 2) << inproc.out << inproc.err;
  EXPECT_EQ(inproc.err, "handarm-run: " + lossy_config +
                            ": run.receive_loss simulates a lossy network between the "
                            "processes, and --inproc has none: run without --inproc, or without the key\n");
  const CommandResult clean =
      runCommand({kRun, config, "--inproc", "--run-id", "lossy", "--output", folder_ + "/clean"});
  ASSERT_EQ(clean.exit_code, 0) << clean.out << clean.err;
  expectSameLoopTables(folder_ + "/lossy", folder_ + "/clean");
  std::smatch resent;
  const std::string plant_log = readFile(folder_ + "/lossy/plant.log");
  ASSERT_TRUE(std::regex_search(plant_log, resent, std::regex("(\\d+) states re-sent"))) << plant_log;
  EXPECT_GT(std::stoi(resent[1]), 0) << "no message was lost: the test tests nothing";
}

// The URL of a running run, from its run.env.
std::string runUrl(const fs::path& output) {
  return lines(readFile(output / "run.env"))[0].substr(std::string("LCM_DEFAULT_URL=").size());
}

// Garbage bytes and well-formed but wrong messages on every channel of a running run (another run id,
// wrong sizes, NaN, ticks far ahead or already past), from a process that has the run's key (an insider, or
// a run with run.authenticate: false): each process's own checks keep them out; the run completes with a
// clean run's tables.
TEST_F(HandarmRun, HostileMessagesDuringARunChangeNothing) {
  const std::string config = configVariant("planar_line", folder_, 60.0);  // long enough for 200 rounds under load
  const std::string key = newKeyFile("insider");
  const Background launcher = start(
      {kRun, config, "--run-id", "target", "--output", folder_ + "/run", "--key-file", key}, folder_ + "/run.out");
  awaitRows(launcher, folder_ + "/run", 50);
  transport::Bus bus(runUrl(folder_ + "/run"), "TARGET_", transport::Listen::kOwnPorts, transport::readRunKeyFile(key));
  std::mt19937 random(7);
  const auto ours = [](auto message, int64_t tick) {
    message.run_id = "target";
    message.tick = tick;
    return message;
  };
  int rounds = 0;
  for (; rounds < 200 && childrenOf(launcher.pid).size() == 4; ++rounds) {
    const int round = rounds;
    std::vector<uint8_t> garbage(static_cast<size_t>(random() % 300));
    for (uint8_t& byte : garbage) byte = static_cast<uint8_t>(random());
    for (const std::string& suffix : transport::channelSuffixes(transport::RunMessages{})) {
      bus.publishRaw(bus.channel(suffix), garbage.data(), static_cast<int>(garbage.size()));
    }
    bus.publish(sampleJointState(round));                   // another run
    bus.publish(ours(sampleJointState(round), 1'000'000));  // far ahead, and 3 joints of 4
    bus.publish(ours(sampleJointCommand(round), 0));        // tick 0 is long past, 2 joints of 4
    handarm::joint_command_t nan_command = ours(sampleJointCommand(round), 1'000'000);
    nan_command.position.assign(4, std::nan(""));
    nan_command.velocity.assign(4, 0.0);
    nan_command.num_joints = 4;
    bus.publish(nan_command);
    bus.publish(ours(sampleSetpoint(round), 1'000'000));
    bus.publish(ours(sampleGains(round), 2'000'000));
    bus.publish(ours(sampleForce(round), 1));
    bus.publish(ours(sampleIkStatus(round), -5));
    bus.publish(sampleRunControl(round));  // another run's STOP
    // Of the run's sizes but malformed, beyond the run or far from where it is (it is at tick 50 to
    // some thousands of 12000): a 9-valued set-point, a 1-joint state, the last tick's IK status with
    // NaN and a sound one long before the end, inf, huge ticks, far-ahead and stale ticks.
    handarm::setpoint_t nine = ours(sampleSetpoint(round), 40);
    nine.task_dim = 9;
    nine.x_d.assign(9, 0.5);
    nine.xdot_d.assign(9, 0.0);
    nine.force_dim = 0;
    nine.f_d.clear();
    bus.publish(nine);
    handarm::joint_state_t one_joint = ours(sampleJointState(round), 1 + round % 3);
    one_joint.num_joints = 1;
    one_joint.position = one_joint.velocity = one_joint.effort = {0.1};
    bus.publish(one_joint);
    handarm::ik_status_t last = ours(sampleIkStatus(round), 12000);
    bus.publish(last);
    last.tracking_error = std::nan("");
    bus.publish(last);
    last.tracking_error = std::numeric_limits<double>::infinity();
    last.tick = 11000;
    bus.publish(last);
    for (const int64_t tick :
         {int64_t{11000}, int64_t{1} << 60, std::numeric_limits<int64_t>::max(), int64_t{round % 40}}) {
      handarm::joint_state_t state = ours(sampleJointState(round), tick);
      state.num_joints = 4;
      state.position = state.velocity = state.effort = {0.1, 0.2, 0.3, 0.4};
      bus.publish(state);
      handarm::joint_command_t command = ours(sampleJointCommand(round), tick);
      command.num_joints = 4;
      command.position = command.velocity = {0.1, 0.2, 0.3, 0.4};
      bus.publish(command);
      handarm::setpoint_t setpoint = ours(sampleSetpoint(round), tick);
      setpoint.force_dim = 0;
      setpoint.f_d.clear();
      bus.publish(setpoint);
      handarm::gains_t gains = ours(sampleGains(round), tick);
      gains.alpha1 = 1.0;
      bus.publish(gains);
      handarm::ik_status_t status = ours(sampleIkStatus(round), tick);
      bus.publish(status);
      handarm::force_t force = ours(sampleForce(round), tick);
      force.num_sensors = 0;
      force.sensors.clear();
      bus.publish(force);
    }
    std::this_thread::sleep_for(2ms);
  }
  EXPECT_EQ(rounds, 200) << "the run ended before the hostile messages did";
  ASSERT_EQ(waitFor(launcher.pid, 60s), 0) << readFile(launcher.output);
  EXPECT_NE(readFile(launcher.output).find("schedule         to arm at 0.955 s\n"), std::string::npos)
      << readFile(launcher.output);
  EXPECT_NE(readFile(launcher.output).find("ticks            12001 of 12001 (60.000 s simulated)"), std::string::npos)
      << readFile(launcher.output);
  EXPECT_NE(readFile(launcher.output).find("tracking error   max 0.847 mm"), std::string::npos)
      << readFile(launcher.output);
  const CommandResult clean =
      runCommand({kRun, config, "--inproc", "--run-id", "target", "--output", folder_ + "/clean"});
  ASSERT_EQ(clean.exit_code, 0) << clean.out << clean.err;
  expectSameLoopTables(folder_ + "/run", folder_ + "/clean");
  EXPECT_EQ(readFile(folder_ + "/run/logger.log").find("kept out of the tables: 0 rejected"), std::string::npos)
      << "nothing hostile arrived: the test tests nothing";
}

// What would pass every process's own checks (the live ticks, with the run's id and sizes), from processes that
// do not have the run's key: forged commands of 1e6 rad and states, "exited" heartbeats and STOPs, unsigned and
// signed with another key, and the run's own messages sent again. Every one is refused for its MAC and counted,
// per process and reason; the run completes with a clean run's tables.
TEST_F(HandarmRun, MessagesFromOutsideTheRunAreRefusedCountedAndChangeNothing) {
  const std::string config = configVariant("planar_line", folder_, 60.0);
  const Background launcher =
      start({kRun, config, "--run-id", "target", "--output", folder_ + "/run"}, folder_ + "/run.out");
  awaitRows(launcher, folder_ + "/run", 50);
  const std::string url = runUrl(folder_ + "/run");
  transport::Bus outsider(url, "TARGET_");  // signs nothing, and sends what it heard as it heard it
  transport::Bus forger(url, "TARGET_", transport::Listen::kOwnPorts, transport::newRunKey());
  transport::Bus listener(url, "TARGET_", transport::Listen::kRunPort);  // hears the run's signed bytes
  std::vector<std::pair<std::string, std::vector<uint8_t>>> heard;
  int64_t live_tick = 0;
  const transport::Subscription everything = listener.subscribeRun(
      [&](const transport::RawMessage& raw) {
        const auto* bytes = static_cast<const uint8_t*>(raw.data);
        heard.emplace_back(raw.channel, std::vector<uint8_t>(bytes, bytes + raw.size));
        handarm::joint_state_t state;
        if (raw.channel == "TARGET_STATE" &&
            transport::decodeExactly(state, raw.data, raw.size - transport::kTrailerBytes)) {
          live_tick = state.tick;
        }
      },
      transport::kUnboundedQueue);
  int rounds = 0;
  for (; rounds < 200 && childrenOf(launcher.pid).size() == 4; ++rounds) {
    listener.handle(0ms);  // what came so far (handlePending would follow the run as long as it goes)
    for (transport::Bus* bus : {&outsider, &forger}) {
      for (int64_t tick = live_tick; tick < live_tick + 3; ++tick) {
        handarm::joint_command_t command = sampleJointCommand(tick);
        command.run_id = "target";
        command.num_joints = 4;
        command.position.assign(4, 1e6);
        command.velocity.assign(4, 0.0);
        bus->publish(command);
        handarm::joint_state_t state = sampleJointState(tick);
        state.run_id = "target";
        state.num_joints = 4;
        state.position = state.velocity = state.effort = {0.1, 0.2, 0.3, 0.4};
        bus->publish(state);
      }
      handarm::process_status_t exited = sampleProcessStatus(live_tick);
      exited.run_id = "target";
      exited.state = "exited";
      exited.exit_code = 3;
      bus->publish(exited);
      handarm::run_control_t stop = sampleRunControl(live_tick);
      stop.run_id = "target";
      bus->publish(stop);
    }
    for (const auto& [channel, bytes] : heard)
      outsider.publishRaw(channel, bytes.data(), static_cast<int>(bytes.size()));
    heard.clear();
    std::this_thread::sleep_for(2ms);
  }
  EXPECT_GE(rounds, 20) << "the run ended before the forged messages came";
  ASSERT_EQ(waitFor(launcher.pid, 60s), 0) << readFile(launcher.output);
  const CommandResult clean =
      runCommand({kRun, config, "--inproc", "--run-id", "target", "--output", folder_ + "/clean"});
  ASSERT_EQ(clean.exit_code, 0) << clean.out << clean.err;
  expectSameLoopTables(folder_ + "/run", folder_ + "/clean");
  const nlohmann::json refused =
      nlohmann::json::parse(readFile(folder_ + "/run/run.json")).at("summary").at("authentication").at("refused");
  // Each process hears its own ports: the plant the commands, the IK the states, every one the heartbeats and
  // run control; the launcher and the logger everything.
  for (const std::string process : {"launcher", "logger", "plant", "ik", "supervisor"}) {
    ASSERT_TRUE(refused.contains(process)) << refused.dump();
    for (const std::string reason : {"unsigned_count", "forged_count", "replayed_count"}) {
      EXPECT_GT(refused.at(process).at(reason).get<int64_t>(), 0) << process << " " << reason << ": " << refused.dump();
    }
  }
  std::smatch line;
  const std::string summary = readFile(folder_ + "/run/summary.txt");
  ASSERT_TRUE(std::regex_search(summary, line,
                                std::regex("authentication   every message signed with the run's key; refused for "
                                           "their MAC: (.*)\n")))
      << summary;
  EXPECT_TRUE(std::regex_search(line[1].str(), std::regex("^ik \\d+ unsigned, \\d+ forged, \\d+ replayed; launcher ")))
      << line[1];
  EXPECT_GT(rowsIn(folder_ + "/run/mac_rejects.csv"), 1u);
}

// run.authenticate: false, for tools that cannot sign: only when asked for, said at the start and in the summary;
// its tables are those of a signed run.
TEST_F(HandarmRun, AnUnauthenticatedRunMustBeAskedForAndIsSaidToBeOne) {
  const std::string config = withRunKeys(configVariant("planar_line", folder_, 1.0), "  authenticate: false\n");
  const CommandResult refused = runCommand({kRun, config, "--output", folder_ + "/refused"});
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_EQ(refused.err, "handarm-run: " + config +
                             ": run.authenticate: false lets any process that can send to the run's ports write its "
                             "tables: pass --allow-unauthenticated if that is meant\n");
  EXPECT_FALSE(fs::exists(folder_ + "/refused"));
  const CommandResult open =
      runCommand({kRun, config, "--allow-unauthenticated", "--run-id", "open", "--output", folder_ + "/open"});
  ASSERT_EQ(open.exit_code, 0) << open.out << open.err;
  EXPECT_NE(open.err.find("handarm-run: warning: run.authenticate is false: the run's messages are not signed, and "
                          "any process that can send to its ports can write its tables\n"),
            std::string::npos)
      << open.err;
  EXPECT_NE(open.out.find("  authentication   off (run.authenticate: false): any process that could send to the "
                          "run's ports could write its tables\n"),
            std::string::npos)
      << open.out;
  const CommandResult sign = runCommand(
      {kRun, configVariant("planar_line", folder_, 1.0), "--run-id", "open", "--output", folder_ + "/signed"});
  ASSERT_EQ(sign.exit_code, 0) << sign.out << sign.err;
  expectSameTickTables(folder_ + "/open", folder_ + "/signed");
  const std::string key = newKeyFile("readable");
  chmod(key.c_str(), 0644);
  const CommandResult readable = runCommand({kRun, config, "--key-file", key, "--output", folder_ + "/readable"});
  EXPECT_EQ(readable.exit_code, 2);
  const CommandResult shared = runCommand(
      {kRun, configVariant("planar_line", folder_, 1.0), "--key-file", key, "--output", folder_ + "/readable"});
  EXPECT_EQ(shared.exit_code, 2);
  EXPECT_EQ(shared.err, "handarm-run: --key-file " + key +
                            ": the key file may be read or written by other users (mode 0644): chmod 600 " + key +
                            "\n");
}

// A logger that cannot keep every message (SIGSTOPped until the end of the run, its receive buffer far
// smaller than the rest of the run): every process finishes, but the run is "completed with gaps", exit 3,
// and the summary names what each table misses.
TEST_F(HandarmRun, ALoggerThatLostMessagesMakesTheRunCompletedWithGapsExit3) {
  const std::string config = withRunKeys(configVariant("planar_line", folder_, 6.0), "  heartbeat_timeout: 30.0\n");
  const Background launcher = start(
      {kRun, config, "--lcm-url", "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=100000", "--output", folder_ + "/run"},
      folder_ + "/run.out");
  awaitRows(launcher, folder_ + "/run", 20);
  pid_t logger = -1;
  for (const auto& [pid, name] : childrenOf(launcher.pid)) logger = name == "handarm-logger" ? pid : logger;
  ASSERT_GT(logger, 0);
  ASSERT_EQ(kill(logger, SIGSTOP), 0);  // the launcher's stop at the end wakes it (SIGTERM, SIGCONT)
  EXPECT_EQ(waitFor(launcher.pid, 60s), 3) << readFile(launcher.output);
  const std::string output = readFile(launcher.output);
  EXPECT_NE(output.find("): completed with gaps\n"), std::string::npos) << output;
  EXPECT_NE(output.find("  gap              state.csv misses "), std::string::npos) << output;
  EXPECT_NE(output.find(" of 1201 ticks, the first "), std::string::npos) << output;
  EXPECT_LT(rowsIn(folder_ + "/run/state.csv"), 1u + 1201u);
}

// A stalled process (SIGSTOP) sends no heartbeat: the launcher names it and stops the run.
TEST_F(HandarmRun, AStalledProcessIsNamedAndTheRunStopped) {
  const std::string config = withRunKeys(configVariant("planar_line", folder_, 600.0), "  heartbeat_timeout: 1.0\n");
  const Background launcher = start({kRun, config, "--output", folder_ + "/run"}, folder_ + "/run.out");
  awaitRows(launcher, folder_ + "/run", 100);
  const auto children = childrenOf(launcher.pid);
  pid_t ik = -1;
  for (const auto& [pid, name] : children) ik = name == "handarm-ik" ? pid : ik;
  ASSERT_GT(ik, 0);
  ASSERT_EQ(kill(ik, SIGSTOP), 0);
  const int code = waitFor(launcher.pid, 5s);
  EXPECT_EQ(code, 1) << readFile(launcher.output);
  EXPECT_NE(readFile(launcher.output).find("ik stalled"), std::string::npos) << readFile(launcher.output);
  for (const auto& [pid, name] : children) EXPECT_FALSE(alive(pid)) << name;
  expectWholeTicks(folder_ + "/run");
}

// Real time with a control period longer than the heartbeat timeout: the plant's wait for the next
// tick still sends its heartbeats.
TEST_F(HandarmRun, ARealTimePeriodLongerThanTheHeartbeatTimeoutIsNoStall) {
  std::string text = readFile(configVariant("planar_line", folder_, 2.0));
  text = std::regex_replace(text, std::regex("clock: lockstep"), "clock: realtime\n  heartbeat_timeout: 0.3");
  text = std::regex_replace(text, std::regex("period: 0.005"), "period: 0.5");
  std::ofstream(folder_ + "/slow.yaml") << text;
  const CommandResult r = runCommand({kRun, folder_ + "/slow.yaml", "--output", folder_ + "/run"});
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(rowsIn(folder_ + "/run/state.csv"), 1u + 5u);
}

// The pid of the launcher's child `program` (e.g. "handarm-ik"), or -1.
pid_t childNamed(const Background& launcher, const std::string& program) {
  pid_t found = -1;
  for (const auto& [pid, name] : childrenOf(launcher.pid)) found = name == program.substr(0, 15) ? pid : found;
  return found;
}

// A process asked to stop (SIGTERM: the plant and the IK exit 0, "stopped"; the supervisor 130, as its 0
// announces the end) before the end of the run fails the run, named, within the heartbeat timeout: the
// others are not left waiting for it.
TEST_F(HandarmRun, AProcessThatStopsBeforeTheEndFailsTheRunAndIsNamed) {
  const std::string config = configVariant("planar_line", folder_, 600.0);
  for (const auto& [victim, named] :
       std::vector<std::pair<std::string, std::string>>{{"plant", "plant exited with code 0 before the end of the run"},
                                                        {"ik", "ik exited with code 0 before the end of the run"},
                                                        {"supervisor", "supervisor exited with code 130"}}) {
    SCOPED_TRACE(victim);
    const fs::path output = fs::path(folder_) / victim;
    const Background launcher = start({kRun, config, "--output", output.string()}, folder_ + "/" + victim + ".out");
    awaitRows(launcher, output, 100);
    const auto children = childrenOf(launcher.pid);
    const pid_t target = childNamed(launcher, "handarm-" + victim);
    ASSERT_GT(target, 0);
    ASSERT_EQ(kill(target, SIGTERM), 0);
    const int code = waitFor(launcher.pid, 20s);  // a hang guard: the heartbeat timeout is 2 s
    if (code == -1) kill(launcher.pid, SIGKILL), waitFor(launcher.pid, 5s);
    EXPECT_EQ(code, 1) << readFile(launcher.output);
    EXPECT_NE(readFile(launcher.output).find("handarm-run: " + named), std::string::npos) << readFile(launcher.output);
    for (const auto& [pid, name] : children) EXPECT_FALSE(alive(pid)) << name;
    expectWholeTicks(output);
  }
}

// The launcher itself paused (SIGSTOP) for less than the heartbeat timeout: it hears nothing meanwhile
// (and may lose what came), which is no process's stall: the run completes.
TEST_F(HandarmRun, ALauncherPausedForLessThanTheHeartbeatTimeoutStillCompletes) {
  // Long enough that the run outlasts the pause at 10,000 ticks/s.
  const std::string config = configVariant("planar_line", folder_, 150.0);
  const Background launcher = start({kRun, config, "--output", folder_ + "/run"}, folder_ + "/run.out");
  awaitRows(launcher, folder_ + "/run", 100);
  ASSERT_EQ(kill(launcher.pid, SIGSTOP), 0);
  std::this_thread::sleep_for(1500ms);
  const bool plant_ran_through_the_pause = childNamed(launcher, "handarm-plant") > 0;
  ASSERT_EQ(kill(launcher.pid, SIGCONT), 0);
  ASSERT_TRUE(plant_ran_through_the_pause) << "the run ended during the pause: the test tests nothing";
  EXPECT_EQ(waitFor(launcher.pid, 60s), 0) << readFile(launcher.output);
  EXPECT_EQ(rowsIn(folder_ + "/run/state.csv"), 1u + 30001u);
}

// Heartbeats come four times per heartbeat_timeout, so a short timeout is no false stall.
TEST_F(HandarmRun, AShortHeartbeatTimeoutIsNoFalseStall) {
  const std::string config = withRunKeys(configVariant("planar_line", folder_, 2.0), "  heartbeat_timeout: 0.3\n");
  const CommandResult r = runCommand({kRun, config, "--output", folder_ + "/run"});
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(rowsIn(folder_ + "/run/state.csv"), 1u + 401u);
}

// The files of a run's output folder (hidden ones too) with their contents.
std::map<std::string, std::string> folderContents(const fs::path& folder) {
  std::map<std::string, std::string> contents;
  for (const fs::directory_entry& entry : fs::directory_iterator(folder)) {
    contents[entry.path().filename().string()] = entry.is_regular_file() ? readFile(entry.path()) : "(a folder)";
  }
  return contents;
}

// A second run into the folder of a running one is refused (exit 2, naming the folder and the run) and
// touches nothing of it.
TEST_F(HandarmRun, ASecondRunIntoTheFolderOfARunningOneIsRefused) {
  const std::string config = configVariant("planar_line", folder_, 600.0);
  const std::string output = folder_ + "/run";
  const Background first = start({kRun, config, "--run-id", "first", "--output", output}, folder_ + "/first.out");
  awaitRows(first, output, 100);
  for (const std::vector<std::string>& how : {std::vector<std::string>{}, std::vector<std::string>{"--inproc"}}) {
    std::vector<std::string> argv = {kRun, config, "--run-id", "second", "--output", output};
    argv.insert(argv.end(), how.begin(), how.end());
    const Background second = start(argv, folder_ + "/second.out");
    const int code = waitFor(second.pid, 20s);  // a hang guard: the second run is refused at once
    if (code == -1) kill(second.pid, SIGKILL), waitFor(second.pid, 5s);
    EXPECT_EQ(code, 2) << readFile(second.output);
    EXPECT_NE(readFile(second.output)
                  .find("handarm-run: output folder '" + output + "' is in use by run first (pid " +
                        std::to_string(first.pid) + ")"),
              std::string::npos)
        << readFile(second.output);
  }
  const size_t rows = rowsIn(output + "/state.csv");
  std::this_thread::sleep_for(100ms);
  EXPECT_GT(rowsIn(output + "/state.csv"), rows) << "the first run's table no longer grows";
  ASSERT_EQ(kill(first.pid, SIGINT), 0);
  EXPECT_EQ(waitFor(first.pid, 10s), 130) << readFile(first.output);
  EXPECT_EQ(column(output + "/state.csv", "run_id").front(), "first");
  expectWholeTicks(output);
}

// A run that fails before its first tick (here the supervisor refuses its start) leaves the previous
// run's files exactly as they were; a run that ticked replaces them.
TEST_F(HandarmRun, ARunThatFailsBeforeItsFirstTickKeepsThePreviousRunsFiles) {
  const std::string config = configVariant("planar_line", folder_, 0.5);
  const std::string output = folder_ + "/run";
  const CommandResult previous = runCommand({kRun, config, "--run-id", "previous", "--output", output});
  ASSERT_EQ(previous.exit_code, 0) << previous.out << previous.err;
  const auto before = folderContents(output);
  const CommandResult failed =
      runCommand({runWithARefusingSupervisor(folder_), config, "--run-id", "failed", "--output", output});
  EXPECT_EQ(failed.exit_code, 1) << failed.out << failed.err;
  EXPECT_NE(failed.err.find("handarm-run: supervisor exited with code 2\nhandarm-run: no tick was run: " + output +
                            " keeps the previous run's files\n"),
            std::string::npos)
      << failed.err;
  EXPECT_EQ(folderContents(output), before);
  const CommandResult next = runCommand({kRun, config, "--run-id", "next", "--output", output});
  ASSERT_EQ(next.exit_code, 0) << next.out << next.err;
  EXPECT_EQ(column(output + "/state.csv", "run_id").front(), "next");
  EXPECT_FALSE(fs::exists(output + "/.previous"));
}

// The config edited as soon as the launcher checked it (while its processes start): every process runs
// the checked config, the copy in the output folder, with the robot found from the original's folder.
// A launcher that died during its run left the previous run's files aside (.previous): the next run looks whether
// the dead one's state table holds a row, reading it only as a regular file of the folder. A FIFO there hung it.
TEST_F(HandarmRun, AStateTableLeftAsNoRegularFileByADeadRunIsRefusedNamingIt) {
  const fs::path output = fs::path(folder_) / "run";
  fs::create_directories(output / ".previous");
  ASSERT_EQ(mkfifo((output / "state.csv").c_str(), 0644), 0);
  const Background run =
      start({kRun, kConfigs + "/planar_line.yaml", "--inproc", "--output", output.string()}, folder_ + "/run.out");
  const int code = waitFor(run.pid, 60s);
  if (code == -1) kill(run.pid, SIGKILL), waitFor(run.pid, 5s);
  EXPECT_EQ(code, 2) << "-1: hung on the FIFO";
  EXPECT_EQ(readFile(run.output), "handarm-run: " + (output / "state.csv").string() +
                                      ": cannot open the run's file: not a regular file (a FIFO)\n");
}

TEST_F(HandarmRun, AConfigEditedDuringTheStartChangesNothingOfTheRun) {
  fs::create_directories(folder_ + "/configs");
  std::string text = readFile(kConfigs + "/planar_line.yaml");
  const std::string robots = fs::relative(kConfigs, folder_ + "/configs").string() + "/robots/";
  text = std::regex_replace(text, std::regex("robot: robots/"), "robot: " + robots);  // relative, from elsewhere
  const std::string config = folder_ + "/configs/planar_line.yaml";
  std::ofstream(config) << text;
  const Background launcher = start({kRun, config, "--output", folder_ + "/run"}, folder_ + "/run.out");
  const auto deadline = Clock::now() + 20s;
  const auto checked = [&] {
    return readFile(launcher.output).find("handarm-run: planar_line (1200 ticks") != std::string::npos;
  };
  while (!checked() && Clock::now() < deadline) std::this_thread::sleep_for(1ms);
  std::ofstream(config) << std::regex_replace(text, std::regex("\n  duration: 6.0"), "\n  duration: 1.0");
  ASSERT_NE(readFile(config), text);
  EXPECT_EQ(waitFor(launcher.pid, 60s), 0) << readFile(launcher.output);
  EXPECT_EQ(rowsIn(folder_ + "/run/state.csv"), 1u + 1201u);
  EXPECT_EQ(readFile(folder_ + "/run/run.yaml"), text);
}

// A process handed the fingerprint of the robot the launcher checked refuses another robot (one edited
// during the start) with exit 2, naming the robot file.
TEST_F(HandarmRun, AProcessRefusesARobotOtherThanTheOneChecked) {
  const std::string robot = kConfigs + "/robots/planar4.yaml";
  for (const std::string program : {"handarm-plant", "handarm-ik", "handarm-supervisor"}) {
    const CommandResult r = runCommand({std::string(HANDARM_BIN_DIR) + "/" + program, kConfigs + "/planar_line.yaml",
                                        "--robot-fingerprint", "0123456789abcdef", "--run-id", "x"});
    EXPECT_EQ(r.exit_code, 2) << program << r.err;
    EXPECT_NE(r.err.find(robot + ": the robot changed since handarm-run checked it"), std::string::npos) << r.err;
  }
  const CommandResult logger =
      runCommand({std::string(HANDARM_BIN_DIR) + "/handarm-logger", "--output", folder_ + "/log", "--lcm-url",
                  "memq://", "--config", kConfigs + "/planar_line.yaml", "--run-id", "x", "--robot-fingerprint", "0"});
  EXPECT_EQ(logger.exit_code, 2) << logger.err;
  EXPECT_NE(logger.err.find(robot + ": the robot changed since handarm-run checked it"), std::string::npos)
      << logger.err;
}

// The disk fills during the run: the logger stops with the reason, the launcher stops the run and says the disk
// is full, and every table ends in a whole row.
TEST_F(HandarmRun, AFullDiskStopsTheRunCleanlyAndKeepsWholeRows) {
  const std::string output = folder_ + "/small";
  fs::create_directories(output);
  if (unshare(CLONE_NEWNS) != 0 || mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0 ||
      mount("tmpfs", output.c_str(), "tmpfs", 0, "size=256k") != 0) {
    GTEST_SKIP() << "a small tmpfs needs root: " << std::strerror(errno);
  }
  const CommandResult r = runCommand({kRun, configVariant("planar_line", folder_, 600.0), "--output", output});
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("No space left on device"), std::string::npos) << r.out;
  // The headline says the disk is full first: the logger's failure (it could not write its rows) comes of it.
  EXPECT_TRUE(
      std::regex_search(r.err, std::regex("(^|\n)handarm-run: the disk is full \\(cannot write " + output +
                                          "/run.json: No space left on device\\); logger exited with code 1\n$")))
      << r.err;
  for (const std::string record : {"run.json", "summary.txt"}) {  // whole or not there: an empty one failed `view`
    if (fs::exists(output + "/" + record)) {
      EXPECT_GT(fs::file_size(output + "/" + record), 0u) << record;
    }
  }
  for (const std::string table : {"state.csv", "command.csv", "ik_status.csv"}) {
    const std::string text = readFile(output + "/" + table);
    ASSERT_FALSE(text.empty()) << table;
    EXPECT_EQ(text.back(), '\n') << table << " ends in a cut row";
  }
  umount(output.c_str());
}

TEST_F(HandarmRun, AnOutputFolderThatCannotBeMadeIsRefusedBeforeTheRun) {
  std::ofstream(folder_ + "/file") << "a file, not a folder\n";
  const CommandResult file = runCommand({kRun, kConfigs + "/planar_line.yaml", "--output", folder_ + "/file/x"});
  EXPECT_EQ(file.exit_code, 2);
  EXPECT_NE(file.err.find("output folder '" + folder_ + "/file/x':"), std::string::npos) << file.err;
}

// The CSVs must not go into /, nor a summary.txt replace one there; /proc, /sys and /dev hold no files.
TEST_F(HandarmRun, AnOutputFolderOnTheRootASystemTreeOrAFileIsRefusedNamingTheOption) {
  std::ofstream(folder_ + "/file") << "a file, not a folder\n";
  fs::create_directory_symlink("/proc", folder_ + "/proc_link");
  const std::vector<std::pair<std::string, std::string>> refused = {
      {"/", "'/' is the filesystem root: give a folder of its own"},
      {"/proc/handarm-run", "'/proc/handarm-run' is under /proc, which holds no files of a run"},
      {folder_ + "/proc_link/x", "'" + folder_ + "/proc_link/x' is under /proc"},
      {"/sys/x", "'/sys/x' is under /sys"},
      {"/dev/null", "'/dev/null' is under /dev"},
      {folder_ + "/file", "'" + folder_ + "/file' exists and is not a folder"}};
  for (const auto& [output, message] : refused) {
    const CommandResult r = runCommand({kRun, kConfigs + "/planar_line.yaml", "--output", output});
    EXPECT_EQ(r.exit_code, 2) << output << r.out << r.err;
    EXPECT_NE(r.err.find("--output " + message), std::string::npos) << r.err;
  }
  EXPECT_EQ(readFile(folder_ + "/file"), "a file, not a folder\n");
}

// Only the transports a run can use, nothing beyond this host unless asked: file:// would overwrite
// its file with an event log, memq:// cannot reach other processes, ttl > 0 leaves the host.
TEST_F(HandarmRun, OnlyUdpmOnThisHostOrMemqInProcessUnlessTheNetworkIsAllowed) {
  const std::string config = kConfigs + "/planar_line.yaml";
  const std::string event_log = folder_ + "/events.log";
  std::ofstream(event_log) << "keep\n";
  const CommandResult file =
      runCommand({kRun, config, "--lcm-url", "file://" + event_log + "?mode=w", "--output", folder_ + "/o"});
  EXPECT_EQ(file.exit_code, 2);
  EXPECT_NE(file.err.find("--lcm-url: 'file://" + event_log +
                          "?mode=w': a run uses only udpm:// (or memq:// within one process)"),
            std::string::npos)
      << file.err;
  EXPECT_EQ(readFile(event_log), "keep\n");
  const CommandResult memq = runCommand({kRun, config, "--lcm-url", "memq://", "--output", folder_ + "/o"});
  EXPECT_EQ(memq.exit_code, 2);
  EXPECT_NE(memq.err.find("--lcm-url: 'memq://': memq:// works only within one process: run with --inproc"),
            std::string::npos)
      << memq.err;
  const std::string ttl1 = "udpm://239.255.76.67:7813?ttl=1";
  const CommandResult far = runCommand({kRun, config, "--lcm-url", ttl1, "--output", folder_ + "/o"});
  EXPECT_EQ(far.exit_code, 2);
  EXPECT_NE(
      far.err.find("--lcm-url: '" + ttl1 + "': ttl=1 sends the run's packets beyond this host: pass --allow-network"),
      std::string::npos)
      << far.err;
  const CommandResult wrapped = runCommand(
      {kRun, config, "--lcm-url", "udpm://239.255.76.67:7813?ttl=256", "--allow-network", "--output", folder_ + "/o"});
  EXPECT_EQ(wrapped.exit_code, 2);
  EXPECT_NE(wrapped.err.find("ttl must be a whole number in 0..255"), std::string::npos) << wrapped.err;
  // The run also uses the five ports after the URL's (its delivery ports).
  const std::string last_ports = "udpm://239.255.76.67:65533?ttl=0";
  const CommandResult no_room = runCommand({kRun, config, "--lcm-url", last_ports, "--output", folder_ + "/o"});
  EXPECT_EQ(no_room.exit_code, 2);
  EXPECT_NE(no_room.err.find("--lcm-url: '" + last_ports +
                             "': the port must be a number in 1..65530 (a run also uses the 5 ports after its own)"),
            std::string::npos)
      << no_room.err;
  EXPECT_FALSE(fs::exists(folder_ + "/o"));
  // The config's URL follows the same rules; `check` says what the run would do.
  const std::string planar = configVariant("planar_line", folder_, 6.0);
  const std::string far_config = withRunKeys(planar, "  lcm_url: \"udpm://239.255.76.67:7813?ttl=255\"\n");
  const CommandResult refused = runCommand({kRun, "check", far_config});
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find(far_config + ": run.lcm_url: 'udpm://239.255.76.67:7813?ttl=255': ttl=255 sends"),
            std::string::npos)
      << refused.err;
  const CommandResult allowed = runCommand({kRun, "check", far_config, "--allow-network"});
  EXPECT_EQ(allowed.exit_code, 0) << allowed.err;
  EXPECT_NE(
      allowed.err.find("warning: udpm://239.255.76.67:7813?ttl=255 has ttl=255: the run's multicast packets leave "
                       "this host"),
      std::string::npos)
      << allowed.err;
  const CommandResult in_process =
      runCommand({kRun, withRunKeys(planar, "  lcm_url: memq://\n"), "--inproc", "--output", folder_ + "/memq"});
  EXPECT_EQ(in_process.exit_code, 0) << in_process.err;
  const CommandResult empty = runCommand({kRun, "check", withRunKeys(planar, "  lcm_url: \"\"\n")});
  EXPECT_EQ(empty.exit_code, 0) << empty.err;  // "": the default URL
}

// LCM channel names end at 63 characters; the longest is <RUN ID>_RUN_CONTROL.
TEST_F(HandarmRun, ARunIdTooLongForTheChannelNamesIsRefusedBeforeAnythingStarts) {
  const std::string run_id(52, 'r');
  const CommandResult r =
      runCommand({kRun, kConfigs + "/planar_line.yaml", "--run-id", run_id, "--output", folder_ + "/o"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--run-id '" + run_id +
                       "': use 1 to 51 letters, digits, '-', '_' or '.' (LCM channel names end at "
                       "63 characters)"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(folder_ + "/o"));
}

// A FIFO blocked `check` (and the run) forever, waiting for a writer.
TEST_F(HandarmRun, AConfigOrRobotThatIsNotARegularFileIsRefusedWithExit2) {
  const std::string fifo = folder_ + "/fifo.yaml";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const CommandResult config = runCommand({kRun, "check", fifo});
  EXPECT_EQ(config.exit_code, 2);
  EXPECT_NE(config.err.find(fifo + ": cannot open the file: not a regular file (a FIFO)"), std::string::npos)
      << config.err;
  std::string text =
      std::regex_replace(readFile(kConfigs + "/planar_line.yaml"), std::regex("robot: [^\n]*"), "robot: robot.urdf");
  std::ofstream(folder_ + "/robot_fifo.yaml") << text;
  ASSERT_EQ(mkfifo((folder_ + "/robot.urdf").c_str(), 0600), 0);
  const CommandResult robot = runCommand({kRun, folder_ + "/robot_fifo.yaml", "--output", folder_ + "/o"});
  EXPECT_EQ(robot.exit_code, 2);
  EXPECT_NE(robot.err.find(folder_ + "/robot.urdf: cannot open URDF file: not a regular file (a FIFO)"),
            std::string::npos)
      << robot.err;
  EXPECT_FALSE(fs::exists(folder_ + "/o"));
}

// A 2,000-link chain took `check` over a minute and 1.8 GB, a 10,000-link one overflowed the stack.
TEST_F(HandarmRun, ARobotAboveTheModelSizeLimitIsRefusedAtOnce) {
  writeChainUrdf(folder_ + "/robot.urdf", 2000);
  std::ofstream(folder_ + "/chain.yaml")
      << "name: chain\nrobot: robot.urdf\ninitial_q: [0]\ntask: {type: position, frame: l1}\n"
         "controller: {scheme: solver, solver: dls}\nrun: {duration: 1.0}\n";
  const auto start = Clock::now();
  const CommandResult r = runCommand({kRun, "check", folder_ + "/chain.yaml"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(folder_ + "/robot.urdf: 2000 links, more than a robot may have (256)"), std::string::npos)
      << r.err;
  EXPECT_LT(Clock::now() - start, 30s);  // a hang guard
}

TEST_F(HandarmRun, EveryBadConfigIsRefusedWithExit2AndNothingStarted) {
  int checked = 0;
  for (const fs::directory_entry& entry : fs::directory_iterator(HANDARM_BAD_CONFIGS_DIR)) {
    if (entry.path().extension() != ".yaml") continue;
    // The parts of the message the file names on its first lines.
    std::vector<std::string> expected;
    for (const std::string& line : lines(readFile(entry.path()))) {
      if (line.rfind("# expect: ", 0) != 0) break;
      expected.push_back(line.substr(10));
    }
    ASSERT_FALSE(expected.empty()) << entry.path() << " names no part of its message (# expect: ...)";
    const std::string output = folder_ + "/" + entry.path().stem().string();
    const CommandResult r = runCommand({kRun, entry.path().string(), "--output", output});
    EXPECT_EQ(r.exit_code, 2) << entry.path() << r.out << r.err;
    for (const std::string& part : expected)
      EXPECT_NE(r.err.find(part), std::string::npos) << entry.path() << "\nstderr: " << r.err;
    EXPECT_NE(r.err.find(entry.path().string() + ":"), std::string::npos) << "the message names no file:\n" << r.err;
    EXPECT_FALSE(fs::exists(output)) << entry.path() << " wrote its output folder";
    const CommandResult check = runCommand({kRun, "check", entry.path().string()});
    EXPECT_EQ(check.exit_code, 2) << entry.path();
    ++checked;
  }
  EXPECT_GE(checked, 30);
  const CommandResult good = runCommand({kRun, "check", kConfigs + "/default.yaml"});
  EXPECT_EQ(good.exit_code, 0) << good.err;
  EXPECT_NE(good.out.find("default.yaml: ok (scenario puma_finger_line"), std::string::npos) << good.out;
}

TEST_F(HandarmRun, IsolatedRunCompletesInItsOwnNetworkNamespace) {
  const CommandResult r =
      runCommand({kRun, kConfigs + "/planar_line.yaml", "--isolated", "--run-id", "iso", "--output", folder_ + "/iso"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const CommandResult inproc = runCommand(
      {kRun, kConfigs + "/planar_line.yaml", "--inproc", "--run-id", "iso", "--output", folder_ + "/inproc"});
  expectSameTickTables(folder_ + "/iso", folder_ + "/inproc");
}

}  // namespace
}  // namespace handarm::test
