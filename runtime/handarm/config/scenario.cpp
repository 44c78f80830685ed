#include "handarm/config/scenario.hpp"

#include <sched.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "handarm/config/yaml_reader.hpp"
#include "handarm/io/files.hpp"
#include "handarm/io/quoting.hpp"
#include "handarm/transport/run_url.hpp"
#include "handarm/transport/transport_error.hpp"

namespace handarm::config {
namespace {

// The ranges of the physical quantities (docs/config.md, "Ranges"): far beyond any hand-arm task, and far
// below what overflows the solvers or ODE (which aborts on values near 1e300).
constexpr double kMaxLength = 1e3;        // m: points, moves, positions, offsets; also rad (joint values)
constexpr double kMaxAcceleration = 1e3;  // m/s^2, each component of gravity
constexpr double kMaxForce = 1e4;         // N, each component of the desired force
constexpr double kMaxContactGain = 1e9;   // N/m, N s/m: contact stiffness and damping
constexpr double kMaxGain = 1e6;          // lambda and the other controller gains
// The most ticks a run may have (run.duration / controller.period): 2.8 h at 1 kHz. More fill the disk
// with tables and the launcher's memory with a latency per tick.
constexpr long long kMaxTicks = 10'000'000;
// The digits of the largest process id (Linux's pid_max is at most 2^22): a default run id is <name>-<pid>.
constexpr size_t kMaxPidDigits = 7;

std::string describe(double value) {
  std::ostringstream text;
  text << value;
  return text.str();
}

constexpr double kPlantStepsPerHeartbeatSecond = 5000;

std::string nameList(const std::vector<std::string>& names) {
  std::string list;
  for (const std::string& name : names) list += (list.empty() ? "" : ", ") + name;
  return list;
}

// A frame the robot lacks, and the frames it has (sorted, as handarm-kin lists them).
std::string unknownFrame(const model::Model& model, const std::string& robot, const std::string& frame) {
  std::vector<std::string> frames;
  for (int f = 0; f < model.nframes(); ++f) frames.push_back(model.frame(f).name);
  std::sort(frames.begin(), frames.end());
  return "unknown frame " + io::quoted(frame) + " in " + robot + " (frames: " + nameList(frames) + ")";
}

// A joint group the robot lacks, and the groups it has.
std::string unknownGroup(const model::Model& model, const std::string& robot, const std::string& group) {
  std::vector<std::string> groups;
  for (const auto& named : model.groups()) groups.push_back(named.first);
  return "unknown joint group " + io::quoted(group) + " in " + robot +
         (groups.empty() ? " (it has no groups: a robot description .yaml defines them)"
                         : " (groups: " + nameList(groups) + ")");
}

bool hasJoint(const model::Model& model, const std::string& joint) {
  for (int j = 0; j < model.nq(); ++j) {
    if (model.jointName(j) == joint) return true;
  }
  return false;
}

// A moving joint the robot lacks, and those it has (in q's order).
std::string unknownJoint(const model::Model& model, const std::string& robot, const std::string& joint) {
  std::vector<std::string> joints;
  for (int j = 0; j < model.nq(); ++j) joints.push_back(model.jointName(j));
  return "unknown joint " + io::quoted(joint) + " in " + robot + " (joints: " + nameList(joints) + ")";
}

std::string resolve(const std::filesystem::path& directory, const std::string& relative) {
  const std::filesystem::path path(relative);
  if (path.is_absolute()) return path.string();
  return (directory / path).lexically_normal().string();
}

TaskConfig readTask(const YamlNode& node) {
  TaskConfig task;
  const std::string type = node.required("type").choice({"position", "pose", "whole_hand"});
  if (type == "whole_hand") {
    node.allowOnly({"type", "hand_frame", "fingers", "weights"});
    task.kind = TaskKind::kWholeHand;
    task.hand_frame = node.required("hand_frame").string();
    const YamlNode fingers = node.required("fingers");
    const std::vector<YamlNode> items = fingers.items();
    if (items.size() != 3) fingers.fail("expected 3 fingers (the grasp triangle), got " + std::to_string(items.size()));
    for (size_t i = 0; i < 3; ++i) {
      items[i].allowOnly({"group", "frame", "point"});
      task.fingers[i] = {items[i].required("group").string(), items[i].required("frame").string(),
                         items[i].vector3("point", Eigen::Vector3d::Zero(), -kMaxLength, kMaxLength)};
    }
  } else {
    node.allowOnly({"type", "frame", "point", "weights"});
    task.kind = type == "pose" ? TaskKind::kPose : TaskKind::kPosition;
    task.frame = node.required("frame").string();
    task.point = node.vector3("point", Eigen::Vector3d::Zero(), -kMaxLength, kMaxLength);
  }
  if (const auto weights = node.optional("weights")) task.weights = weights->vector(task.dimension(), 0.0, 1e12);
  return task;
}

// What the task leaves to move: a rotation needs an orientation in the task, a change of the
// fingertip distances the whole hand.
TrajectoryConfig readTrajectory(const YamlNode& node, TaskKind task) {
  node.allowOnly({"start_time", "duration", "displacement", "rotation", "distance_change"});
  TrajectoryConfig trajectory;
  trajectory.start_time = node.number("start_time", 0.0, 0.0, 1e6);
  trajectory.duration = node.number("duration", 0.0, 0.0, 1e6);
  trajectory.displacement = node.vector3("displacement", Eigen::Vector3d::Zero(), -kMaxLength, kMaxLength);
  trajectory.rotation = node.vector3("rotation", Eigen::Vector3d::Zero());
  if (trajectory.rotation.norm() >= M_PI) node.required("rotation").fail("a rotation of π or more is ambiguous");
  if (task == TaskKind::kPosition && !trajectory.rotation.isZero()) {
    node.required("rotation").fail("a position task has no orientation to turn (task.type pose or whole_hand has)");
  }
  trajectory.distance_change = node.vector3("distance_change", Eigen::Vector3d::Zero(), -kMaxLength, kMaxLength);
  if (task != TaskKind::kWholeHand && !trajectory.distance_change.isZero()) {
    node.required("distance_change").fail("only a whole_hand task has fingertip distances to change");
  }
  return trajectory;
}

ForceConfig readForce(const YamlNode& node) {
  node.allowOnly({"sensor", "desired", "start_time", "ramp_time", "law", "compliance"});
  ForceConfig force;
  force.enabled = true;
  force.sensor = node.required("sensor").string();
  force.desired = node.required("desired").vector3(-kMaxForce, kMaxForce);
  force.start_time = node.number("start_time", 0.0, 0.0, 1e6);
  force.ramp_time = node.number("ramp_time", 0.0, 0.0, 1e6);
  force.loop.law = node.string("law", "integral") == "integral" ? ik::ForceLoopOptions::Law::kIntegral
                                                                : ik::ForceLoopOptions::Law::kProportional;
  if (const auto law = node.optional("law")) law->choice({"integral", "proportional"});
  force.loop.compliance = node.required("compliance").vector(3, 0.0, 1e3);
  return force;
}

ik::Behaviour readBehaviour(const YamlNode& node) {
  const std::string name = node.choice({"free", "hand_only", "arm_only", "hand_first_then_arm"});
  if (name == "free") return ik::Behaviour::kFree;
  if (name == "hand_only") return ik::Behaviour::kHandOnly;
  if (name == "arm_only") return ik::Behaviour::kArmOnly;
  return ik::Behaviour::kHandFirstThenArm;
}

void readSchedule(const YamlNode& node, ik::GainScheduleOptions& schedule) {
  node.allowOnly({"behaviour", "threshold_fraction", "threshold_lower", "threshold_upper", "max_error", "mu", "nu",
                  "beta", "gamma", "latch", "release", "release_band", "restore_after_contact", "velocity_fraction",
                  "acceleration_fraction", "acceleration_limit"});
  if (const auto behaviour = node.optional("behaviour")) schedule.behaviour = readBehaviour(*behaviour);
  schedule.threshold_fraction = node.number("threshold_fraction", schedule.threshold_fraction, 1e-6, 1.0);
  if (const auto lower = node.optional("threshold_lower")) {
    schedule.threshold_lower = lower->vector(-1, -kMaxLength, kMaxLength);
  }
  if (const auto upper = node.optional("threshold_upper")) {
    schedule.threshold_upper = upper->vector(-1, -kMaxLength, kMaxLength);
  }
  schedule.max_error = node.positive("max_error", schedule.max_error, kMaxLength);
  schedule.mu = node.number("mu", schedule.mu, 0.0, 1e6);
  schedule.nu = node.number("nu", schedule.nu, 0.0, 1e6);
  schedule.beta = node.number("beta", schedule.beta, 0.0, 1.0);
  schedule.gamma = node.number("gamma", schedule.gamma, 0.0, 1.0);
  schedule.latch = node.boolean("latch", schedule.latch);
  schedule.release = node.boolean("release", schedule.release);
  schedule.release_band = node.positive("release_band", schedule.release_band, kMaxLength);
  schedule.restore_after_contact = node.number("restore_after_contact", schedule.restore_after_contact, 0.0, 1e4);
  schedule.velocity_fraction = node.number("velocity_fraction", schedule.velocity_fraction, 0.0, 0.999);
  schedule.acceleration_fraction = node.number("acceleration_fraction", schedule.acceleration_fraction, 0.0, 0.999);
  if (const auto limit = node.optional("acceleration_limit")) {
    schedule.acceleration_limit =
        limit->isSequence() ? limit->vector(-1, 1e-6, 1e9) : Eigen::VectorXd::Constant(1, limit->number(1e-6, 1e9));
  }
  if ((schedule.velocity_fraction > 0 || schedule.acceleration_fraction > 0) && !schedule.latch) {
    node.required("latch").fail(
        "false: velocity_fraction and acceleration_fraction need latch: true (without the "
        "latch the hand would take the task back at the next step)");
  }
}

StackTaskConfig readStackTask(const YamlNode& node) {
  node.allowOnly({"kind", "frame", "point", "group", "joints", "posture", "priority", "weight", "gain"});
  StackTaskConfig task;
  const std::string kind = node.required("kind").choice({"position", "orientation", "pose", "posture"});
  task.kind = kind == "position"      ? StackTaskConfig::Kind::kPosition
              : kind == "orientation" ? StackTaskConfig::Kind::kOrientation
              : kind == "pose"        ? StackTaskConfig::Kind::kPose
                                      : StackTaskConfig::Kind::kPosture;
  if (task.kind == StackTaskConfig::Kind::kPosture) {
    if (node.has("frame") || node.has("point")) {
      node.required(node.has("frame") ? "frame" : "point").fail("a posture task has joints, not a frame");
    }
    if (node.has("group") == node.has("joints")) node.fail("a posture task needs its group or its joints (one)");
    if (const auto group = node.optional("group")) task.group = group->string();
    if (const auto joints = node.optional("joints")) {
      for (const YamlNode& joint : joints->items()) task.joints.push_back(joint.string());
    }
    if (const auto posture = node.optional("posture")) task.posture = posture->vector(-1, -kMaxLength, kMaxLength);
  } else {
    for (const char* key : {"group", "joints", "posture"}) {
      if (node.has(key)) node.required(key).fail("a " + kind + " task has a frame, not joints");
    }
    task.frame = node.required("frame").string();
    if (task.kind == StackTaskConfig::Kind::kOrientation && node.has("point")) {
      node.required("point").fail("an orientation task has no point");
    }
    task.point = node.vector3("point", task.point, -kMaxLength, kMaxLength);
  }
  task.priority = node.integer("priority", task.priority, 2, 100);
  task.weight = node.positive("weight", task.weight, 1e6);
  task.gain = node.positive("gain", task.gain, kMaxGain);
  return task;
}

ControllerConfig readController(const YamlNode& node) {
  node.allowOnly({"scheme",
                  "period",
                  "arm_group",
                  "hand_group",
                  "gain",
                  "gain_directions",
                  "lambda",
                  "feed_forward",
                  "restoring_gain",
                  "hand_reference",
                  "limit_velocity",
                  "hand_keeps_remainder",
                  "schedule",
                  "solver",
                  "max_step",
                  "max_joint_step",
                  "increment_evaluation",
                  "switch_distance",
                  "stack",
                  "stack_damping"});
  ControllerConfig controller;
  controller.scheme = node.string("scheme", "hand_arm") == "solver" ? ControlScheme::kSolver : ControlScheme::kHandArm;
  if (const auto scheme = node.optional("scheme")) scheme->choice({"hand_arm", "solver"});
  controller.period = node.number("period", controller.period, 1e-5, 10.0);
  controller.arm_group = node.string("arm_group", controller.arm_group);
  controller.hand_group = node.string("hand_group", controller.hand_group);
  ik::JacobianTransposeOptions& jt = controller.hand_arm.jacobian_transpose;
  if (const auto gain = node.optional("gain")) {
    const std::string name = gain->choice({"adaptive", "fixed", "optimal", "matrix"});
    jt.gain = name == "fixed"     ? ik::JacobianTransposeOptions::Gain::kFixed
              : name == "optimal" ? ik::JacobianTransposeOptions::Gain::kOptimalScale
              : name == "matrix"  ? ik::JacobianTransposeOptions::Gain::kMatrix
                                  : ik::JacobianTransposeOptions::Gain::kAdaptive;
  }
  // The matrix gain's directions, for the hand-arm scheme's and the jt-matrix solver's.
  jt.directions = node.integer("gain_directions", jt.directions, 1, 64);
  controller.solver_settings.jacobian_transpose.directions = jt.directions;
  jt.lambda = node.positive("lambda", jt.lambda, kMaxGain);
  jt.feed_forward = node.boolean("feed_forward", jt.feed_forward);
  if (jt.gain == ik::JacobianTransposeOptions::Gain::kMatrix && jt.feed_forward) {
    node.required("feed_forward")
        .fail(
            "true: eq. 8's feed-forward is for a scalar gain; with gain: matrix (which steers to the next "
            "period's goal already) set feed_forward: false");
  }
  ik::HandArmOptions& redundancy = controller.hand_arm.redundancy;
  if (const auto gain = node.optional("restoring_gain")) {
    redundancy.restoring_gain =
        gain->isSequence() ? gain->vector(-1, 0.0, 1e6) : Eigen::VectorXd::Constant(1, gain->number(0.0, 1e6));
  }
  if (const auto reference = node.optional("hand_reference")) {
    redundancy.hand_reference = reference->vector(-1, -kMaxLength, kMaxLength);
  }
  redundancy.limit_velocity = node.boolean("limit_velocity", true);
  redundancy.hand_keeps_remainder = node.boolean("hand_keeps_remainder", redundancy.hand_keeps_remainder);
  if (const auto schedule = node.optional("schedule")) readSchedule(*schedule, controller.hand_arm.schedule);
  if (const auto solver = node.optional("solver")) {
    controller.solver = solver->string();
    bool known = false;
    for (const std::string& name : ik::solverNames()) known = known || name == controller.solver;
    if (!known) {
      solver->fail("unknown solver " + io::quoted(controller.solver) + " (solvers: " + nameList(ik::solverNames()) +
                   ")");
    }
  }
  if (const auto step = node.optional("max_step")) controller.solver_settings.setMaxStep(step->positive(kMaxLength));
  if (const auto step = node.optional("max_joint_step")) {
    controller.solver_settings.setMaxJointStep(step->positive(kMaxLength));
  }
  if (const auto evaluation = node.optional("increment_evaluation")) {
    controller.solver_settings.setIncrementEvaluation(
        ik::parseIncrementEvaluation(evaluation->choice({"every_iteration", "once"}), "increment_evaluation"));
  }
  ik::SwitchedOptions& switched = controller.solver_settings.switched;
  switched.switch_distance = node.positive("switch_distance", switched.switch_distance, kMaxLength);
  if (const auto stack = node.optional("stack")) {
    for (const YamlNode& task : stack->items()) controller.stack.push_back(readStackTask(task));
  }
  controller.stack_options.damping = node.number("stack_damping", controller.stack_options.damping, 0.0, 10.0);
  controller.hand_arm.period = controller.period;
  return controller;
}

sim::ContactMaterial readMaterial(const YamlNode& node) {
  sim::ContactMaterial material;
  material.stiffness = node.positive("stiffness", material.stiffness, kMaxContactGain);
  material.damping = node.positive("damping", material.damping, kMaxContactGain);
  material.friction = node.number("friction", material.friction, 0.0, 1e3);
  return material;
}

sim::Scene readEnvironment(const YamlNode& node) {
  node.allowOnly({"planes", "boxes", "spheres"});
  sim::Scene environment;
  if (const auto planes = node.optional("planes")) {
    for (const YamlNode& item : planes->items()) {
      item.allowOnly({"name", "normal", "offset", "stiffness", "damping", "friction"});
      sim::PlaneObject plane;
      plane.name = item.required("name").string();
      plane.normal = item.required("normal").vector3();
      if (!sim::isUnitNormal(plane.normal)) item.required("normal").fail("the normal must be a unit vector");
      plane.offset = item.required("offset").number(-kMaxLength, kMaxLength);
      plane.material = readMaterial(item);
      environment.planes.push_back(plane);
    }
  }
  if (const auto boxes = node.optional("boxes")) {
    for (const YamlNode& item : boxes->items()) {
      item.allowOnly({"name", "position", "size", "stiffness", "damping", "friction"});
      sim::BoxObject box;
      box.name = item.required("name").string();
      box.pose.translation() = item.required("position").vector3(-kMaxLength, kMaxLength);
      box.size = item.required("size").vector(3, 1e-9, 1e3);
      box.material = readMaterial(item);
      environment.boxes.push_back(box);
    }
  }
  if (const auto spheres = node.optional("spheres")) {
    for (const YamlNode& item : spheres->items()) {
      item.allowOnly({"name", "center", "radius", "stiffness", "damping", "friction"});
      sim::SphereObject sphere;
      sphere.name = item.required("name").string();
      sphere.center = item.required("center").vector3(-kMaxLength, kMaxLength);
      sphere.radius = item.required("radius").positive(kMaxLength);
      sphere.material = readMaterial(item);
      environment.spheres.push_back(sphere);
    }
  }
  return environment;
}

// The plant's physics step, before it is folded into the control period.
double readPlant(const YamlNode& node, sim::PlantConfig& plant) {
  node.allowOnly({"type", "dt", "gravity", "servo_bandwidth", "gravity_compensation", "self_collision",
                  "watchdog_timeout", "noise_seed", "sensors", "environment"});
  if (const auto type = node.optional("type")) {
    plant.type = type->choice({"ode", "kinematic"}) == "kinematic" ? sim::PlantType::kKinematic : sim::PlantType::kOde;
  }
  const double dt = node.number("dt", 1e-3, 1e-6, 1.0);
  plant.gravity = node.vector3("gravity", plant.gravity, -kMaxAcceleration, kMaxAcceleration);
  plant.servo_bandwidth = node.number("servo_bandwidth", 0.0, 0.0, 1e5);
  plant.gravity_compensation = node.boolean("gravity_compensation", plant.gravity_compensation);
  plant.self_collision = node.boolean("self_collision", plant.self_collision);
  plant.watchdog_timeout = node.number("watchdog_timeout", plant.watchdog_timeout, 0.0, 1e3);
  plant.noise_seed = static_cast<std::uint64_t>(node.integer("noise_seed", 0, 0, 2147483647));
  if (const auto sensors = node.optional("sensors")) {
    for (const YamlNode& item : sensors->items()) {
      item.allowOnly({"link", "force_noise", "torque_noise"});
      sim::SensorConfig sensor;
      sensor.link = item.required("link").string();
      sensor.force_noise = item.number("force_noise", 0.0, 0.0, 1e3);
      sensor.torque_noise = item.number("torque_noise", 0.0, 0.0, 1e3);
      plant.sensors.push_back(sensor);
    }
  }
  if (const auto environment = node.optional("environment")) plant.environment = readEnvironment(*environment);
  return dt;
}

// run.cpus: per process, the CPUs it may run on, each one this process may run on (sched_getaffinity), so
// that a CPU the machine does not have (or a container withholds) is refused before anything starts.
std::map<std::string, std::vector<int>> readCpus(const YamlNode& node) {
  node.allowOnly({"plant", "ik", "supervisor", "logger"});
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  if (sched_getaffinity(0, sizeof allowed, &allowed) != 0)
    node.fail(std::string("sched_getaffinity: ") + std::strerror(errno));
  std::string available;
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) {
    if (CPU_ISSET(cpu, &allowed)) available += (available.empty() ? "" : ",") + std::to_string(cpu);
  }
  std::map<std::string, std::vector<int>> cpus;
  for (const auto& [process, list] : node.entries()) {
    if (!list.isSequence() || list.items().empty()) list.fail("give a list of CPU numbers, e.g. [1]");
    std::vector<int>& set = cpus[process];
    for (const YamlNode& item : list.items()) {
      const int cpu = item.integer(0, CPU_SETSIZE - 1);
      if (!CPU_ISSET(cpu, &allowed))
        item.fail("CPU " + std::to_string(cpu) + " does not exist here (CPUs " + available + ")");
      set.push_back(cpu);
    }
  }
  return cpus;
}

RunConfig readRun(const YamlNode& node, const std::string& name) {
  node.allowOnly({"clock", "duration", "output", "lcm_url", "lcmlog", "reply_timeout", "heartbeat_timeout", "priority",
                  "cpus", "max_missed_share", "receive_loss", "authenticate"});
  RunConfig run;
  run.clock = node.string("clock", "lockstep") == "realtime" ? ClockMode::kRealTime : ClockMode::kLockstep;
  if (const auto clock = node.optional("clock")) clock->choice({"lockstep", "realtime"});
  run.duration = node.required("duration").number(1e-6, 1e6);
  run.output = node.string("output", "out/" + name);
  if (const auto output = node.optional("output")) {
    const std::string problem = io::outputFolderProblem(run.output);
    if (!problem.empty()) output->fail(io::quoted(run.output, io::kQuotedPathCharacters) + " " + problem);
  }
  if (const auto url = node.optional("lcm_url")) {
    run.lcm_url = url->isEmptyString() ? "" : url->string();  // "": the default
    try {
      if (!run.lcm_url.empty()) transport::parseRunUrl(run.lcm_url);
    } catch (const transport::TransportError& e) {
      url->fail(io::quoted(run.lcm_url, io::kQuotedPathCharacters) + ": " + e.what());
    }
  }
  run.lcmlog = node.boolean("lcmlog", run.lcmlog);
  run.reply_timeout = node.number("reply_timeout", run.reply_timeout, 1e-3, 60.0);
  run.heartbeat_timeout = node.number("heartbeat_timeout", run.heartbeat_timeout, 0.1, 600.0);
  run.priority = node.integer("priority", run.priority, 0, 99);
  if (const auto cpus = node.optional("cpus")) run.cpus = readCpus(*cpus);
  run.max_missed_share = node.number("max_missed_share", run.max_missed_share, 0.0, 1.0);
  run.receive_loss = node.number("receive_loss", run.receive_loss, 0.0, 0.5);
  run.authenticate = node.boolean("authenticate", run.authenticate);
  return run;
}

// The whole-hand task on the model: the arm moves the hand frame, each finger its tip and not the hand
// frame, and at initial_q the fingertips span a triangle (its frame is the object's).
void checkWholeHand(const YamlNode& root, const model::Model& model, const Scenario& scenario) {
  const std::string& arm = scenario.controller.arm_group;
  if (!model.hasGroup(arm)) {
    const auto controller = root.optional("controller");
    (controller && controller->has("arm_group") ? controller->required("arm_group") : root.required("task"))
        .fail("the whole-hand task needs the arm's joint group (controller.arm_group): " +
              unknownGroup(model, scenario.robot, arm));
  }
  const ik::WholeHandTask task = [&] {
    try {
      return ik::WholeHandTask(model, arm, scenario.task.hand_frame, scenario.task.fingers);
    } catch (const std::invalid_argument& e) {
      root.required("task").fail(e.what());
    }
  }();
  model::Data data(model);
  model::forwardKinematics(model, data, scenario.plant.initial_q);
  ik::Target start;
  task.valueAt(data, start);
  Eigen::VectorXd error(task.dimension());
  Eigen::MatrixXd jacobian(task.dimension(), model.nq());
  try {
    task.evaluate(data, start, error, jacobian);  // throws on a degenerate grasp triangle
  } catch (const std::invalid_argument& e) {
    root.required("initial_q").fail(e.what());
  }
}

// The robot's start, initial_q: a list of every joint's value, or a map from joint names to values where the
// joints it does not name start at 0 clamped into their limits. Every value lies within its joint's limits.
Eigen::VectorXd readInitialQ(const YamlNode& node, const model::Model& model) {
  const auto check_limits = [&](const YamlNode& where, int joint, double q) {
    const model::JointLimits& limits = model.limits(joint);
    if (q < limits.lower || q > limits.upper) {
      where.fail("joint " + io::quoted(model.jointName(joint)) + " starts at " + describe(q) +
                 ", outside its limits [" + describe(limits.lower) + ", " + describe(limits.upper) + "]");
    }
  };
  if (!node.isMap()) {
    const Eigen::VectorXd q = node.vector(-1, -kMaxLength, kMaxLength);
    if (q.size() != model.nq()) {
      std::vector<std::string> joints;
      for (int i = 0; i < model.nq(); ++i) joints.push_back(model.jointName(i));
      node.fail("expected " + std::to_string(model.nq()) + " joint values (" + nameList(joints) + "), got " +
                std::to_string(q.size()) + " (or give a map from joint names to values)");
    }
    for (int i = 0; i < model.nq(); ++i) check_limits(node, i, q[i]);
    return q;
  }
  Eigen::VectorXd q(model.nq());
  for (int i = 0; i < model.nq(); ++i) q[i] = std::clamp(0.0, model.limits(i).lower, model.limits(i).upper);
  for (const auto& [name, value] : node.entries()) {
    const int joint = [&, &name = name, &value = value] {
      try {
        return model.jointIndex(name);
      } catch (const model::ModelError& e) {
        value.fail(e.what());
      }
    }();
    q[joint] = value.number(-kMaxLength, kMaxLength);
    check_limits(value, joint, q[joint]);
  }
  return q;
}

// The joints a run holds at initial_q (Model::holding): for the hand-arm scheme those in neither of its groups,
// for a solver those that move none of the task's frames. Nothing where a group or frame is unknown (which
// checkAgainstModel then reports).
std::vector<int> heldJoints(const model::Model& model, const Scenario& scenario) {
  std::vector<char> used(static_cast<size_t>(model.nq()), 0);
  if (scenario.controller.scheme == ControlScheme::kHandArm) {
    for (const std::string* group : {&scenario.controller.arm_group, &scenario.controller.hand_group}) {
      if (!model.hasGroup(*group)) return {};
      for (const int j : model.group(*group)) used[static_cast<size_t>(j)] = 1;
    }
  } else {
    std::vector<std::string> frames{scenario.task.frame};
    if (scenario.task.kind == TaskKind::kWholeHand) {
      frames = {scenario.task.hand_frame};
      for (const ik::GraspFinger& finger : scenario.task.fingers) frames.push_back(finger.tip_frame);
    }
    for (const std::string& frame : frames) {
      if (!model.hasFrame(frame)) return {};
      for (const int f : model.supportOf(model.frameIndex(frame)))
        used[static_cast<size_t>(model.frame(f).q_index)] = 1;
    }
  }
  std::vector<int> held;
  for (int j = 0; j < model.nq(); ++j) {
    if (!used[static_cast<size_t>(j)]) held.push_back(j);
  }
  return held;
}

// What only the robot model can check: frames, groups, sizes, limits. A single restoring gain is
// every hand joint's.
void checkAgainstModel(const YamlNode& root, const model::Model& model, Scenario& scenario) {
  const YamlNode task = root.required("task");
  const auto require_frame = [&](const YamlNode& key, const std::string& frame) {
    if (!model.hasFrame(frame)) key.fail(unknownFrame(model, scenario.robot, frame));
  };
  if (scenario.task.kind == TaskKind::kWholeHand) {
    require_frame(task.required("hand_frame"), scenario.task.hand_frame);
    const std::vector<YamlNode> fingers = task.required("fingers").items();
    for (size_t i = 0; i < 3; ++i) {
      require_frame(fingers[i].required("frame"), scenario.task.fingers[i].tip_frame);
      if (!model.hasGroup(scenario.task.fingers[i].group)) {
        fingers[i].required("group").fail(unknownGroup(model, scenario.robot, scenario.task.fingers[i].group));
      }
    }
  } else {
    require_frame(task.required("frame"), scenario.task.frame);
  }
  const auto controller = root.optional("controller");
  const bool hand_arm = scenario.controller.scheme == ControlScheme::kHandArm;
  // The hand-arm scheme needs both groups; a solver uses none, but a group it is given must exist.
  for (const std::string* group : {&scenario.controller.arm_group, &scenario.controller.hand_group}) {
    const std::string key = group == &scenario.controller.arm_group ? "arm_group" : "hand_group";
    const bool given = controller && controller->has(key);
    if ((hand_arm || given) && !model.hasGroup(*group)) {
      (given ? controller->required(key) : root).fail(unknownGroup(model, scenario.robot, *group));
    }
  }
  if (hand_arm) {
    const auto hand_size = static_cast<Eigen::Index>(model.group(scenario.controller.hand_group).size());
    const std::string per_joint = " (one per joint of group " + io::quoted(scenario.controller.hand_group) + ")";
    ik::HandArmOptions& redundancy = scenario.controller.hand_arm.redundancy;
    if (controller && controller->has("restoring_gain") && !controller->required("restoring_gain").isSequence()) {
      redundancy.restoring_gain = Eigen::VectorXd::Constant(hand_size, redundancy.restoring_gain[0]);
    } else if (redundancy.restoring_gain.size() != 0 && redundancy.restoring_gain.size() != hand_size) {
      controller->required("restoring_gain")
          .fail("expected one value or " + std::to_string(hand_size) + per_joint + ", got " +
                std::to_string(redundancy.restoring_gain.size()));
    }
    ik::GainScheduleOptions& schedule = scenario.controller.hand_arm.schedule;
    if (schedule.acceleration_limit.size() == 1) {
      schedule.acceleration_limit = Eigen::VectorXd::Constant(hand_size, schedule.acceleration_limit[0]);
    } else if (schedule.acceleration_limit.size() != 0 && schedule.acceleration_limit.size() != hand_size) {
      controller->required("schedule")
          .required("acceleration_limit")
          .fail("expected one value or " + std::to_string(hand_size) + per_joint + ", got " +
                std::to_string(schedule.acceleration_limit.size()));
    }
    if (redundancy.hand_reference.size() != 0 && redundancy.hand_reference.size() != hand_size) {
      controller->required("hand_reference")
          .fail("expected " + std::to_string(hand_size) + " values" + per_joint + ", got " +
                std::to_string(redundancy.hand_reference.size()));
    }
  }
  for (size_t i = 0; i < scenario.controller.stack.size(); ++i) {
    StackTaskConfig& stacked = scenario.controller.stack[i];
    const YamlNode item = controller->required("stack").items()[i];
    if (stacked.kind != StackTaskConfig::Kind::kPosture) {
      require_frame(item.required("frame"), stacked.frame);
      continue;
    }
    if (!stacked.group.empty()) {
      if (!model.hasGroup(stacked.group))
        item.required("group").fail(unknownGroup(model, scenario.robot, stacked.group));
      for (const int joint : model.group(stacked.group)) stacked.joints.push_back(model.jointName(joint));
    } else {
      const std::vector<YamlNode> joints = item.required("joints").items();
      for (size_t k = 0; k < joints.size(); ++k) {
        if (!hasJoint(model, stacked.joints[k])) joints[k].fail(unknownJoint(model, scenario.robot, stacked.joints[k]));
      }
    }
    if (stacked.posture.size() != 0 && stacked.posture.size() != static_cast<Eigen::Index>(stacked.joints.size())) {
      item.required("posture").fail("expected " + std::to_string(stacked.joints.size()) + " values (one per joint: " +
                                    nameList(stacked.joints) + "), got " + std::to_string(stacked.posture.size()));
    }
  }
  for (size_t i = 0; i < scenario.plant.sensors.size(); ++i) {
    if (!model.hasFrame(scenario.plant.sensors[i].link)) {
      root.required("plant").required("sensors").items()[i].required("link").fail(
          "unknown link " + io::quoted(scenario.plant.sensors[i].link) + " in " + scenario.robot);
    }
  }
  if (scenario.force.enabled) {
    if (scenario.task.kind == TaskKind::kWholeHand) {
      root.required("force").fail("the force loop pushes a point: it needs a position or pose task, not whole_hand");
    }
    bool sensed = false;
    for (const sim::SensorConfig& sensor : scenario.plant.sensors)
      sensed = sensed || sensor.link == scenario.force.sensor;
    if (!sensed) {
      root.required("force").required("sensor").fail(io::quoted(scenario.force.sensor) +
                                                     " carries no sensor (list it under plant.sensors)");
    }
  }
  if (hand_arm && !scenario.force.enabled && scenario.controller.hand_arm.schedule.restore_after_contact > 0) {
    controller->required("schedule")
        .required("restore_after_contact")
        .fail("needs a force section: without a measured force the hand would never be restored");
  }
  if (scenario.task.kind == TaskKind::kWholeHand) checkWholeHand(root, model, scenario);
}

// A run is whole ticks: a duration of part of a period would be cut or stretched without a word.
void checkRunLength(const YamlNode& duration, const Scenario& scenario) {
  const double periods = scenario.run.duration / scenario.controller.period;
  const std::string period = describe(scenario.controller.period) + " s";
  if (periods < 1 - 1e-9) duration.fail("shorter than one control period (" + period + "): the run would have no tick");
  if (std::abs(periods - std::round(periods)) > 1e-9 * periods) {
    duration.fail("not a whole number of control periods (" + period + "): take " +
                  describe(std::floor(periods) * scenario.controller.period) + " or " +
                  describe(std::ceil(periods) * scenario.controller.period) + " s");
  }
  if (std::round(periods) > static_cast<double>(kMaxTicks)) {
    duration.fail(describe(std::round(periods)) + " ticks of " + period + ", more than a run may have (" +
                  std::to_string(kMaxTicks) + ")");
  }
}

}  // namespace

long long Scenario::ticks() const { return std::llround(run.duration / controller.period); }

Scenario loadScenario(const std::string& path, const std::string& directory, const std::vector<Override>& overrides) {
  const YamlNode root = YamlNode::loadFile(path, overrides);
  root.allowOnly({"name", "robot", "initial_q", "task", "trajectory", "force", "controller", "plant", "run"});
  Scenario scenario;
  scenario.source = path;
  const auto valid_in_name = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'; };
  if (const auto name = root.optional("name")) {
    scenario.name = name->string();
    if (!std::all_of(scenario.name.begin(), scenario.name.end(), valid_in_name)) {
      name->fail(io::quoted(scenario.name) + " may hold only letters, digits, '_' and '-'");
    }
  } else {
    // The file's name, with what a name may not hold as '_' ("my run.yaml": my_run).
    scenario.name = std::filesystem::path(path).stem().string();
    for (char& c : scenario.name) c = valid_in_name(c) ? c : '_';
  }
  // The run id <name>-<pid> and '_' are the prefix of the run's channels.
  const size_t max_name = transport::maxChannelPrefixLength() - 2 - kMaxPidDigits;
  if (scenario.name.size() > max_name) {
    const std::string what = std::to_string(scenario.name.size()) + " characters, more than the " +
                             std::to_string(max_name) + " a run's channel names leave (LCM's end at " +
                             std::to_string(transport::kMaxChannelLength) + ")";
    const std::string shown = "'" + scenario.name.substr(0, max_name) + "...' has ";
    if (const auto name = root.optional("name")) name->fail(shown + what);
    root.fail("no key 'name', and the file's name " + shown + what + ": give a shorter name");
  }
  const YamlNode robot = root.required("robot");
  const std::filesystem::path base(directory.empty() ? std::filesystem::path(path).parent_path().string() : directory);
  scenario.robot = resolve(base, robot.string());
  scenario.task = readTask(root.required("task"));
  if (const auto trajectory = root.optional("trajectory"))
    scenario.trajectory = readTrajectory(*trajectory, scenario.task.kind);
  if (const auto force = root.optional("force")) scenario.force = readForce(*force);
  if (const auto controller = root.optional("controller")) scenario.controller = readController(*controller);
  double physics_dt = 1e-3;
  if (const auto plant = root.optional("plant")) physics_dt = readPlant(*plant, scenario.plant);
  const double steps = scenario.controller.period / physics_dt;
  if (std::abs(steps - std::round(steps)) > 1e-9 * steps || std::round(steps) < 1) {
    (root.has("plant") ? root.required("plant") : root)
        .fail("the control period " + std::to_string(scenario.controller.period) +
              " s is not a whole number of plant steps of " + std::to_string(physics_dt) + " s");
  }
  scenario.plant.dt = scenario.controller.period;
  scenario.plant.substeps = static_cast<int>(std::round(steps));
  scenario.force.loop.period = scenario.controller.period;
  scenario.run = readRun(root.required("run"), scenario.name);
  checkRunLength(root.required("run").required("duration"), scenario);
  // The plant sends its heartbeat between ticks: one tick's ODE steps must fit well inside a heartbeat
  // period (at ~50 us a step, 5000 steps per second of heartbeat_timeout).
  const double max_steps = kPlantStepsPerHeartbeatSecond * scenario.run.heartbeat_timeout;
  if (scenario.plant.substeps > max_steps) {
    const auto plant = root.optional("plant");
    const auto dt = plant ? plant->optional("dt") : std::nullopt;
    (dt      ? *dt
     : plant ? *plant
             : root)
        .fail(std::to_string(physics_dt) + " s gives " + std::to_string(scenario.plant.substeps) +
              " ODE steps per control period of " + std::to_string(scenario.controller.period) + " s, more than the " +
              std::to_string(std::llround(max_steps)) + " a plant may take between heartbeats (" +
              std::to_string(std::llround(kPlantStepsPerHeartbeatSecond)) + " per second of run.heartbeat_timeout)");
  }
  const model::Model whole_robot = [&] {
    try {
      return loadRobotOrUrdf(scenario.robot);
    } catch (const ConfigError& e) {
      robot.fail(e.what());
    } catch (const model::ModelError& e) {
      robot.fail(e.what());
    }
  }();
  const Eigen::VectorXd start = readInitialQ(root.required("initial_q"), whole_robot);
  const std::vector<int> held = heldJoints(whole_robot, scenario);
  scenario.model = std::make_shared<const model::Model>(held.empty() ? whole_robot : whole_robot.holding(held, start));
  scenario.plant.initial_q.resize(scenario.model->nq());
  for (int j = 0; j < scenario.model->nq(); ++j)
    scenario.plant.initial_q[j] = start[whole_robot.jointIndex(scenario.model->jointName(j))];
  checkAgainstModel(root, *scenario.model, scenario);
  return scenario;
}

const char* stackTaskKindName(StackTaskConfig::Kind kind) {
  switch (kind) {
    case StackTaskConfig::Kind::kPosition: return "position";
    case StackTaskConfig::Kind::kOrientation: return "orientation";
    case StackTaskConfig::Kind::kPose: return "pose";
    case StackTaskConfig::Kind::kPosture: return "posture";
  }
  return "unknown";
}

}  // namespace handarm::config
