// handarm-whole-hand: the memo's whole-hand cases (§4.6, no figure in the memo) on the Puma + Salisbury
// hand holding an object with three fingertips, x = [object pose; d12, d23, d31] (eq. 23), integrated
// kinematically at T = 5 ms (lib/handarm/ik/kinematic_loop.hpp), one CSV per case:
//   whole_hand_case1.csv       the object moved by the hand only (P_H of §4.6.1: α1 = 1 throughout)
//   whole_hand_case2.csv       the same motion by the arm only (P_P of §4.6.2: α2 = α3 = 1)
//   whole_hand_case3.csv       the grasp triangle deformed with P_P: "nothing can be done for ḋ" (§4.6.3)
//   whole_hand_case3_hand.csv  the same deformation with P_H, which the memo says works
// Columns: t, the object's displacement from its start (desired od_*, actual o_*), the desired rotation
// from the start, the orientation error (rotation vector norms), the fingertip distances
// (desired, actual) and every joint. The task's weights mix m and rad (K_E = I), as the memo's.
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "common/command_line.hpp"
#include "handarm/config/robot_config.hpp"
#include "handarm/ik/kinematic_loop.hpp"
#include "handarm/ik/whole_hand_task.hpp"
#include "handarm/io/csv.hpp"
#include "handarm/model/kinematics.hpp"

namespace handarm::apps {
namespace {

constexpr int kExitBadInput = 2;
constexpr double kMotionTime = 1.0;  // s, the quintic move of the object or of d
constexpr double kRunTime = 5.0;     // s, then held

struct Case {
  std::string file;
  ik::Behaviour behaviour;
  Eigen::Isometry3d goal_offset;   // applied to the object's start pose (base frame translation, rotation)
  Eigen::Vector3d distance_offset;  // added to the start distances (m)
};

// One case from the grasp posture q0 to the goal, written as one row per period.
void runCase(const model::Model& model, const ik::WholeHandTask& task, const Eigen::VectorXd& q0, const Case& c,
             const std::string& out_dir) {
  model::Data data(model);
  model::forwardKinematics(model, data, q0);
  const Eigen::Isometry3d start = task.objectPose(data);
  Eigen::Isometry3d end = start;
  end.translation() += c.goal_offset.translation();
  end.linear() = c.goal_offset.linear() * start.linear();
  const Eigen::Vector3d start_d = task.distances(data), end_d = start_d + c.distance_offset;
  // QuinticTrajectory holds d fixed: a new d is a step goal, the object held where it is.
  const ik::QuinticTrajectory trajectory(start, end, kMotionTime, task.dimension(),
                                         c.distance_offset.isZero() ? start_d : end_d);

  ik::HandArmControllerOptions options;
  options.schedule.behaviour = c.behaviour;
  ik::HandArmController controller(model, task, ik::JointPartition(model, "arm", "hand"), options);
  ik::KinematicLoopOptions loop;
  loop.duration = kRunTime;
  const ik::KinematicRun run = ik::runKinematicLoop(controller, trajectory, q0, loop);

  io::FileLineSink file(out_dir + "/" + c.file);
  io::CsvLine line;
  for (const char* name : {"t_s", "od_x_m", "od_y_m", "od_z_m", "o_x_m", "o_y_m", "o_z_m", "rotation_d_rad",
                           "orientation_error_rad", "dd_12_m", "dd_23_m", "dd_31_m", "d_12_m", "d_23_m", "d_31_m", "alpha1",
                           "alpha2", "alpha3"}) {
    line.addText(name);
  }
  for (int j = 0; j < model.nq(); ++j) line.addText("q_" + model.jointName(j) + "_rad");
  file.writeLine(line.finish());
  ik::Target goal;
  for (const ik::KinematicSample& sample : run.samples) {
    trajectory.sample(sample.time, goal);
    model::forwardKinematics(model, data, sample.q);
    const Eigen::Isometry3d pose = task.objectPose(data);
    const Eigen::Vector3d d = task.distances(data);
    line.clear();
    line.addNumber(sample.time);
    for (int a = 0; a < 3; ++a) line.addNumber(goal.pose.translation()[a] - start.translation()[a]);
    for (int a = 0; a < 3; ++a) line.addNumber(pose.translation()[a] - start.translation()[a]);
    line.addNumber(ik::rotationVector(goal.pose.linear() * start.linear().transpose()).norm());
    line.addNumber(ik::rotationVector(goal.pose.linear() * pose.linear().transpose()).norm());
    for (int a = 0; a < 3; ++a) line.addNumber(goal.distances[a]);
    for (int a = 0; a < 3; ++a) line.addNumber(d[a]);
    line.addNumber(sample.gains.alpha1);
    line.addNumber(sample.gains.alpha2);
    line.addNumber(sample.gains.alpha3);
    for (int j = 0; j < model.nq(); ++j) line.addNumber(sample.q[j]);
    file.writeLine(line.finish());
  }
}

int run(int argc, char** argv) {
  CLI::App app{"handarm-whole-hand: the memo's whole-hand cases (§4.6) as CSV files"};
  std::string robot_path, out_dir = "out/figures";
  app.add_option("--robot", robot_path, "Puma + Salisbury hand (configs/robots/puma560_salisbury.yaml)")->required();
  app.add_option("--out", out_dir, "Directory for whole_hand_case*.csv")->capture_default_str();
  if (const std::optional<int> code = parseCommandLine(app, argc, argv, "handarm-whole-hand")) return *code;
  try {
    const model::Model model = config::loadRobotOrUrdf(robot_path);
    const ik::WholeHandTask task(model, "arm", "palm",
                                 {ik::GraspFinger{"finger1", "f1_tip"}, ik::GraspFinger{"finger2", "f2_tip"},
                                  ik::GraspFinger{"thumb", "thumb_tip"}});
    // A grasp-like posture (tests/test_whole_hand.cpp): the wrist in front of the Puma, the three
    // fingers curled towards each other.
    Eigen::VectorXd q0(15);
    q0 << 0.1, 0.6, -2.4, 0.1, 0.6, 0.2, 0.2, 0.4, 0.8, -0.2, 0.4, 0.8, 0.0, 0.5, 0.9;
    // The object: 5 mm along (1, -1, 1)/√3 and 0.02 rad about (1, 1, 0)/√2; d: +3 mm, -2 mm, 0.
    Eigen::Isometry3d move = Eigen::Isometry3d::Identity();
    move.translation() = Eigen::Vector3d(1, -1, 1).normalized() * 0.005;
    move.linear() = Eigen::AngleAxisd(0.02, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
    const Eigen::Vector3d deform(0.003, -0.002, 0.0);
    std::filesystem::create_directories(out_dir);
    for (const Case& c : {Case{"whole_hand_case1.csv", ik::Behaviour::kHandOnly, move, Eigen::Vector3d::Zero()},
                          Case{"whole_hand_case2.csv", ik::Behaviour::kArmOnly, move, Eigen::Vector3d::Zero()},
                          Case{"whole_hand_case3.csv", ik::Behaviour::kArmOnly, Eigen::Isometry3d::Identity(), deform},
                          Case{"whole_hand_case3_hand.csv", ik::Behaviour::kHandOnly, Eigen::Isometry3d::Identity(),
                               deform}}) {
      runCase(model, task, q0, c, out_dir);
    }
  } catch (const std::exception& e) {
    std::cerr << "handarm-whole-hand: " << e.what() << '\n';
    return kExitBadInput;
  }
  return 0;
}

}  // namespace
}  // namespace handarm::apps

int main(int argc, char** argv) { return handarm::apps::run(argc, argv); }
