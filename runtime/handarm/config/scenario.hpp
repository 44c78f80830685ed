// A run's YAML file -> a validated Scenario: the robot, the task and its trajectory, the force profile,
// the controller (the memo's hand-arm scheme or any solver), the ODE plant and the runtime. Every key is
// known, every value in range, every frame and group exists in the robot; errors name
// "FILE:LINE:COL: key.path: what". configs/*.yaml are the examples; docs/config.md documents the format.
#pragma once

#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "handarm/config/robot_config.hpp"
#include "handarm/config/yaml_reader.hpp"
#include "handarm/ik/force_loop.hpp"
#include "handarm/ik/hand_arm_controller.hpp"
#include "handarm/ik/solver_factory.hpp"
#include "handarm/ik/task_stack.hpp"
#include "handarm/ik/whole_hand_task.hpp"
#include "handarm/sim/plant.hpp"

namespace handarm::config {

enum class TaskKind { kPosition, kPose, kWholeHand };
enum class ControlScheme {
  kHandArm,  // the memo's modified Jacobian transpose (Fig. 3) with the gain schedule
  kSolver,   // any solver of the library, one step per tick
};
enum class ClockMode { kLockstep, kRealTime };

// The task: a point `point` of frame `frame` (position, pose), or the memo's whole hand (§4.6): the
// object held by three fingertips of the hand on frame `hand_frame` (moved by controller.arm_group),
// x = [object pose; d12, d23, d31] (eq. 23). Its object is the grasp triangle's frame
// (ik::WholeHandTask): the memo's rigid grasp without slip, with no body of its own in the plant.
struct TaskConfig {
  TaskKind kind = TaskKind::kPosition;
  std::string frame;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  std::string hand_frame;
  std::array<ik::GraspFinger, 3> fingers;
  Eigen::VectorXd weights;  // K_E; empty: ones

  int dimension() const { return kind == TaskKind::kWholeHand ? 9 : kind == TaskKind::kPose ? 6 : 3; }
};

// x_d(t): held at the start pose until `start_time`, then a straight line (with the quintic time law)
// by `displacement` (and a rotation `rotation`, axis · angle, base frame; and for the whole hand the
// fingertip distances changed by `distance_change`) over `duration`, then held. A duration of 0 is a
// step to the moved goal at `start_time` (the finger paper's goals).
struct TrajectoryConfig {
  double start_time = 0.0;                                    // s
  double duration = 0.0;                                      // s; 0: a step (no move given: hold the start)
  Eigen::Vector3d displacement = Eigen::Vector3d::Zero();     // m
  Eigen::Vector3d rotation = Eigen::Vector3d::Zero();         // rad
  Eigen::Vector3d distance_change = Eigen::Vector3d::Zero();  // m, added to d12, d23, d31
};

// F_d(t) and the force loop of Fig. 4, measured by the plant's sensor on `sensor`.
struct ForceConfig {
  bool enabled = false;
  std::string sensor;                                 // a link with a force sensor
  Eigen::Vector3d desired = Eigen::Vector3d::Zero();  // N, force on the robot (docs/models.md §4 sign)
  double start_time = 0.0;
  double ramp_time = 0.0;  // F_d rises linearly from 0 over this time
  ik::ForceLoopOptions loop;
};

// A task below the scenario's own, in a stack of strict priorities (ours, beyond the memo: ik/task_stack.hpp,
// docs/beyond.md). Its goal is where it is at the first tick (a posture's: `posture` if given).
struct StackTaskConfig {
  enum class Kind { kPosition, kOrientation, kPose, kPosture };
  Kind kind = Kind::kOrientation;
  std::string frame;                                // the frame kinds'
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // position and pose: a point fixed in the frame
  std::vector<std::string> joints;                  // posture: its joints (a group's, or listed)
  std::string group;                                // posture: the group they came from ("" if listed)
  Eigen::VectorXd posture;                          // posture: their goal (empty: where they start)
  int priority = 2;                                 // 2, 3, ...: the scenario's task is 1
  double weight = 1.0;                              // within its priority
  double gain = 10.0;                               // 1/s
};
const char* stackTaskKindName(StackTaskConfig::Kind kind);

struct ControllerConfig {
  ControlScheme scheme = ControlScheme::kHandArm;
  double period = 0.005;  // s, the control period T (a multiple of the plant's dt)
  std::string arm_group = "arm";
  std::string hand_group = "finger";
  ik::HandArmControllerOptions hand_arm;
  std::string solver = "dls";
  ik::SolverSettings solver_settings;
  std::vector<StackTaskConfig> stack;  // below the task (empty: the memo's one task)
  ik::TaskStackOptions stack_options;  // its levels' damping
};

struct RunConfig {
  ClockMode clock = ClockMode::kLockstep;
  double duration = 1.0;           // s of simulated time
  std::string output;              // the output folder (relative to the working directory)
  std::string lcm_url;             // empty: udpm://239.255.76.67:<a free port>?ttl=0
  bool lcmlog = false;             // also write an .lcmlog of every message
  double reply_timeout = 0.5;      // s (wall): a lockstep reply not in by then is re-requested
  double heartbeat_timeout = 2.0;  // s (wall): a process silent that long has stalled
  int priority = 0;  // SCHED_FIFO priority (1-99) of the plant, the IK and the supervisor; 0: the normal scheduler
  // CPU affinity per process ("plant", "ik", "supervisor", "logger"): the CPUs it may run on; absent: any.
  std::map<std::string, std::vector<int>> cpus;
  double max_missed_share = 0.05;  // real time: above this share of steps without an on-time command the run fails
  // A simulated lossy network (robustness experiments): each process drops this share of the lockstep
  // loop's messages it receives (state, force, command, set-point), which the loop asks for again.
  double receive_loss = 0.0;
  // Every message signed with the run's key and every unsigned or replayed one refused (transport::Bus);
  // false (for tools that cannot sign) only with handarm-run --allow-unauthenticated.
  bool authenticate = true;

  std::chrono::milliseconds replyTimeout() const { return wholeMilliseconds(reply_timeout); }
  std::chrono::milliseconds heartbeatTimeout() const { return wholeMilliseconds(heartbeat_timeout); }
  // Four heartbeats per timeout: a late one or two is no stall.
  std::chrono::milliseconds heartbeatPeriod() const { return heartbeatTimeout() / 4; }

 private:
  static std::chrono::milliseconds wholeMilliseconds(double seconds) {
    return std::chrono::milliseconds(std::llround(seconds * 1000));
  }
};

// A node's view of the run's clock: one tick per control period, in lockstep or real time.
struct RunClock {
  double period = 0.0;  // s
  bool real_time = false;
};

struct Scenario {
  std::string source;  // the YAML file
  std::string name;
  std::string robot;                          // the robot description (.yaml) or URDF, resolved
  std::shared_ptr<const model::Model> model;  // the robot, loaded once and checked against the rest
  TaskConfig task;
  TrajectoryConfig trajectory;
  ForceConfig force;
  ControllerConfig controller;
  // One tick is one control period: plant.dt is the period and plant.substeps the ODE steps in it.
  // plant.initial_q is the robot's start.
  sim::PlantConfig plant;
  RunConfig run;

  long long ticks() const;  // run.duration / controller.period
  RunClock clock() const { return {controller.period, run.clock == ClockMode::kRealTime}; }
};

// Loads and validates everything, including against the robot model (frames, groups, sizes), which it keeps.
// `directory`: where the file's relative paths (the robot) start; "" for the file's own folder (a copy
// of a config elsewhere gives the original's). `overrides` (--set) go into the file's tree first.
Scenario loadScenario(const std::string& path, const std::string& directory = "",
                      const std::vector<Override>& overrides = {});

}  // namespace handarm::config
