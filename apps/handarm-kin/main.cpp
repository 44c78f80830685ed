// handarm-kin: the kinematics calculator. One JSON object per answer on stdout (describe: text, or JSON
// with --json); exit 0 on success, 2 on bad input with the reason on stderr.
#include <sys/stat.h>

#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <optional>
#include <sstream>
#include <vector>

#include <CLI/CLI.hpp>

#include "describe.hpp"
#include "handarm/config/robot_config.hpp"
#include "handarm/launch/exit_codes.hpp"
#include "handarm/model/kinematics.hpp"
#include "handarm/runtime/command_line.hpp"
#include "ik_command.hpp"
#include "json_writer.hpp"
#include "number_list.hpp"

namespace handarm::apps {
namespace {

using model::Model;

std::string listJoints(const Model& model) {
  JsonWriter json;
  json.beginObject().key("model").value(model.name()).key("nq").value(model.nq()).key("joints").beginArray();
  for (int i = 0; i < model.nq(); ++i) {
    const model::JointLimits& limits = model.limits(i);
    json.beginObject()
        .key("index")
        .value(i)
        .key("name")
        .value(model.jointName(i))
        .key("type")
        .value(model::jointTypeName(model.jointType(i)))
        .key("child_frame")
        .value(model.frame(model.jointFrame(i)).name)
        .key("lower")
        .value(limits.lower)
        .key("upper")
        .value(limits.upper)
        .key("velocity")
        .value(limits.velocity)
        .key("effort")
        .value(limits.effort)
        .endObject();
  }
  json.endArray().key("groups").beginObject();
  for (const auto& [name, indices] : model.groups()) {
    json.key(name).beginArray();
    for (const int i : indices) json.value(model.jointName(i));
    json.endArray();
  }
  json.endObject().endObject();
  return json.str();
}

std::string listFrames(const Model& model) {
  JsonWriter json;
  json.beginObject().key("model").value(model.name()).key("frames").beginArray();
  for (int f = 0; f < model.nframes(); ++f) {
    const model::Frame& frame = model.frame(f);
    json.beginObject()
        .key("name")
        .value(frame.name)
        .key("parent")
        .value(frame.parent < 0 ? std::string() : model.frame(frame.parent).name)
        .key("joint")
        .value(frame.joint_name)
        .endObject();
  }
  json.endArray().endObject();
  return json.str();
}

// The options every query shares, and the workspace built once for all of a batch's rows.
struct Query {
  std::string robot_path;
  std::vector<std::string> package_paths;
  std::string frame;
  std::string q_text;
  std::string point_text;
  std::string batch_path;
  bool list_joints = false;
  bool list_frames = false;
};

class KinematicsCalculator {
 public:
  KinematicsCalculator(const Model& model, const Query& query)
      : model_(model),
        data_(model),
        frame_(model.frameIndex(query.frame)),
        point_(Eigen::Vector3d::Zero()),
        jacobian_(6, model.nq()) {
    if (!query.point_text.empty()) point_ = parseNumbers(query.point_text, "--point", 3);
  }

  std::string fk(const Eigen::VectorXd& q) {
    model::forwardKinematics(model_, data_, q);
    const Eigen::Isometry3d pose = data_.oMf[frame_] * Eigen::Translation3d(point_);
    const Eigen::Quaterniond quaternion(pose.linear());
    JsonWriter json;
    json.beginObject().key("frame").value(model_.frame(frame_).name);
    json.key("position").vector(pose.translation());
    json.key("rotation").matrix(pose.linear());
    json.key("quaternion").vector(Eigen::Vector4d(quaternion.w(), quaternion.x(), quaternion.y(), quaternion.z()));
    return json.endObject().str();
  }

  std::string jacobian(const Eigen::VectorXd& q) {
    model::forwardKinematics(model_, data_, q);
    model::frameJacobian(model_, data_, frame_, point_, jacobian_);
    JsonWriter json;
    json.beginObject().key("frame").value(model_.frame(frame_).name).key("jacobian").matrix(jacobian_);
    return json.endObject().str();
  }

 private:
  const Model& model_;
  model::Data data_;
  int frame_;
  Eigen::Vector3d point_;
  model::Matrix6Xd jacobian_;
};

std::string errorLine(int row, const std::string& message) {
  JsonWriter json;
  json.beginObject().key("row").value(row).key("error").value(message).endObject();
  return json.str();
}

// Far above any row (a pose and the seed of a robot with hundreds of joints), far below what would
// exhaust memory: a file without line ends (a binary file) is refused at its first row.
constexpr std::streamsize kMaxRowBytes = 64 * 1024;

// One query per CSV row (blank lines, '#' comments and a header row of column names skipped). A bad
// row prints an error line in its place and the others still run. Returns the worst exit code of the rows.
int runBatch(const std::string& path,
             const std::function<int(const std::string& row, const std::string& where)>& answer) {
  struct stat info {};
  if (stat(path.c_str(), &info) != 0) throw std::invalid_argument(path + ": cannot open batch file");
  // A FIFO would block the read, a device (/dev/zero) never end, a directory read as empty.
  if (!S_ISREG(info.st_mode)) throw std::invalid_argument(path + ": not a regular file; --batch takes a CSV file");
  std::ifstream file(path, std::ios::binary);
  if (!file) throw std::invalid_argument(path + ": cannot open batch file");
  int status = 0;
  bool first_row = true;
  std::vector<char> buffer(kMaxRowBytes + 1);
  for (int row = 1;; ++row) {
    file.getline(buffer.data(), kMaxRowBytes + 1);
    const std::string where = path + ":" + std::to_string(row);
    if (file.bad()) throw std::invalid_argument(where + ": cannot read batch file");
    if (file.fail() && !file.eof()) {
      throw std::invalid_argument(where + ": the row is longer than " + std::to_string(kMaxRowBytes) +
                                  " bytes, more than any batch row");
    }
    if (file.fail()) break;  // the end, with nothing left to read
    const std::string line(buffer.data(), static_cast<size_t>(file.gcount()) - (file.eof() ? 0 : 1));
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    const bool header = first_row && isHeaderRow(line);
    first_row = false;
    if (header) continue;
    try {
      status = std::max(status, answer(line, where));
    } catch (const std::exception& e) {  // e.what() names the row
      std::cout << errorLine(row, e.what()) << '\n';
      std::cerr << "handarm-kin: " << e.what() << '\n';
      status = kExitBadInput;
    }
  }
  std::cout.flush();
  return status;
}

void addQueryOptions(CLI::App& command, Query& query, bool joint_input) {
  command.add_option("--urdf", query.robot_path, "Robot: a URDF file, or a robot description .yaml with groups")
      ->required();
  command.add_option("--package-path", query.package_paths,
                     "A folder where package:// URIs are found (a package, or one holding packages; repeatable, "
                     "before ROS_PACKAGE_PATH)");
  command.add_option("--frame", query.frame, "Frame (URDF link) to query; --list-frames shows them");
  if (joint_input) {
    command.add_option("--q", query.q_text, "Joint values q1,q2,... (rad, m) in the order --list-joints prints");
  }
  command.add_option("--point", query.point_text, "A point x,y,z fixed in the frame (m; default: its origin)");
  command.add_option("--batch", query.batch_path,
                     joint_input
                         ? "CSV file with one q per row: one JSON line per row"
                         : "CSV file with one target per row (x,y,z[,qw,qx,qy,qz][,seed q...]): one JSON line per row");
  command.add_flag("--list-joints", query.list_joints, "Print the moving joints, their limits and the groups");
  command.add_flag("--list-frames", query.list_frames, "Print every frame with its parent and joint");
}

// Prints the lists when asked and returns true; otherwise checks that a frame was given.
bool listed(const Query& query, const Model& model) {
  if (query.list_joints || query.list_frames) {
    if (query.list_joints) std::cout << listJoints(model) << '\n';
    if (query.list_frames) std::cout << listFrames(model) << '\n';
    return true;
  }
  if (query.frame.empty()) throw std::invalid_argument("--frame is required (see --list-frames)");
  return false;
}

int runIk(const Query& query, const IkQuery& ik_query) {
  const Model model = config::loadRobotOrUrdf(query.robot_path, query.package_paths);
  if (listed(query, model)) return 0;
  if (ik_query.target_text.empty() == query.batch_path.empty()) {
    throw std::invalid_argument("give either --target or --batch");
  }
  if (!ik_query.trace_path.empty() && !query.batch_path.empty()) {
    throw std::invalid_argument("--trace traces one --target solve, not a --batch");
  }
  const Eigen::Vector3d point = query.point_text.empty()
                                    ? Eigen::Vector3d::Zero()
                                    : Eigen::Vector3d(parseNumbers(query.point_text, "--point", 3));
  IkCalculator calculator(model, query.frame, point, ik_query);
  if (!query.batch_path.empty()) {
    return runBatch(query.batch_path,
                    [&](const std::string& row, const std::string& where) { return calculator.solveRow(row, where); });
  }
  return calculator.solveQuery(ik_query);
}

int runQuery(const Query& query,
             const std::function<std::string(KinematicsCalculator&, const Eigen::VectorXd&)>& command) {
  const Model model = config::loadRobotOrUrdf(query.robot_path, query.package_paths);
  if (listed(query, model)) return 0;
  if (query.q_text.empty() == query.batch_path.empty()) throw std::invalid_argument("give either --q or --batch");
  KinematicsCalculator calculator(model, query);
  const auto answer = [&](const std::string& text, const std::string& where) {
    std::cout << command(calculator, parseNumbers(text, where, model.nq())) << '\n';
    return 0;
  };
  if (!query.batch_path.empty()) return runBatch(query.batch_path, answer);
  answer(query.q_text, "--q");
  return 0;
}

int run(int argc, char** argv) {
  CLI::App app{"handarm-kin: forward kinematics, Jacobians and inverse kinematics of any URDF robot, as JSON"};
  app.require_subcommand(1);
  Query query;
  CLI::App* fk = app.add_subcommand("fk", "Pose of a frame: position, rotation matrix, quaternion [w, x, y, z]");
  CLI::App* jacobian = app.add_subcommand("jacobian", "6 x N geometric Jacobian of a frame, linear rows first");
  CLI::App* ik =
      app.add_subcommand("ik", "Joint values that put a frame at a position or pose (exit 1 if not converged)");
  addQueryOptions(*fk, query, true);
  addQueryOptions(*jacobian, query, true);
  addQueryOptions(*ik, query, false);
  IkQuery ik_query;
  std::string solvers;
  for (const std::string& name : ik::solverNames()) solvers += (solvers.empty() ? "" : ", ") + name;
  ik->add_option("--target", ik_query.target_text, "Goal x,y,z (m) or x,y,z,qw,qx,qy,qz (position, unit quaternion)");
  ik->add_option("--solver", ik_query.solver, "Solver: " + solvers)->capture_default_str();
  ik->add_option("--seed", ik_query.seed_text, "Start q1,q2,... (default: zeros, clamped into the limits)");
  ik->add_option("--tol", ik_query.tolerance, "Position tolerance (m)")->capture_default_str();
  ik->add_option("--angle-tol", ik_query.angle_tolerance, "Orientation tolerance (rad; default: --tol)");
  ik->add_option("--max-iter", ik_query.max_iterations, "Iterations per attempt (default: dls 20, the others 1000)");
  ik->add_option("--restarts", ik_query.restarts,
                 "Random restarts within the joint limits (default: as many as the time budget allows)");
  ik->add_option("--time-budget-us", ik_query.time_budget_us, "Wall-time budget for all attempts (us; inf: none)")
      ->default_str(std::to_string(static_cast<int>(ik::SolveOptions{}.time_budget_us)));
  ik->add_option("--stall-iterations", ik_query.stall_iterations,
                 "Restart when V fell by less than --stall-decrease in this many steps in a row (0: never; default: "
                 "dls 2, the others 0)");
  ik->add_option("--stall-decrease", ik_query.stall_decrease, "Fraction of V a step must remove to count as progress")
      ->capture_default_str();
  ik->add_flag("--position-only", ik_query.position_only, "Solve for the frame's position alone");
  ik->add_option("--trace", ik_query.trace_path,
                 "Write every iteration (position, errors, q) of the solve to this CSV");
  ik->add_option("--max-step", ik_query.max_step,
                 "Largest task-error step (m; the finger paper's Dx_max): jt*, sdls, msdls, jt-msdls, switched");
  ik->add_option("--max-joint-step", ik_query.max_joint_step,
                 "Largest joint step (rad; the finger paper's Dq_max of eq. 7): msdls, jt-msdls, switched")
      ->default_str("0.785398 (pi/4)");
  ik->add_option("--increment-evaluation", ik_query.increment_evaluation,
                 "When msdls, jt-msdls, switched evaluate eq. 7: every_iteration, or once per descent (Algorithm 1 "
                 "lines 1-5)")
      ->default_str("every_iteration");
  ik->add_option("--switch-distance", ik_query.switch_distance,
                 "switched: JT-MSDLS instead of JT within this distance of the goal (m)");
  ik->add_option("--gain-directions", ik_query.gain_directions,
                 "jt-matrix: eq. 11's optimal step over this many conjugate directions (memo section 7's gain "
                 "matrix)")
      ->default_str("3");
  ik->add_flag("--ignore-limits", ik_query.ignore_limits,
               "Let the solve leave the joint limits (as the finger paper does)");
  DescribeQuery describe_query;
  CLI::App* describe = addDescribeCommand(app, describe_query);
  if (const std::optional<int> code = runtime::parseCommandLine(app, argc, argv, "handarm-kin")) return *code;
  try {
    if (describe->parsed()) return runDescribe(describe_query);
    if (ik->parsed()) return runIk(query, ik_query);
    if (fk->parsed()) return runQuery(query, [](KinematicsCalculator& c, const Eigen::VectorXd& q) { return c.fk(q); });
    return runQuery(query, [](KinematicsCalculator& c, const Eigen::VectorXd& q) { return c.jacobian(q); });
  } catch (const std::exception& e) {
    std::cerr << "handarm-kin: " << e.what() << '\n';
    return kExitBadInput;
  }
}

}  // namespace
}  // namespace handarm::apps

int main(int argc, char** argv) { return handarm::apps::run(argc, argv); }
