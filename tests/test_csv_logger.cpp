// The CSV writer (exact text, round-trip numbers, quoting, a file that survives its writer's death)
// and the logger role (one table per channel, header then rows, rejections).
#include <gtest/gtest.h>
#include <sched.h>
#include <sys/mount.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cfloat>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <random>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>

#include "handarm/io/csv.hpp"
#include "handarm/io/sha256.hpp"
#include "handarm/node/logger.hpp"
#include "lcm_samples.hpp"
#include "string_sink.hpp"

#include "test_files.hpp"

namespace handarm::test {
namespace {

using io::CsvLine;
using io::formatDouble;

TEST(Csv, NumbersAreShortestAndReadBackExactly) {
  EXPECT_EQ(formatDouble(0.1), "0.1");
  EXPECT_EQ(formatDouble(1.0 / 3.0), "0.3333333333333333");
  EXPECT_EQ(formatDouble(-0.0), "-0");
  EXPECT_EQ(formatDouble(1e-300), "1e-300");
  EXPECT_EQ(formatDouble(3.0), "3");
  EXPECT_EQ(formatDouble(NAN), "nan");
  EXPECT_EQ(formatDouble(-INFINITY), "-inf");
  std::mt19937_64 rng(7);
  for (int i = 0; i < 20000; ++i) {
    double value;
    const uint64_t bits = rng();
    std::memcpy(&value, &bits, sizeof value);
    if (!std::isfinite(value)) continue;
    const std::string text = formatDouble(value);
    EXPECT_EQ(std::strtod(text.c_str(), nullptr), value) << text;
  }
  for (const double edge : {DBL_MAX, DBL_MIN, 5e-324, -DBL_MAX}) {
    EXPECT_EQ(std::strtod(formatDouble(edge).c_str(), nullptr), edge);
  }
}

TEST(Csv, LineQuotesOnlyWhatNeedsQuoting) {
  CsvLine line;
  line.addText("plain");
  line.addText("a,b");
  line.addText("say \"hi\"");
  line.addText("two\nlines");
  line.addInteger(INT64_MIN);
  line.addNumber(2.5);
  line.addText("");
  EXPECT_EQ(line.fieldCount(), 7);
  EXPECT_EQ(line.finish(), "plain,\"a,b\",\"say \"\"hi\"\"\",\"two\nlines\",-9223372036854775808,2.5,\n");
  line.clear();
  line.addInteger(1);
  EXPECT_EQ(line.finish(), "1\n");
}

TEST(Csv, FileKeepsEveryLineWhenItsWriterIsKilled) {
  const std::string path = temporaryDirectory("csv") + "/rows.csv";
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    io::FileLineSink sink(path);
    for (int i = 0; i < 1000; ++i) sink.writeLine("row " + std::to_string(i) + "\n");
    raise(SIGKILL);  // no destructor, no exit handlers: only what already reached the kernel
  }
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  const std::string text = readFile(path);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1000);
  EXPECT_EQ(text.rfind("row 0\n", 0), 0u);
  EXPECT_EQ(text.substr(text.size() - 8), "row 999\n");
}

// A full disk: the write fails with its reason, and the file is cut back to its last whole row.
TEST(Csv, AFullDiskLeavesTheFileEndingInAWholeRow) {
  const std::string folder = temporaryDirectory("csv");
  // A 16 KiB tmpfs, mounted in a mount namespace of this test process's own.
  if (unshare(CLONE_NEWNS) != 0 || mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0 ||
      mount("tmpfs", folder.c_str(), "tmpfs", 0, "size=16k") != 0) {
    GTEST_SKIP() << "a small tmpfs needs root: " << std::strerror(errno);
  }
  const std::string path = folder + "/state.csv";
  {
    io::FileLineSink sink(path);
    const std::string row = std::string(99, 'x') + '\n';
    try {
      for (int i = 0; i < 1000; ++i) sink.writeLine(row);
      ADD_FAILURE() << "100 kB fitted on a 16 kB disk";
    } catch (const io::IoError& e) {
      EXPECT_STREQ(e.what(), ("cannot write to '" + path + "': No space left on device").c_str());
    }
  }
  const std::string text = readFile(path);
  EXPECT_GT(text.size(), 0u);
  EXPECT_EQ(text.size() % 100, 0u) << "a cut row at the end: " << text.size() << " bytes";
  umount(folder.c_str());
}

TEST(Csv, AFileThatCannotBeCreatedIsNamed) {
  try {
    io::FileLineSink sink("/nonexistent-dir/state.csv");
    ADD_FAILURE() << "no IoError";
  } catch (const io::IoError& e) {
    EXPECT_STREQ(e.what(), "cannot create '/nonexistent-dir/state.csv': No such file or directory");
  }
}

// FIPS 180-4's examples, and the lengths around the padding's block boundary (as sha256sum says).
TEST(Sha256, KnownAnswers) {
  EXPECT_EQ(io::sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(io::sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(io::sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(io::sha256Hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  EXPECT_EQ(io::sha256Hex(std::string(55, 'x')), "d5e285683cd4efc02d021a5c62014694958901005d6f71e89e0989fac77e4072");
  EXPECT_EQ(io::sha256Hex(std::string(63, 'x')), "75220b47218278e656f2013bb8f0c455a25eaf01e86c64924e9d48d89776d6f2");
  EXPECT_EQ(io::sha256Hex(std::string(64, 'x')), "7ce100971f64e7001e8fe5a51973ecdfe1ced42befe7ee8d5fd6219506b5393c");
}

// Collects each channel's lines in memory.
class MemorySinks {
 public:
  node::Logger::SinkFactory factory() {
    return [this](const std::string& channel) {
      ++opened_[channel];
      return std::make_unique<StringSink>(texts_[channel]);
    };
  }
  const std::string& text(const std::string& channel) { return texts_[channel]; }
  int opened(const std::string& channel) { return opened_[channel]; }

 private:
  std::map<std::string, std::string> texts_;
  std::map<std::string, int> opened_;
};

TEST(Logger, JointStateTableIsExact) {
  MemorySinks sinks;
  node::Logger logger(sinks.factory());
  logger.record("STATE", sampleJointState(3));
  logger.record("STATE", sampleJointState(4));
  EXPECT_EQ(
      sinks.text("STATE"),
      "t_s,run_id,tick,q_j1_rad,q_j2_rad,q_j3_rad,qd_j1_rad_s,qd_j2_rad_s,qd_j3_rad_s,tau_j1_nm,tau_j2_nm,tau_j3_nm\n"
      "0.003,run-a,3,0.1,-0.2,0.3333333333333333,1e-300,-0,2.5,3,4,-5.25\n"
      "0.004,run-a,4,0.1,-0.2,0.3333333333333333,1e-300,-0,2.5,3,4,-5.25\n");
  EXPECT_EQ(logger.rowsWritten(), 2);
  EXPECT_EQ(sinks.opened("STATE"), 1);
}

// The robot's joints name the columns, each in the unit of its kind (a prismatic joint in m, m/s, N).
TEST(Logger, JointColumnsTakeTheRobotsJointNamesAndUnits) {
  MemorySinks sinks;
  node::TableLabels labels;
  labels.joints = {{"shoulder", false}, {"slide", true}, {"wrist", false}};
  node::Logger logger(sinks.factory(), labels);
  logger.record("STATE", sampleJointState(3));
  logger.record("COMMAND", sampleJointCommand(3));
  EXPECT_EQ(sinks.text("STATE").substr(0, sinks.text("STATE").find('\n')),
            "t_s,run_id,tick,q_shoulder_rad,q_slide_m,q_wrist_rad,qd_shoulder_rad_s,qd_slide_m_s,qd_wrist_rad_s,"
            "tau_shoulder_nm,tau_slide_n,tau_wrist_nm");
  // Two joints of the command: the first two names.
  EXPECT_EQ(sinks.text("COMMAND"),
            "t_s,run_id,tick,q_shoulder_rad,q_slide_m,qd_shoulder_rad_s,qd_slide_m_s\n"
            "0.003,run-a,3,0.5,0.25,-0.125,0.0625\n");
}

TEST(Logger, ForceTableNamesEverySensorsColumnsByItsFrame) {
  MemorySinks sinks;
  node::Logger logger(sinks.factory());
  handarm::force_t force = sampleForce(1);
  force.sensors.resize(1);
  force.num_sensors = 1;
  logger.record("FORCE", force);
  EXPECT_EQ(sinks.text("FORCE"),
            "t_s,run_id,tick,f1_tip_fx_n,f1_tip_fy_n,f1_tip_fz_n,f1_tip_tx_nm,f1_tip_ty_nm,f1_tip_tz_nm,"
            "f1_tip_base_fx_n,f1_tip_base_fy_n,f1_tip_base_fz_n,f1_tip_base_tx_nm,f1_tip_base_ty_nm,f1_tip_base_tz_nm,"
            "f1_tip_contact_count\n"
            "0.001,run-a,1,0.1,0.2,0.30000000000000004,0.01,0.02,0.03,-0.1,-0.2,-0.30000000000000004,"
            "-0.01,-0.02,-0.03,1\n");
}

TEST(Logger, ScalarTablesAreExact) {
  MemorySinks sinks;
  node::Logger logger(sinks.factory());
  logger.record("IK_STATUS", sampleIkStatus(2));
  logger.record("SETPOINT", sampleSetpoint(2));
  logger.record("GAINS", sampleGains(2));
  EXPECT_EQ(sinks.text("IK_STATUS"),
            "t_s,run_id,tick,tracking_error_m,iterations_count,solver_time_us,phase_name,dropped_messages_count\n"
            "0.002,run-a,2,0.000125,7,12.5,converged,2\n");
  EXPECT_EQ(sinks.text("SETPOINT"),
            "t_s,run_id,tick,xd_x_m,xd_y_m,xd_z_m,xdotd_x_m_s,xdotd_y_m_s,xdotd_z_m_s,fd_x_n\n"
            "0.002,run-a,2,0.4,0.1,0.9,0.01,0,-0.02,2\n");
  EXPECT_EQ(sinks.text("GAINS"),
            "t_s,run_id,tick,alpha1_ratio,alpha2_ratio,alpha3_ratio,behaviour_name\n"
            "0.002,run-a,2,0,1,0.5,arm_only\n");
}

// A pose task's set-point: positions in m, the rotation vector in rad (and their rates per second).
TEST(Logger, SetpointColumnsCarryTheUnitOfTheirTaskCoordinate) {
  MemorySinks sinks;
  node::Logger logger(sinks.factory());
  handarm::setpoint_t pose = sampleSetpoint(2);
  pose.task_dim = 6;
  pose.x_d = {0.4, 0.1, 0.9, 0, 0, 1};
  pose.xdot_d = {0, 0, 0, 0, 0, 0};
  pose.force_dim = 0;
  pose.f_d.clear();
  logger.record("SETPOINT", pose);
  EXPECT_EQ(sinks.text("SETPOINT").substr(0, sinks.text("SETPOINT").find('\n')),
            "t_s,run_id,tick,xd_x_m,xd_y_m,xd_z_m,xd_rx_rad,xd_ry_rad,xd_rz_rad,"
            "xdotd_x_m_s,xdotd_y_m_s,xdotd_z_m_s,xdotd_rx_rad_s,xdotd_ry_rad_s,xdotd_rz_rad_s");
}

// Heartbeats and run commands carry the wall clock: in wall_time_s, and t_s is their tick's simulated time.
TEST(Logger, WallClockTablesHaveTheSimulatedTimeOfTheirTick) {
  MemorySinks sinks;
  node::TableLabels labels;
  labels.period = 0.005;
  node::Logger logger(sinks.factory(), labels);
  logger.record("RUN_CONTROL", sampleRunControl(9));
  logger.record("HEARTBEAT", sampleProcessStatus(400));
  handarm::process_status_t before_the_first_tick = sampleProcessStatus(-1);
  logger.record("HEARTBEAT", before_the_first_tick);
  EXPECT_EQ(sinks.text("RUN_CONTROL"),
            "t_s,wall_time_s,run_id,tick,command_code,command_name,reason\n"
            "0.045,1765584000.000009,run-a,9,2,stop,\"scenario complete, \"\"all\"\" done\"\n");
  EXPECT_EQ(sinks.text("HEARTBEAT"),
            "t_s,wall_time_s,run_id,tick,process_name,pid,state_name,exit_code,restarts_count,cpu_usage_ratio,"
            "rss_bytes\n"
            "2,1765584000.0004,run-a,400,ik,4242,running,0,1,0.75,10485760\n"
            "nan,1765583999.999999,run-a,-1,ik,4242,running,0,1,0.75,10485760\n");
}

// The run folder's vocabulary (docs/data.md): a unit on every number, names on every text column.
bool hasUnitOrIsExempt(const std::string& name) {
  static const std::regex unit(".*_(s|us|m|mm|rad|deg|rad_s|m_s|n|nm|bytes|pct|ratio|count)");
  static const std::set<std::string> exempt = {"t_s", "wall_time_s", "tick", "run_id", "pid", "exit_code", "reason"};
  static const std::regex text_name(".*_(name|code)");
  return exempt.count(name) > 0 || std::regex_match(name, unit) || std::regex_match(name, text_name);
}

template <class Message>
void expectWellFormedTable(const Message& message) {
  MemorySinks sinks;
  node::Logger logger(sinks.factory());
  logger.record("X", message);
  std::istringstream lines(sinks.text("X"));
  std::string header, row;
  std::getline(lines, header);
  std::getline(lines, row);
  std::set<std::string> names;
  std::istringstream fields(header);
  const std::regex snake_case("[a-z][a-z0-9_]*");
  for (std::string name; std::getline(fields, name, ',');) {
    EXPECT_TRUE(std::regex_match(name, snake_case)) << Message::getTypeName() << ": " << name;
    EXPECT_TRUE(names.insert(name).second) << Message::getTypeName() << ": " << name << " twice";
    EXPECT_TRUE(hasUnitOrIsExempt(name)) << Message::getTypeName() << ": " << name << " has no unit";
  }
  const bool wall_clock =
      std::is_same_v<Message, handarm::process_status_t> || std::is_same_v<Message, handarm::run_control_t>;
  EXPECT_EQ(header.rfind(wall_clock ? "t_s,wall_time_s,run_id,tick," : "t_s,run_id,tick,", 0), 0u) << header;
  EXPECT_EQ(logger.rejectedCount(), 0);
  EXPECT_FALSE(row.empty());
}

TEST(Logger, EveryTypeHasUniqueSnakeCaseColumnsWithUnitsStampedTheSameWay) {
  expectWellFormedTable(sampleJointState(1));
  expectWellFormedTable(sampleJointCommand(1));
  expectWellFormedTable(sampleForce(1));
  expectWellFormedTable(sampleSetpoint(1));
  expectWellFormedTable(sampleGains(1));
  expectWellFormedTable(sampleIkStatus(1));
  expectWellFormedTable(sampleProcessStatus(1));
  expectWellFormedTable(sampleRunControl(1));
}

TEST(Logger, OneTablePerChannel) {
  MemorySinks sinks;
  node::Logger logger(sinks.factory());
  logger.record("STATE", sampleJointState(1));
  logger.record("HEARTBEAT", sampleProcessStatus(1));
  logger.record("STATE", sampleJointState(2));
  logger.record("HEARTBEAT", sampleProcessStatus(2));
  EXPECT_EQ(std::count(sinks.text("STATE").begin(), sinks.text("STATE").end(), '\n'), 3);
  EXPECT_EQ(std::count(sinks.text("HEARTBEAT").begin(), sinks.text("HEARTBEAT").end(), '\n'), 3);
  EXPECT_EQ(sinks.opened("STATE"), 1);
  EXPECT_EQ(sinks.opened("HEARTBEAT"), 1);
}

TEST(Logger, RowsThatDoNotFitTheirTableAreRejectedAndNamed) {
  MemorySinks sinks;
  node::Logger logger(sinks.factory());
  logger.record("STATE", sampleJointState(1));
  handarm::joint_state_t longer = sampleJointState(2);
  longer.num_joints = 4;
  longer.position.push_back(0);
  longer.velocity.push_back(0);
  longer.effort.push_back(0);
  logger.record("STATE", longer);
  EXPECT_EQ(logger.lastRejection(), "STATE tick 2: 15 columns where the header has 12 (an array changed its size)");
  logger.record("STATE", sampleGains(3));
  EXPECT_EQ(logger.lastRejection(), "STATE carries joint_state_t, not gains_t");
  logger.recordUndecodable("MYSTERY", 17);
  EXPECT_EQ(logger.lastRejection(), "MYSTERY: 17 bytes that are no handarm message");
  logger.record("STATE", sampleJointState(4));
  EXPECT_EQ(logger.rejectedCount(), 3);
  EXPECT_EQ(logger.rowsWritten(), 2);
  EXPECT_EQ(std::count(sinks.text("STATE").begin(), sinks.text("STATE").end(), '\n'), 3);
}

}  // namespace
}  // namespace handarm::test
