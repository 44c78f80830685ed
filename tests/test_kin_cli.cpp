// handarm-kin as users and scripts call it: its JSON answers, its batch mode and its errors.
#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "handarm/model/kinematics.hpp"
#include "run_command.hpp"
#include "test_files.hpp"
#include "test_support.hpp"

namespace handarm::test {
namespace {

using nlohmann::json;

const std::string kKin = std::string(HANDARM_BIN_DIR) + "/handarm-kin";

void expectBadInput(const CommandResult& result, const std::string& message) {
  EXPECT_EQ(result.exit_code, 2) << result.err;
  EXPECT_NE(result.err.find(message), std::string::npos) << "stderr: " << result.err;
  EXPECT_TRUE(result.out.empty()) << result.out;
}

TEST(HandarmKin, FkPrintsPositionRotationAndQuaternion) {
  const CommandResult r = kin({"fk", "--urdf", robotPath("puma560.urdf"), "--frame", "link6", "--q", "0,0,0,0,0,0"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json answer = json::parse(r.out);
  EXPECT_EQ(answer["frame"], "link6");
  const std::vector<double> position = answer["position"];
  EXPECT_NEAR(position[0], 0.4521, 1e-12);
  EXPECT_NEAR(position[1], -0.15005, 1e-12);
  EXPECT_NEAR(position[2], 1.10363, 1e-12);
  ASSERT_EQ(answer["rotation"].size(), 3u);
  const std::vector<double> quaternion = answer["quaternion"];
  ASSERT_EQ(quaternion.size(), 4u);
  Eigen::Matrix3d rotation;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) rotation(i, j) = answer["rotation"][i][j];
  const Eigen::Quaterniond from_json(quaternion[0], quaternion[1], quaternion[2], quaternion[3]);
  EXPECT_LT((from_json.toRotationMatrix() - rotation).norm(), 1e-12);
}

TEST(HandarmKin, FkAcceptsNegativeValuesAndAPointInTheFrame) {
  const CommandResult r =
      kin({"fk", "--urdf", robotPath("shadow_index.urdf"), "--frame", "fftip", "--q", "-3,0,0,0", "--point", "0,0,0"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<double> p = json::parse(r.out)["position"];
  // Outstretched finger turned by q1 = −3 rad about z0: a planar arc of radius 94 mm (Table I).
  EXPECT_NEAR(std::hypot(p[0], p[1]), 0.094, 1e-12);
  EXPECT_NEAR(p[2], 0.0, 1e-12);
}

TEST(HandarmKin, JacobianEqualsTheLibrarys) {
  const std::string urdf = robotPath("puma560_salisbury.urdf");
  const std::string q = "0.1,0.2,-0.3,0.4,0.5,0.6,0.1,0.2,0.3,-0.1,0.2,0.3,0.1,-0.2,0.3";
  const CommandResult r = kin({"jacobian", "--urdf", urdf, "--frame", "thumb_tip", "--q", q});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json answer = json::parse(r.out);
  EXPECT_EQ(answer["frame"], "thumb_tip");
  ASSERT_EQ(answer["jacobian"].size(), 6u);
  const model::Model model = model::Model::fromUrdfFile(urdf);
  model::Data data(model);
  Eigen::VectorXd qv(15);
  qv << 0.1, 0.2, -0.3, 0.4, 0.5, 0.6, 0.1, 0.2, 0.3, -0.1, 0.2, 0.3, 0.1, -0.2, 0.3;
  model::forwardKinematics(model, data, qv);
  model::Matrix6Xd expected(6, 15);
  model::frameJacobian(model, data, model.frameIndex("thumb_tip"), expected);
  for (int row = 0; row < 6; ++row) {
    ASSERT_EQ(answer["jacobian"][row].size(), 15u);
    for (int col = 0; col < 15; ++col) EXPECT_EQ(answer["jacobian"][row][col].get<double>(), expected(row, col));
  }
}

TEST(HandarmKin, ListJointsPrintsTheModelOrderLimitsAndGroups) {
  const CommandResult r = kin({"fk", "--urdf", robotPath("puma560_salisbury.yaml"), "--list-joints"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json answer = json::parse(r.out);
  ASSERT_EQ(answer["joints"].size(), 15u);
  EXPECT_EQ(answer["joints"][0]["name"], "joint1");
  EXPECT_EQ(answer["joints"][14]["name"], "thumb_joint3");
  EXPECT_NEAR(answer["joints"][0]["upper"].get<double>(), 160 * M_PI / 180, 1e-12);
  EXPECT_EQ(answer["groups"]["arm"].size(), 6u);
  EXPECT_EQ(answer["groups"]["hand"].size(), 9u);
}

TEST(HandarmKin, BatchAnswersEveryGoodRowAndReportsTheBadOne) {
  const std::string path = ::testing::TempDir() + "batch.csv";
  std::ofstream(path) << "# q1..q4\n0,0,0,0\n0,abc,0,0\n\n0.1,0.2,0.3,0.4\n0,0,0\n";
  const CommandResult r = kin({"fk", "--urdf", robotPath("planar4.urdf"), "--frame", "tip", "--batch", path});
  EXPECT_EQ(r.exit_code, 2);
  std::vector<json> lines;
  std::istringstream out(r.out);
  for (std::string line; std::getline(out, line);) lines.push_back(json::parse(line));
  ASSERT_EQ(lines.size(), 4u) << r.out;
  EXPECT_NEAR(lines[0]["position"][0].get<double>(), 1.2, 1e-12);
  EXPECT_EQ(lines[1]["row"], 3);
  EXPECT_EQ(lines[1]["error"], path + ":3: value 2 'abc' is not a number");
  EXPECT_TRUE(lines[2].contains("position"));
  EXPECT_EQ(lines[3]["error"], path + ":6: expected 4 values, got 3");
  // The location once, as the message gives it.
  EXPECT_EQ(r.err, "handarm-kin: " + path + ":3: value 2 'abc' is not a number\nhandarm-kin: " + path +
                       ":6: expected 4 values, got 3\n");
}

// A header row of column names is skipped; a value that is not a number in any other row is an error.
TEST(HandarmKin, BatchSkipsAHeaderRow) {
  const std::string path = ::testing::TempDir() + "with_header.csv";
  std::ofstream(path) << "# joints\nq1, q2, q3, q4\n0,0,0,0\nq1,q2,q3,q4\n";
  const CommandResult r = kin({"fk", "--urdf", robotPath("planar4.urdf"), "--frame", "tip", "--batch", path});
  EXPECT_EQ(r.exit_code, 2);
  std::vector<json> lines;
  std::istringstream out(r.out);
  for (std::string line; std::getline(out, line);) lines.push_back(json::parse(line));
  ASSERT_EQ(lines.size(), 2u) << r.out;
  EXPECT_NEAR(lines[0]["position"][0].get<double>(), 1.2, 1e-12);
  EXPECT_EQ(lines[1]["error"], path + ":4: value 1 'q1' is not a number");
  const std::string targets = ::testing::TempDir() + "targets_with_header.csv";
  std::ofstream(targets) << "x,y,z\n0.8,0.3,0\n";
  const CommandResult ik =
      kin({"ik", "--urdf", robotPath("planar4.urdf"), "--frame", "tip", "--position-only", "--batch", targets});
  EXPECT_EQ(ik.exit_code, 0) << ik.err;
  EXPECT_EQ(json::parse(ik.out)["status"], "converged");
}

// A device (/dev/zero never ends), a directory and a FIFO (its read would block) are refused before any
// read; a file without line ends at its first row, a NUL byte in a row as not a number.
TEST(HandarmKin, BatchRefusesWhatIsNotACsvFile) {
  const std::string urdf = robotPath("planar4.urdf");
  const std::string fifo = ::testing::TempDir() + "batch.fifo";
  std::remove(fifo.c_str());
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  for (const std::string& path : {std::string("/dev/zero"), ::testing::TempDir(), fifo}) {
    for (const char* command : {"fk", "ik"}) {
      const CommandResult r = kin({command, "--urdf", urdf, "--frame", "tip", "--batch", path});
      EXPECT_EQ(r.exit_code, 2) << path;
      EXPECT_EQ(r.err, "handarm-kin: " + path + ": not a regular file; --batch takes a CSV file\n");
      EXPECT_EQ(r.out, "");
    }
  }
  const std::string zeros = ::testing::TempDir() + "zeros.csv";
  std::ofstream(zeros) << std::string(100000, '\0');
  const CommandResult binary = kin({"ik", "--urdf", urdf, "--frame", "tip", "--batch", zeros});
  EXPECT_EQ(binary.exit_code, 2);
  EXPECT_EQ(binary.err, "handarm-kin: " + zeros + ":1: the row is longer than 65536 bytes, more than any batch row\n");
  EXPECT_EQ(binary.out, "");
  const std::string nul = ::testing::TempDir() + "nul.csv";
  std::ofstream(nul) << std::string("0,0,0\0,0\n", 9);
  const CommandResult with_nul = kin({"fk", "--urdf", urdf, "--frame", "tip", "--batch", nul});
  EXPECT_EQ(with_nul.exit_code, 2);
  EXPECT_EQ(with_nul.err, "handarm-kin: " + nul + ":1: value 3 '0?' is not a number\n");
}

TEST(HandarmKin, BadNumbersCountsAndNaNAreRejectedWithExit2) {
  const std::string urdf = robotPath("puma560.urdf");
  expectBadInput(kin({"fk", "--urdf", urdf, "--frame", "link6", "--q", "0,1x,0,0,0,0"}),
                 "--q: value 2 '1x' is not a number");
  expectBadInput(kin({"fk", "--urdf", urdf, "--frame", "link6", "--q", "0,0,0,0,0"}), "--q: expected 6 values, got 5");
  expectBadInput(kin({"jacobian", "--urdf", urdf, "--frame", "link6", "--q", "0,0,nan,0,0,0"}),
                 "--q: value 3 is nan, not a finite number");
  expectBadInput(kin({"fk", "--urdf", urdf, "--frame", "link6", "--q", "0,0,,0,0,0"}),
                 "--q: value 3 '' is not a number");
}

TEST(HandarmKin, UnknownFrameMissingFileAndMissingOptionsAreRejectedWithExit2) {
  const std::string urdf = robotPath("puma560.urdf");
  expectBadInput(kin({"fk", "--urdf", urdf, "--frame", "hand", "--q", "0,0,0,0,0,0"}), "unknown frame 'hand'");
  expectBadInput(kin({"fk", "--urdf", "/nonexistent.urdf", "--frame", "link6", "--q", "0,0,0,0,0,0"}),
                 "/nonexistent.urdf: cannot open URDF file (No such file or directory)");
  expectBadInput(kin({"fk", "--urdf", urdf, "--q", "0,0,0,0,0,0"}), "--frame is required");
  expectBadInput(kin({"fk", "--urdf", urdf, "--frame", "link6"}), "give either --q or --batch");
  expectBadInput(kin({"fk", "--frame", "link6"}), "--urdf is required");
  expectBadInput(kin({}), "A subcommand is required");
  expectBadInput(kin({"fk", "--urdf", urdf, "--frame", "link6", "--q", "0,0,0,0,0,0", "--bogus"}), "--bogus");
  expectBadInput(kin({"fk", "--urdf", urdf, "--frame", "link6", "--batch", "/nonexistent.csv"}),
                 "/nonexistent.csv: cannot open batch file");
}

// A 10,000-link chain overflowed the stack of the URDF walk (SIGSEGV); a FIFO blocked the read forever.
TEST(HandarmKin, AModelAboveTheSizeLimitOrAFifoIsRefusedWithExit2) {
  const std::string folder = temporaryDirectory("kin-huge");
  writeChainUrdf(folder + "/huge.urdf", 10'000);
  expectBadInput(kin({"fk", "--urdf", folder + "/huge.urdf", "--frame", "l1", "--q", "0"}),
                 folder + "/huge.urdf: 10000 links, more than a robot may have (256)");
  const std::string fifo = folder + "/robot.urdf";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  expectBadInput(kin({"fk", "--urdf", fifo, "--frame", "l1", "--q", "0"}),
                 fifo + ": cannot open URDF file: not a regular file (a FIFO)");
  std::filesystem::remove_all(folder);
}

Eigen::Isometry3d pumaFlange(const Eigen::VectorXd& q) {
  const model::Model model = model::Model::fromUrdfFile(robotPath("puma560.urdf"));
  model::Data data(model);
  model::forwardKinematics(model, data, q);
  return data.oMf[model.frameIndex("flange")];
}

// The flange pose of the Puma at q, as handarm-kin ik's --target text x,y,z,qw,qx,qy,qz.
std::string pumaPoseText(const Eigen::VectorXd& q) {
  const Eigen::Isometry3d pose = pumaFlange(q);
  const Eigen::Quaterniond r(pose.linear());
  std::ostringstream text;
  text.precision(17);
  text << pose.translation().x() << "," << pose.translation().y() << "," << pose.translation().z() << "," << r.w()
       << "," << r.x() << "," << r.y() << "," << r.z();
  return text.str();
}

TEST(HandarmKin, IkSolvesAPumaPoseWithinTheLimitsAndReportsTheSolve) {
  const Eigen::VectorXd goal = (Eigen::VectorXd(6) << 0.3, 0.6, -0.4, 0.5, 0.7, -0.2).finished();
  const CommandResult r = kin({"ik", "--urdf", robotPath("puma560.urdf"), "--frame", "flange", "--target",
                               pumaPoseText(goal), "--restarts", "20", "--tol", "1e-8"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const json answer = json::parse(r.out);
  EXPECT_EQ(answer["status"], "converged");
  EXPECT_LE(answer["position_error"].get<double>(), 1e-8);
  EXPECT_LE(answer["orientation_error"].get<double>(), 1e-8);
  EXPECT_GT(answer["iterations"].get<int>(), 0);
  EXPECT_GT(answer["time_us"].get<double>(), 0.0);
  const std::vector<double> q = answer["q"];
  const model::Model model = model::Model::fromUrdfFile(robotPath("puma560.urdf"));
  EXPECT_TRUE(model.withinLimits(Eigen::Map<const Eigen::VectorXd>(q.data(), 6)));
  const Eigen::Isometry3d reached = pumaFlange(Eigen::Map<const Eigen::VectorXd>(q.data(), 6));
  EXPECT_LT((reached.matrix() - pumaFlange(goal).matrix()).norm(), 1e-7);
}

// handarm-kin ik with no solver options: random Puma poses from the default seed q = 0 all converge (with
// the defaults before, one descent without restarts, about 4 in 10 ended "stuck").
TEST(HandarmKin, IkWithNoOptionsSolvesRandomPumaPosesFromZero) {
  const model::Model model = model::Model::fromUrdfFile(robotPath("puma560.urdf"));
  std::mt19937 rng(7);
  const std::string path = ::testing::TempDir() + "puma_poses.csv";
  {
    std::ofstream batch(path);
    for (int row = 0; row < 40; ++row) {
      Eigen::VectorXd q(6);
      for (int j = 0; j < 6; ++j)
        q[j] = std::uniform_real_distribution<double>(model.lowerLimits()[j], model.upperLimits()[j])(rng);
      batch << pumaPoseText(q) << "\n";
    }
  }
  const CommandResult r = kin({"ik", "--urdf", robotPath("puma560.urdf"), "--frame", "flange", "--batch", path});
  EXPECT_LE(r.exit_code, 1) << r.out << r.err;
  std::istringstream lines(r.out);
  int solved = 0;
  for (std::string line; std::getline(lines, line);) {
    // Converged, or the 20 ms wall-time budget ran out (a busy machine can preempt a solve that long).
    const json answer = json::parse(line);
    solved += answer["status"] == "converged" ||
              (answer["status"] == "iteration_limit" && answer["time_us"].get<double>() >= 20000);
  }
  EXPECT_EQ(solved, 40) << r.out;
}

// On a tree the solve runs on the frame's chain: the other branches keep the seed's values through every restart
// (on the whole tree a restart drew them at random: the second finger and the thumb moved for the first's goal).
TEST(HandarmKin, IkOnATreeMovesOnlyTheFramesChain) {
  const std::string urdf = robotPath("puma560_salisbury.urdf");
  const std::vector<double> seed = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3};
  std::string seed_text;
  for (const double value : seed) seed_text += (seed_text.empty() ? "" : ",") + std::to_string(value);
  const std::string trace = ::testing::TempDir() + "tree_trace.csv";
  const CommandResult r = kin({"ik", "--urdf", urdf, "--frame", "f1_tip", "--target", "0.5,0.3,0.4,0,1,0,0", "--seed",
                               seed_text, "--trace", trace});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const json answer = json::parse(r.out);
  EXPECT_GT(answer["restarts"].get<int>(), 0) << "the goal is meant to need restarts";
  const std::vector<double> q = answer["q"];
  ASSERT_EQ(q.size(), seed.size());
  for (size_t j = 9; j < seed.size(); ++j) EXPECT_EQ(q[j], seed[j]) << "joint " << j << " is off the chain";
  const model::Model model = model::Model::fromUrdfFile(urdf);
  model::Data data(model);
  model::forwardKinematics(model, data, Eigen::Map<const Eigen::VectorXd>(q.data(), 15));
  EXPECT_LT((data.oMf[model.frameIndex("f1_tip")].translation() - Eigen::Vector3d(0.5, 0.3, 0.4)).norm(), 1e-6);
  std::ifstream in(trace);
  std::string header, row;
  std::getline(in, header);
  EXPECT_EQ(std::count(header.begin(), header.end(), ','), 5 + 15) << "the trace holds every joint: " << header;
  ASSERT_TRUE(std::getline(in, row));
  EXPECT_EQ(std::count(row.begin(), row.end(), ','), 5 + 15) << row;
}

// --time-budget-us inf: no budget (one descent to the iteration cap, as the finger figures ask for).
TEST(HandarmKin, IkTimeBudgetInfIsNone) {
  const CommandResult r = kin({"ik", "--urdf", robotPath("planar4.urdf"), "--frame", "tip", "--position-only",
                               "--target", "0.8,0.3,0", "--time-budget-us", "inf", "--restarts", "0"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(json::parse(r.out)["status"], "converged");
}

TEST(HandarmKin, IkBatchSolvesEveryRowWithItsSeedAndReportsBadRows) {
  const std::string path = ::testing::TempDir() + "targets.csv";
  std::ofstream(path) << "0.8,0.3,0\n0.5,0.5,0,0.1,0.2,0.3,0.4\n0.5,0.5\n9,9,0\n";
  const CommandResult r = kin({"ik", "--urdf", robotPath("planar4.urdf"), "--frame", "tip", "--position-only",
                               "--batch", path, "--restarts", "10"});
  EXPECT_EQ(r.exit_code, 2);
  std::vector<json> lines;
  std::istringstream out(r.out);
  for (std::string line; std::getline(out, line);) lines.push_back(json::parse(line));
  ASSERT_EQ(lines.size(), 4u) << r.out;
  EXPECT_EQ(lines[0]["status"], "converged");
  EXPECT_EQ(lines[1]["status"], "converged");  // seeded from q = (0.1, 0.2, 0.3, 0.4)
  EXPECT_EQ(lines[2]["error"], path + ":3: expected 3 target values and optionally 4 seed values, got 2");
  EXPECT_EQ(lines[3]["status"], "unreachable");
}

TEST(HandarmKin, IkRejectsBadSolverTargetAndQuaternionWithExit2) {
  const std::string urdf = robotPath("puma560.urdf");
  expectBadInput(kin({"ik", "--urdf", urdf, "--frame", "flange", "--target", "0.5,0,1", "--solver", "newton"}),
                 "unknown solver 'newton' (solvers: jt, jt-fixed, jt-optimal, jt-matrix, pinv, dls, sdls, msdls, "
                 "jt-msdls, switched)");
  expectBadInput(kin({"ik", "--urdf", urdf, "--frame", "flange", "--target", "0.5,0,1,0"}),
                 "--target: expected x,y,z or x,y,z,qw,qx,qy,qz, got 4 values");
  expectBadInput(kin({"ik", "--urdf", urdf, "--frame", "flange", "--target", "0.5,0,1,2,0,0,0"}),
                 "--target: quaternion [w, x, y, z] has norm 2.000000, not 1");
  expectBadInput(kin({"ik", "--urdf", urdf, "--frame", "flange", "--target", "0.5,0,1", "--seed", "0,0"}),
                 "--seed: expected 6 values, got 2");
  expectBadInput(kin({"ik", "--urdf", urdf, "--frame", "flange"}), "give either --target or --batch");
  expectBadInput(kin({"ik", "--urdf", urdf, "--frame", "flange", "--target", "0.5,0,1", "--tol", "0"}),
                 "--tol is 0; it must be a positive number");
}

TEST(HandarmKin, IkOfAnUnreachableGoalSaysSoAndExits1) {
  const CommandResult r = kin({"ik", "--urdf", robotPath("puma560.urdf"), "--frame", "flange", "--target", "4,0,1"});
  EXPECT_EQ(r.exit_code, 1);
  const json answer = json::parse(r.out);
  EXPECT_EQ(answer["status"], "unreachable");
  EXPECT_EQ(answer["iterations"], 0);
}

namespace {

// The finger paper's planar descent of the Shadow index fingertip from q1 = -3 rad (Figs. 2-3), position
// only, limits ignored. Where iterations are counted, no time budget: the default 20 ms ends a long descent
// first in a sanitizer build or on a slow machine.
std::vector<std::string> fingerDescent(const std::string& solver, const std::string& target, const std::string& tol,
                                       const std::string& max_iterations) {
  return {"ik",
          "--urdf",
          robotPath("shadow_index.urdf"),
          "--frame",
          "fftip",
          "--position-only",
          "--target",
          target,
          "--seed",
          "-3,0,0,0",
          "--solver",
          solver,
          "--ignore-limits",
          "--tol",
          tol,
          "--max-iter",
          max_iterations,
          "--time-budget-us",
          "inf"};
}

}  // namespace

// The finger paper's Figs. 2-3 plot a solve per iteration: the trace starts at the seed's FK, has one row per
// iteration and ends at the reported error.
TEST(HandarmKin, IkTraceRecordsEveryIterationFromTheSeedToTheAnswer) {
  const std::string trace = ::testing::TempDir() + "trace.csv";
  std::vector<std::string> args = fingerDescent("switched", "0.0802491,0.0407441,0", "1e-4", "3000");
  args.insert(args.end(), {"--trace", trace});
  const CommandResult r = kin(args);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const json answer = json::parse(r.out);
  std::ifstream in(trace);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header,
            "iteration,x_m,y_m,z_m,position_error_m,orientation_error_rad,ffj_dh1_rad,ffj_dh2_rad,"
            "ffj_dh3_rad,ffj_dh4_rad");
  std::vector<std::vector<double>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<double> row;
    std::istringstream fields(line);
    for (std::string field; std::getline(fields, field, ',');) row.push_back(std::stod(field));
    ASSERT_EQ(row.size(), 10u) << line;
    rows.push_back(row);
  }
  ASSERT_EQ(static_cast<int>(rows.size()), answer["iterations"].get<int>() + 1);
  for (size_t i = 0; i < rows.size(); ++i) ASSERT_EQ(rows[i][0], static_cast<double>(i));
  EXPECT_NEAR(rows.front()[4], 0.1815291, 1e-6);  // the paper's initial distance to the goal
  EXPECT_EQ(std::vector<double>(rows.front().begin() + 6, rows.front().end()), (std::vector<double>{-3, 0, 0, 0}));
  EXPECT_NEAR(rows.back()[4], answer["position_error"].get<double>(), 1e-12);
  const std::vector<double> q = answer["q"];
  for (int j = 0; j < 4; ++j) EXPECT_NEAR(rows.back()[6 + j], q[j], 1e-12);
  expectBadInput(kin({"ik", "--urdf", robotPath("planar4.urdf"), "--frame", "tip", "--position-only", "--batch", trace,
                      "--trace", trace}),
                 "--trace traces one --target solve, not a --batch");
}

// Every number option must be finite and within its range; the message names the option and the value.
TEST(HandarmKin, IkRefusesNumberOptionsThatAreNotFiniteOrOutOfRange) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--time-budget-us", "nan"}, "--time-budget-us is nan; it must be a positive number"},
      {{"--time-budget-us", "-5"}, "--time-budget-us is -5; it must be a positive number"},
      {{"--time-budget-us", "-inf"}, "--time-budget-us is -inf; it must be a positive number"},
      {{"--tol", "nan"}, "--tol is nan; it must be a positive number"},
      {{"--angle-tol", "nan"}, "--angle-tol is nan; it must be a positive number"},
      {{"--angle-tol", "-1"}, "--angle-tol is -1; it must be a positive number"},
      {{"--max-step", "inf"}, "--max-step is inf; it must be a positive number"},
      {{"--switch-distance", "nan"}, "--switch-distance is nan; it must be a positive number"},
      {{"--stall-decrease", "nan"}, "--stall-decrease is nan; it must lie in (0, 1)"},
      {{"--max-iter", "0"}, "--max-iter is 0; it must be at least 1"},
      {{"--restarts", "-1"}, "--restarts is -1; it must be at least 0"},
      {{"--stall-iterations", "-2"}, "--stall-iterations is -2; it must be at least 0"},
  };
  for (const auto& [option, message] : cases) {
    std::vector<std::string> args = {
        "ik", "--urdf", robotPath("planar4.urdf"), "--frame", "tip", "--position-only", "--target", "0.8,0.3,0"};
    args.insert(args.end(), option.begin(), option.end());
    const CommandResult r = kin(args);
    EXPECT_EQ(r.exit_code, 2) << option[0] << " " << option[1];
    EXPECT_EQ(r.err, "handarm-kin: " + message + "\n");
    EXPECT_EQ(r.out, "");
  }
}

// --max-step is the finger paper's Δx_max: the finger follows its arc at most that far per iteration, so
// doubling it about halves the iterations; --switch-distance only moves where the switched method changes.
TEST(HandarmKin, IkMaxStepSetsTheIncrementAndSwitchDistanceIsChecked) {
  const auto iterations = [](const std::string& solver, const std::string& max_step,
                             const std::string& switch_distance) {
    std::vector<std::string> args = fingerDescent(solver, "0.0802491,0.0407441,0", "1e-4", "3000");
    args.insert(args.end(), {"--max-step", max_step});
    if (!switch_distance.empty()) args.insert(args.end(), {"--switch-distance", switch_distance});
    const CommandResult r = kin(args);
    EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
    return json::parse(r.out)["iterations"].get<int>();
  };
  for (const std::string solver : {"msdls", "switched", "sdls"}) {
    const int fine = iterations(solver, "0.001", ""), coarse = iterations(solver, "0.002", "");
    EXPECT_NEAR(coarse, fine / 2.0, 0.05 * fine) << solver;
  }
  EXPECT_NE(iterations("switched", "0.001", "0.05"), iterations("switched", "0.001", "0.0001"));
  const std::vector<std::string> base = {"ik",       "--urdf",   robotPath("shadow_index.urdf"),
                                         "--frame",  "fftip",    "--position-only",
                                         "--target", "0.05,0,0", "--solver",
                                         "switched"};
  std::vector<std::string> zero_step = base, zero_switch = base;
  zero_step.insert(zero_step.end(), {"--max-step", "0"});
  zero_switch.insert(zero_switch.end(), {"--switch-distance", "0"});
  expectBadInput(kin(zero_step), "--max-step is 0; it must be a positive number");
  expectBadInput(kin(zero_switch), "--switch-distance is 0; it must be a positive number");
}

// --max-joint-step is Δq_max of the finger paper's eq. 7: at π/4 (the default) the 1 mm Δx_max wins on the arc
// of Figs. 2-3 (381 iterations); at 0.01 rad eq. 7 limits the step (more iterations), and evaluated once
// (Algorithm 1 lines 1-5) it keeps the start's increment, the smallest of the arc (more still).
TEST(HandarmKin, IkMaxJointStepActivatesEquation7AndIncrementEvaluationChoosesItsReading) {
  const auto run = [](const std::vector<std::string>& extra) {
    std::vector<std::string> args = fingerDescent("msdls", "0.087131,-0.035274,0", "8e-5", "100000");
    args.insert(args.end(), {"--max-step", "0.001", "--restarts", "0"});
    args.insert(args.end(), extra.begin(), extra.end());
    return kin(args);
  };
  const auto iterations = [&](const std::vector<std::string>& extra) {
    const CommandResult r = run(extra);
    EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
    return json::parse(r.out)["iterations"].get<int>();
  };
  const int plain = iterations({}), eq7 = iterations({"--max-joint-step", "0.01"});
  EXPECT_EQ(plain, iterations({"--max-joint-step", "0.785398163397448"}));
  EXPECT_GT(eq7, plain + 200);
  EXPECT_GT(iterations({"--max-joint-step", "0.01", "--increment-evaluation", "once"}), eq7);
  expectBadInput(run({"--max-joint-step", "0"}), "--max-joint-step is 0; it must be a positive number");
  expectBadInput(run({"--increment-evaluation", "sometimes"}),
                 "--increment-evaluation is 'sometimes'; it must be every_iteration or once");
}

// Every `$ build/bin/handarm-kin ...` line of the README and docs/figures.md runs as written (from the source
// folder; a --trace file goes to a temporary folder) and answers what the line after it shows: the same
// status and iterations, the same q and position to the digits shown.
TEST(HandarmKin, TheDocumentedCommandsAnswerAsShown) {
  const std::filesystem::path source = std::filesystem::path(HANDARM_ROBOTS_DIR).parent_path().parent_path();
  const std::string traces = temporaryDirectory("documented");
  int commands = 0;
  for (const std::string document : {"README.md", "docs/figures.md"}) {
    std::istringstream text(readFile(source / document));
    std::vector<std::string> lines;
    for (std::string line; std::getline(text, line);) lines.push_back(line);
    for (size_t i = 0; i < lines.size(); ++i) {
      const std::string prompt = "$ build/bin/handarm-kin ";
      if (lines[i].rfind(prompt, 0) != 0) continue;
      ++commands;
      std::vector<std::string> argv = {kKin};
      std::istringstream words(lines[i].substr(prompt.size()));
      for (std::string word; words >> word;) {
        if (word.rfind("configs/", 0) == 0) word = (source / word).string();
        if (argv.back() == "--trace") word = traces + "/" + word;
        argv.push_back(word);
      }
      const CommandResult result = runCommand(argv);
      ASSERT_EQ(result.exit_code, 0) << document << ": " << lines[i] << '\n' << result.out << result.err;
      ASSERT_LT(i + 1, lines.size());
      const json shown = json::parse(lines[i + 1]), answer = json::parse(result.out);
      for (const char* key : {"status", "iterations", "frame"}) {
        if (shown.contains(key)) {
          EXPECT_EQ(answer[key], shown[key]) << document << ": " << lines[i];
        }
      }
      for (const char* key : {"q", "position"}) {
        if (!shown.contains(key)) continue;
        ASSERT_EQ(answer[key].size(), shown[key].size()) << lines[i];
        for (size_t j = 0; j < shown[key].size(); ++j) {
          EXPECT_NEAR(answer[key][j].get<double>(), shown[key][j].get<double>(), 1e-5) << key << " in " << lines[i];
        }
      }
    }
  }
  EXPECT_EQ(commands, 6);
}

TEST(HandarmKin, HelpDocumentsEveryOption) {
  const CommandResult r = kin({"fk", "--help"});
  EXPECT_EQ(r.exit_code, 0);
  for (const char* option : {"--urdf", "--frame", "--q", "--point", "--batch", "--list-joints", "--list-frames"}) {
    EXPECT_NE(r.out.find(option), std::string::npos) << option;
  }
  const CommandResult ik = kin({"ik", "--help"});
  EXPECT_EQ(ik.exit_code, 0);
  for (const char* option : {"--target", "--solver", "--seed", "--tol", "--angle-tol", "--max-iter", "--restarts",
                             "--time-budget-us", "--stall-iterations", "--stall-decrease", "--position-only",
                             "--ignore-limits", "--batch", "--max-step", "--switch-distance"}) {
    EXPECT_NE(ik.out.find(option), std::string::npos) << option;
  }
}

}  // namespace
}  // namespace handarm::test
