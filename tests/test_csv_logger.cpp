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

#include "handarm/io/csv.hpp"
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
  EXPECT_EQ(sinks.text("STATE"),
            "t_s,run_id,tick,q1_rad,q2_rad,q3_rad,qd1_rad_s,qd2_rad_s,qd3_rad_s,tau1_nm,tau2_nm,tau3_nm\n"
            "0.003,run-a,3,0.1,-0.2,0.3333333333333333,1e-300,-0,2.5,3,4,-5.25\n"
            "0.004,run-a,4,0.1,-0.2,0.3333333333333333,1e-300,-0,2.5,3,4,-5.25\n");
  EXPECT_EQ(logger.rowsWritten(), 2);
  EXPECT_EQ(sinks.opened("STATE"), 1);
}

TEST(Logger, ForceTableNamesEverySensorsColumns) {
  MemorySinks sinks;
  node::Logger logger(sinks.factory());
  handarm::force_t force = sampleForce(1);
  force.sensors.resize(1);
  force.num_sensors = 1;
  logger.record("FORCE", force);
  EXPECT_EQ(sinks.text("FORCE"),
            "t_s,run_id,tick,s1_name,s1_fx_n,s1_fy_n,s1_fz_n,s1_tx_nm,s1_ty_nm,s1_tz_nm,"
            "s1_base_fx_n,s1_base_fy_n,s1_base_fz_n,s1_base_tx_nm,s1_base_ty_nm,s1_base_tz_nm,s1_contact\n"
            "0.001,run-a,1,f1_tip,0.1,0.2,0.30000000000000004,0.01,0.02,0.03,-0.1,-0.2,-0.30000000000000004,"
            "-0.01,-0.02,-0.03,1\n");
}

TEST(Logger, ScalarTablesAreExact) {
  MemorySinks sinks;
  node::Logger logger(sinks.factory());
  logger.record("IK_STATUS", sampleIkStatus(2));
  logger.record("RUN_CONTROL", sampleRunControl(9));
  logger.record("SETPOINT", sampleSetpoint(2));
  EXPECT_EQ(sinks.text("IK_STATUS"),
            "t_s,run_id,tick,tracking_error,iterations,solver_us,status,dropped_messages\n"
            "0.002,run-a,2,0.000125,7,12.5,converged,2\n");
  EXPECT_EQ(sinks.text("RUN_CONTROL"),
            "t_s,run_id,tick,command,command_name,reason\n"
            "1765584000.000009,run-a,9,2,stop,\"scenario complete, \"\"all\"\" done\"\n");
  EXPECT_EQ(sinks.text("SETPOINT"),
            "t_s,run_id,tick,x1_d,x2_d,x3_d,xdot1_d,xdot2_d,xdot3_d,f1_d\n"
            "0.002,run-a,2,0.4,0.1,0.9,0.01,0,-0.02,2\n");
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
  }
  EXPECT_EQ(header.rfind("t_s,run_id,tick,", 0), 0u) << header;
  EXPECT_EQ(logger.rejectedCount(), 0);
  EXPECT_FALSE(row.empty());
}

TEST(Logger, EveryTypeHasUniqueSnakeCaseColumnsStampedTheSameWay) {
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
