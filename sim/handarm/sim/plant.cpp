// The ODE world behind Plant. One ODE body per moving link, with the links fixed to it merged in
// (their mass lumped into it), except force-sensor links, which get their own body welded to the
// link before them by a fixed joint with feedback. Links fixed to the root are static geometry.
//
// Bodies sit at their centre of mass (ODE requires it) with the axes of their link. Hinges are built
// with the robot at a reference configuration q_ref (mid-range), so that ODE's hinge angle,
// q - q_ref, stays within ODE's stop range (-π, π] for every joint whose range is at most 2π; a
// joint with a wider range (the Puma's joint 6, ±266°) gets no stop. The angle is unwrapped every substep.
//
// ODE's stops act only once a joint is past them and then push it back softly, and a servo at its
// effort limit cannot keep its neighbours from driving its joint faster than its velocity limit. So
// after every substep a joint past a position limit is put back on it, and one past its velocity
// limit (or moving out of a limit) slowed to it, its links and all beyond them moved as one rigid body
// (holdWithinLimits): the robot, not only its set-points, stays within the URDF's limits.
#include "handarm/sim/plant.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <mutex>
#include <random>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <ode/ode.h>

#include "handarm/model/kinematics.hpp"
#include "handarm/sim/servo.hpp"

namespace handarm::sim {
namespace {

using Code = PlantError::Code;
using model::JointType;

constexpr int kMaxContactsPerPair = 4;
constexpr double kUnboundedMotorShare = 0.5;  // of the effort limit, see applyServos
constexpr double kTouchMargin = 1e-3;         // m, see excludeSelfCollisions
// A link resting on an object at the start sinks F / k into it: 0.5 mm under the memo's 5 N on the
// default 1e4 N/m. Deeper, the robot starts inside the object (a plane through the arm).
constexpr double kRestingDepth = 1e-3;  // m
constexpr double kPi = 3.14159265358979323846;

std::string text(const Eigen::Vector3d& v) {
  std::ostringstream out;
  out << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return out.str();
}

template <typename... Parts>
PlantError error(Code code, const Parts&... parts) {
  std::ostringstream message;
  (message << ... << parts);
  return PlantError(code, message.str());
}

void initOde() {
  static std::once_flag once;
  std::call_once(once, [] { dInitODE2(0); });
  dAllocateODEDataForThread(dAllocateMaskAll);
}

// ---- Checks of the config (everything a user can get wrong, before ODE sees it) ----------------

void checkPositive(double value, const std::string& what, const char* unit) {
  if (!(std::isfinite(value) && value > 0)) {
    throw error(Code::kInvalidEnvironment, what, " is ", value, " ", unit, "; it must be positive");
  }
}

void checkPose(const Eigen::Isometry3d& pose, const std::string& what) {
  if (!pose.matrix().allFinite()) throw error(Code::kInvalidEnvironment, what, " has a pose that is not finite");
}

void checkMaterial(const ContactMaterial& material, const std::string& what) {
  checkPositive(material.stiffness, what + " contact stiffness", "N/m");
  if (!(std::isfinite(material.damping) && material.damping >= 0)) {
    throw error(Code::kInvalidEnvironment, what, " contact damping is ", material.damping,
                " N s/m; it must be zero or positive");
  }
  if (!(std::isfinite(material.friction) && material.friction >= 0)) {
    throw error(Code::kInvalidEnvironment, what, " friction coefficient is ", material.friction,
                "; it must be zero or positive");
  }
}

void checkSize(const Eigen::Vector3d& size, const std::string& what) {
  if (!(size.allFinite() && (size.array() > 0).all())) {
    throw error(Code::kInvalidEnvironment, what, " has size ", text(size), " m; every edge must be positive");
  }
}

// An object's name, or "<kind>#<index>" for an unnamed one.
std::string objectName(const std::string& given, const char* kind, size_t index) {
  return given.empty() ? kind + std::string("#") + std::to_string(index) : given;
}

std::string label(const char* kind, const std::string& name) { return std::string("environment ") + kind + " '" + name + "'"; }

// Checks every object and returns their names: planes, boxes, spheres, then free objects.
std::vector<std::string> checkScene(const Scene& environment) {
  std::vector<std::string> names;
  for (size_t i = 0; i < environment.planes.size(); ++i) {
    const PlaneObject& plane = environment.planes[i];
    names.push_back(objectName(plane.name, "plane", i));
    const std::string what = label("plane", names.back());
    if (!plane.normal.allFinite() || std::abs(plane.normal.norm() - 1.0) > 1e-9 || !std::isfinite(plane.offset)) {
      throw error(Code::kInvalidEnvironment, what, " has normal ", text(plane.normal), " and offset ", plane.offset,
                  " m; the normal must be a unit vector and the offset finite");
    }
    checkMaterial(plane.material, what);
  }
  for (size_t i = 0; i < environment.boxes.size(); ++i) {
    const BoxObject& box = environment.boxes[i];
    names.push_back(objectName(box.name, "box", i));
    const std::string what = label("box", names.back());
    checkSize(box.size, what);
    checkPose(box.pose, what);
    checkMaterial(box.material, what);
  }
  for (size_t i = 0; i < environment.spheres.size(); ++i) {
    const SphereObject& sphere = environment.spheres[i];
    names.push_back(objectName(sphere.name, "sphere", i));
    const std::string what = label("sphere", names.back());
    checkPositive(sphere.radius, what + " radius", "m");
    if (!sphere.center.allFinite()) throw error(Code::kInvalidEnvironment, what, " has a centre that is not finite");
    checkMaterial(sphere.material, what);
  }
  for (size_t i = 0; i < environment.free_objects.size(); ++i) {
    const FreeObject& object = environment.free_objects[i];
    names.push_back(objectName(object.name, "object", i));
    const std::string what = label("free object", names.back());
    if (object.shape == FreeObject::Shape::kBox) {
      checkSize(object.box_size, what);
    } else {
      checkPositive(object.radius, what + " radius", "m");
      checkPositive(object.length, what + " length", "m");
    }
    checkPositive(object.mass, what + " mass", "kg");
    checkPose(object.pose, what);
    checkMaterial(object.material, what);
  }
  return names;
}

void checkGeometry(const model::Model& model) {
  for (int f = 0; f < model.nframes(); ++f) {
    const model::Frame& link = model.frame(f);
    for (size_t s = 0; s < link.collisions.size(); ++s) {
      const model::CollisionShape& shape = link.collisions[s];
      using Type = model::CollisionShape::Type;
      const bool valid = shape.type == Type::kMesh ||
                         (shape.type == Type::kBox && (shape.box_size.array() > 0).all()) ||
                         (shape.type == Type::kSphere && shape.radius > 0) ||
                         (shape.type == Type::kCylinder && shape.radius > 0 && shape.length > 0);
      if (!valid || !shape.origin.matrix().allFinite()) {
        throw error(Code::kInvalidGeometry, model.source(), ": link '", link.name, "' collision shape ", s,
                    " has a zero, negative or not finite size (radius ", shape.radius, " m, length ", shape.length,
                    " m, box ", text(shape.box_size), " m)");
      }
    }
  }
}

void checkSettings(const PlantConfig& config) {
  if (!(std::isfinite(config.dt) && config.dt > 0)) {
    throw error(Code::kInvalidTimeStep, "PlantConfig.dt is ", config.dt, " s; the time step must be positive");
  }
  if (config.substeps < 1) {
    throw error(Code::kInvalidTimeStep, "PlantConfig.substeps is ", config.substeps, "; it must be at least 1");
  }
  if (!(std::isfinite(config.watchdog_timeout) && config.watchdog_timeout >= 0)) {
    throw error(Code::kInvalidTimeStep, "PlantConfig.watchdog_timeout is ", config.watchdog_timeout,
                " s; it must be zero (off) or positive");
  }
  if (!config.gravity.allFinite()) {
    throw error(Code::kInvalidEnvironment, "PlantConfig.gravity ", text(config.gravity), " is not finite");
  }
  if (config.max_contacts < 0) {
    throw error(Code::kInvalidEnvironment, "PlantConfig.max_contacts is ", config.max_contacts,
                "; it must be zero or positive");
  }
}

void checkJointVector(const model::Model& model, const Eigen::VectorXd& values, const char* what) {
  if (values.size() != model.nq()) {
    throw error(Code::kInvalidJointVector, what, " has ", values.size(), " values but model '", model.name(),
                "' has ", model.nq(), " moving joints");
  }
  for (int i = 0; i < model.nq(); ++i) {
    if (!std::isfinite(values[i])) {
      throw error(Code::kInvalidJointVector, what, "[", i, "] (joint '", model.jointName(i), "') is ", values[i],
                  ", not a finite number");
    }
  }
}

void checkWithinLimits(const model::Model& model, const Eigen::VectorXd& q, const char* what) {
  for (int i = 0; i < model.nq(); ++i) {
    const model::JointLimits& limits = model.limits(i);
    if (q[i] < limits.lower || q[i] > limits.upper) {
      throw error(Code::kInvalidJointVector, what, "[", i, "] (joint '", model.jointName(i), "') is ", q[i],
                  ", outside the joint's limits [", limits.lower, ", ", limits.upper, "]");
    }
  }
}

ServoGains chooseGains(const model::Model& model, const PlantConfig& config) {
  const double substep = config.dt / config.substeps;
  if (!(std::isfinite(config.servo_bandwidth) && config.servo_bandwidth >= 0)) {
    throw error(Code::kInvalidGains, "PlantConfig.servo_bandwidth is ", config.servo_bandwidth,
                " rad/s; it must be zero (default) or positive");
  }
  const bool given = config.gains.kp.size() != 0 || config.gains.kd.size() != 0;
  if (!given) {
    const double bandwidth = config.servo_bandwidth > 0 ? config.servo_bandwidth : kDefaultServoBandwidth;
    // Far inside the stability bound (servo.hpp) even where a joint moves its largest inertia.
    return defaultServoGains(model, std::min(bandwidth, 0.5 / substep));
  }
  const auto check = [&](const Eigen::VectorXd& gains, const char* what, bool zero_allowed) {
    if (gains.size() != model.nq()) {
      throw error(Code::kInvalidGains, what, " has ", gains.size(), " values but model '", model.name(), "' has ",
                  model.nq(), " moving joints");
    }
    for (int i = 0; i < model.nq(); ++i) {
      if (!(std::isfinite(gains[i]) && (gains[i] > 0 || (zero_allowed && gains[i] == 0)))) {
        throw error(Code::kInvalidGains, what, "[", i, "] (joint '", model.jointName(i), "') is ", gains[i],
                    zero_allowed ? "; it must be zero or positive" : "; the servo needs a positive damping gain");
      }
    }
  };
  check(config.gains.kp, "PlantConfig.gains.kp", true);
  check(config.gains.kd, "PlantConfig.gains.kd", false);
  return config.gains;
}

// 0, or the nearest limit where 0 lies outside the joint's range.
Eigen::VectorXd defaultConfiguration(const model::Model& model) {
  return Eigen::VectorXd::Zero(model.nq()).cwiseMax(model.lowerLimits()).cwiseMin(model.upperLimits());
}

// The configuration the world is built in: mid-range, 0 where a limit is infinite.
Eigen::VectorXd referenceConfiguration(const model::Model& model) {
  Eigen::VectorXd reference = Eigen::VectorXd::Zero(model.nq());
  for (int i = 0; i < model.nq(); ++i) {
    const model::JointLimits& limits = model.limits(i);
    if (std::isfinite(limits.lower) && std::isfinite(limits.upper)) reference[i] = 0.5 * (limits.lower + limits.upper);
  }
  return reference;
}

// ---- Bodies: moving links with their fixed children merged ------------------------------------

struct Body {
  int link = -1;                  // the frame that owns the body (moved by a joint, or a sensor link)
  std::vector<int> merged;        // frames fixed to it, `link` first
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();          // link frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();      // about com, link axes
};

struct BodyLayout {
  std::vector<int> body_of_frame;  // -1: static, fixed to the root
  std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>> in_body_link;  // frame -> its body's link
  std::vector<Body> bodies;
};

BodyLayout layBodies(const model::Model& model, const std::vector<int>& sensor_of_frame) {
  BodyLayout layout;
  layout.body_of_frame.assign(model.nframes(), -1);
  layout.in_body_link.assign(model.nframes(), Eigen::Isometry3d::Identity());
  for (int f = 1; f < model.nframes(); ++f) {
    const model::Frame& link = model.frame(f);
    const bool own_body = link.joint_type != JointType::kFixed || sensor_of_frame[f] >= 0;
    if (own_body) {
      layout.body_of_frame[f] = static_cast<int>(layout.bodies.size());
      layout.bodies.push_back(Body{f, {f}, 0.0, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Zero()});
    } else {
      layout.body_of_frame[f] = layout.body_of_frame[link.parent];
      layout.in_body_link[f] = layout.in_body_link[link.parent] * link.origin;
      if (layout.body_of_frame[f] >= 0) layout.bodies[layout.body_of_frame[f]].merged.push_back(f);
    }
  }
  // Lumped mass properties (parallel-axis theorem), in the axes of each body's link.
  for (Body& body : layout.bodies) {
    for (const int f : body.merged) {
      const model::Frame& link = model.frame(f);
      if (!link.has_inertial) continue;
      if (!(link.inertial.mass >= 0)) {
        throw error(Code::kInvalidMass, model.source(), ": link '", link.name, "' has mass ", link.inertial.mass,
                    " kg; a mass cannot be negative");
      }
      body.mass += link.inertial.mass;
      body.com += link.inertial.mass * (layout.in_body_link[f] * link.inertial.com.translation());
    }
    const model::Frame& owner = model.frame(body.link);
    if (!(body.mass > 0)) {
      throw error(Code::kInvalidMass, model.source(), ": link '", owner.name, "' moves (joint '", owner.joint_name,
                  "') but has mass ", body.mass, " kg", body.merged.size() > 1 ? " with its fixed links" : "",
                  "; a moving link needs a positive mass");
    }
    body.com /= body.mass;
    for (const int f : body.merged) {
      const model::Frame& link = model.frame(f);
      if (!link.has_inertial) continue;
      const Eigen::Isometry3d inertia_frame = layout.in_body_link[f] * link.inertial.com;
      const Eigen::Matrix3d rotation = inertia_frame.linear();
      const Eigen::Vector3d d = inertia_frame.translation() - body.com;
      body.inertia += rotation * link.inertial.inertia * rotation.transpose() +
                      link.inertial.mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
    }
    const Eigen::Vector3d eigenvalues = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(body.inertia).eigenvalues();
    if (!body.inertia.allFinite() || !(eigenvalues.minCoeff() > 0)) {
      throw error(Code::kInvalidInertia, model.source(), ": link '", owner.name, "' moves (joint '",
                  owner.joint_name, "') but its inertia", body.merged.size() > 1 ? " with its fixed links" : "",
                  " is not positive definite (principal moments ", text(eigenvalues),
                  " kg m^2); a moving link needs every principal moment positive");
    }
  }
  return layout;
}

std::vector<int> sensorOfFrame(const model::Model& model, const std::vector<SensorConfig>& sensors) {
  std::vector<int> sensor_of_frame(model.nframes(), -1);
  for (size_t s = 0; s < sensors.size(); ++s) {
    const SensorConfig& sensor = sensors[s];
    if (!model.hasFrame(sensor.link)) {
      std::string links;
      for (int f = 0; f < model.nframes(); ++f) links += (f ? ", " : "") + model.frame(f).name;
      throw error(Code::kUnknownLink, "sensor on link '", sensor.link, "': model '", model.name(),
                  "' has no such link (links: ", links, ")");
    }
    const int f = model.frameIndex(sensor.link);
    const model::Frame& link = model.frame(f);
    if (link.parent < 0 || link.joint_type != JointType::kFixed) {
      throw error(Code::kInvalidSensor, "sensor on link '", sensor.link, "': a sensor needs a link fixed to the link ",
                  "before it, but ", link.parent < 0 ? "it is the root" : "its joint '" + link.joint_name + "' moves");
    }
    if (sensor_of_frame[f] >= 0) throw error(Code::kInvalidSensor, "sensor on link '", sensor.link, "' given twice");
    const auto check_noise = [&](double value, const char* what, const char* unit) {
      if (!(std::isfinite(value) && value >= 0)) {
        throw error(Code::kInvalidSensor, "sensor on link '", sensor.link, "': ", what, " is ", value, " ", unit,
                    "; it must be zero or positive");
      }
    };
    check_noise(sensor.force_noise, "force_noise", "N");
    check_noise(sensor.torque_noise, "torque_noise", "N m");
    if (!sensor.force_bias.allFinite() || !sensor.torque_bias.allFinite()) {
      throw error(Code::kInvalidSensor, "sensor on link '", sensor.link, "': its bias is not finite");
    }
    sensor_of_frame[f] = static_cast<int>(s);
  }
  return sensor_of_frame;
}

// ---- ODE conversions ----------------------------------------------------------------------------

void toOde(const Eigen::Matrix3d& m, dMatrix3 r) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r[4 * i + j] = m(i, j);
    r[4 * i + 3] = 0.0;
  }
}

Eigen::Matrix3d fromOde(const dReal* r) {
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m(i, j) = r[4 * i + j];
  }
  return m;
}

Eigen::Vector3d vector(const dReal* v) { return Eigen::Vector3d(v[0], v[1], v[2]); }

void placeGeom(dGeomID geom, const Eigen::Isometry3d& pose) {
  dMatrix3 rotation;
  toOde(pose.linear(), rotation);
  dGeomSetPosition(geom, pose.translation().x(), pose.translation().y(), pose.translation().z());
  dGeomSetRotation(geom, rotation);
}

void placeBody(dBodyID body, const Eigen::Isometry3d& pose) {
  dMatrix3 rotation;
  toOde(pose.linear(), rotation);
  dBodySetPosition(body, pose.translation().x(), pose.translation().y(), pose.translation().z());
  dBodySetRotation(body, rotation);
  dBodySetLinearVel(body, 0, 0, 0);
  dBodySetAngularVel(body, 0, 0, 0);
}

Eigen::Isometry3d bodyPose(dBodyID body) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = fromOde(dBodyGetRotation(body));
  pose.translation() = vector(dBodyGetPosition(body));
  return pose;
}

// The softer of the two sides' materials; a robot link has none, and two links meet with the default.
const ContactMaterial& contactMaterial(const ContactMaterial* a, const ContactMaterial* b) {
  static const ContactMaterial link_on_link;
  if (!a || !b) return a ? *a : b ? *b : link_on_link;
  return a->stiffness <= b->stiffness ? *a : *b;
}

// Soft contact from a spring-damper, for one substep h (ODE manual, "Soft constraint and CFM").
void setSurface(dSurfaceParameters& surface, const ContactMaterial& material, double h) {
  surface.mode = dContactSoftERP | dContactSoftCFM | dContactApprox1;
  surface.mu = material.friction;
  surface.soft_erp = h * material.stiffness / (h * material.stiffness + material.damping);
  surface.soft_cfm = 1.0 / (h * material.stiffness + material.damping);
}

}  // namespace

// ---- The world ----------------------------------------------------------------------------------

struct Plant::World {
  // What a geom belongs to (dGeomSetData holds its index in `geoms`).
  struct GeomInfo {
    ContactSide side;
    const ContactMaterial* material = nullptr;  // environment objects only
    int sensor = -1;
    bool is_static = false;
    int body = -1;  // robot links: the layout body, -1 for links fixed to the root
  };
  // A joint is an ODE hinge or slider, which also holds the joint's stops, and a motor beside it
  // that is the servo (ODE applies a hinge's own motor as a full-force kick at a stop).
  struct Servo {
    dJointID joint = nullptr;
    dJointID motor = nullptr;
    bool prismatic = false;
    double reference = 0.0;  // q at which the joint was built (ODE's zero)
    double relative = 0.0;   // unwrapped q - reference
    std::vector<int> moved;  // the layout bodies the joint moves: its link's and every one beyond it
  };
  struct Sensor {
    dJointID joint = nullptr;
    dBodyID body = nullptr;
    Eigen::Vector3d link_in_body = Eigen::Vector3d::Zero();  // sensor origin in body coordinates (-com)
  };

  World(const model::Model& model_in, const PlantConfig& config_in);
  ~World();

  void destroy();
  void build();
  void checkStartIsClear();
  std::string staticObjectLabel(int object) const;
  void buildRobot();
  void buildEnvironment();
  void placeRobotBodies();
  void placeAtStart();
  void allocateStepMemory();
  void addGeom(dGeomID geom, const GeomInfo& info, dSpaceID space);
  const GeomInfo& infoOf(dGeomID geom) const { return geoms[reinterpret_cast<std::intptr_t>(dGeomGetData(geom))]; }
  void readJoints();
  bool holdWithinLimits();
  void moveSubtree(const Servo& servo, double displacement, double rate_change);
  void applyServos();
  void collide();
  static void nearCallback(void* data, dGeomID a, dGeomID b);
  void excludeSelfCollisions();
  char& selfCollisionOff(int body_a, int body_b) {
    const size_t side = layout.bodies.size() + 1;  // body -1, the static links, is row 0
    return self_collision_off[(body_a + 1) * side + (body_b + 1)];
  }
  void addContacts(dGeomID a, dGeomID b);
  void readOutputs();
  const State& advance();

  model::Model model;
  PlantConfig config;
  double h;  // substep, s
  ServoGains gains;
  Eigen::VectorXd initial_q;
  std::vector<int> sensor_of_frame;
  BodyLayout layout;
  std::vector<std::string> object_names;

  // ODE
  dWorldID world = nullptr;
  dSpaceID robot_space = nullptr;
  dSpaceID environment_space = nullptr;
  dJointGroupID contact_group = nullptr;
  std::vector<dBodyID> bodies;         // per layout body
  std::vector<dBodyID> object_bodies;  // per free object
  std::vector<Servo> servos;           // per joint
  std::vector<Sensor> sensors;         // per sensor
  std::vector<GeomInfo> geoms;
  std::vector<char> self_collision_off;  // per pair of bodies
  std::vector<dJointFeedback> motor_feedback;    // per joint
  std::vector<dJointFeedback> sensor_feedback;   // per sensor
  std::vector<dJointFeedback> contact_feedback;  // per contact of the current substep
  std::vector<char> contact_reversed;            // side a is body 2 of the contact joint
  dContactGeom pair_contacts[kMaxContactsPerPair];

  // Servo and output state
  model::Data data;
  Eigen::VectorXd velocity_feedforward;
  Eigen::VectorXd gravity_torque;
  std::uint64_t steps_since_command = 0;
  std::uint64_t watchdog_steps = 0;  // steps without a command before the hold; 0: never
  std::mt19937_64 rng;
  std::normal_distribution<double> normal{0.0, 1.0};
  State state;
};

Plant::World::World(const model::Model& model_in, const PlantConfig& config_in)
    : model(model_in), config(config_in), data(model) {
  checkSettings(config);
  h = config.dt / config.substeps;
  gains = chooseGains(model, config);
  initial_q = config.initial_q.size() == 0 ? defaultConfiguration(model) : config.initial_q;
  checkJointVector(model, initial_q, "PlantConfig.initial_q");
  checkWithinLimits(model, initial_q, "PlantConfig.initial_q");
  sensor_of_frame = sensorOfFrame(model, config.sensors);
  checkGeometry(model);
  layout = layBodies(model, sensor_of_frame);
  object_names = checkScene(config.environment);
  rng.seed(config.noise_seed);
  // Rounded so that a timeout that is a whole number of steps is not cut short by rounding.
  watchdog_steps = static_cast<std::uint64_t>(std::ceil(config.watchdog_timeout / config.dt - 1e-9));
  try {
    build();
  } catch (...) {  // a half-built world has no destructor to run
    destroy();
    throw;
  }
}

Plant::World::~World() { destroy(); }

void Plant::World::destroy() {
  if (contact_group) dJointGroupDestroy(contact_group);
  if (robot_space) dSpaceDestroy(robot_space);
  if (environment_space) dSpaceDestroy(environment_space);
  if (world) dWorldDestroy(world);
  contact_group = nullptr;
  robot_space = environment_space = nullptr;
  world = nullptr;
}

void Plant::World::build() {
  initOde();
  world = dWorldCreate();
  dWorldSetGravity(world, config.gravity.x(), config.gravity.y(), config.gravity.z());
  robot_space = dSimpleSpaceCreate(nullptr);
  environment_space = dSimpleSpaceCreate(nullptr);
  contact_group = dJointGroupCreate(0);
  const int nq = model.nq();
  motor_feedback.resize(nq);
  sensor_feedback.resize(config.sensors.size());
  contact_feedback.resize(config.max_contacts);
  contact_reversed.resize(config.max_contacts);
  buildRobot();
  buildEnvironment();
  placeAtStart();
  checkStartIsClear();
  if (config.self_collision) excludeSelfCollisions();

  velocity_feedforward = Eigen::VectorXd::Zero(nq);
  gravity_torque = Eigen::VectorXd::Zero(nq);
  state.q = initial_q;
  state.velocity = Eigen::VectorXd::Zero(nq);
  state.torque = Eigen::VectorXd::Zero(nq);
  state.setpoint = initial_q;
  state.sensors.resize(config.sensors.size());
  for (size_t s = 0; s < config.sensors.size(); ++s) state.sensors[s].link = config.sensors[s].link;
  state.contacts.reserve(config.max_contacts);
  state.objects.resize(config.environment.free_objects.size());
  const size_t first_free_object = object_names.size() - state.objects.size();  // they come last
  for (size_t o = 0; o < state.objects.size(); ++o) state.objects[o].name = object_names[first_free_object + o];
  allocateStepMemory();
  readJoints();
  readOutputs();
}

// ODE allocates its working memory in a step and its contact joints in the contact group's arena,
// and keeps both. So take one step here, with room for max_contacts more contacts, and start again:
// step() then never allocates.
void Plant::World::allocateStepMemory() {
  const double rows = 6.0 * (bodies.size() + object_bodies.size()) + 3.0 * config.max_contacts;
  dWorldStepReserveInfo reserve{sizeof(dWorldStepReserveInfo), 1.2f,
                                static_cast<unsigned>(std::min(3 * 8 * rows * rows, 256e6))};
  dWorldSetStepMemoryReservationPolicy(world, &reserve);
  dContact blank{};
  for (int c = 0; c < config.max_contacts; ++c) dJointCreateContact(world, contact_group, &blank);
  dJointGroupEmpty(contact_group);
  applyServos();
  collide();
  dWorldStep(world, h);
  placeAtStart();
  state.contacts.clear();
  state.dropped_contacts = 0;
  for (SensorReading& reading : state.sensors) reading.contact = false;
  std::fill(motor_feedback.begin(), motor_feedback.end(), dJointFeedback{});
  std::fill(sensor_feedback.begin(), sensor_feedback.end(), dJointFeedback{});
}

void Plant::World::addGeom(dGeomID geom, const GeomInfo& info, dSpaceID space) {
  dGeomSetData(geom, reinterpret_cast<void*>(static_cast<std::intptr_t>(geoms.size())));
  geoms.push_back(info);
  dSpaceAdd(space, geom);
}

void Plant::World::buildRobot() {
  // Bodies and joints at the reference configuration, where each joint's ODE zero lies.
  const Eigen::VectorXd reference = referenceConfiguration(model);
  model::forwardKinematics(model, data, reference);
  bodies.resize(layout.bodies.size());
  for (size_t b = 0; b < layout.bodies.size(); ++b) {
    const Body& body = layout.bodies[b];
    bodies[b] = dBodyCreate(world);
    dMass mass;
    dMassSetParameters(&mass, body.mass, 0, 0, 0, body.inertia(0, 0), body.inertia(1, 1), body.inertia(2, 2),
                       body.inertia(0, 1), body.inertia(0, 2), body.inertia(1, 2));
    dBodySetMass(bodies[b], &mass);
  }
  placeRobotBodies();
  const auto body_of = [&](int frame) {
    return layout.body_of_frame[frame] >= 0 ? bodies[layout.body_of_frame[frame]] : dBodyID(nullptr);
  };

  servos.resize(model.nq());
  for (int i = 0; i < model.nq(); ++i) {
    const int f = model.jointFrame(i);
    const model::Frame& link = model.frame(f);
    const Eigen::Isometry3d joint_frame = data.oMf[link.parent] * link.origin;
    const Eigen::Vector3d axis = joint_frame.linear() * link.axis;
    Servo& servo = servos[i];
    servo.prismatic = link.joint_type == JointType::kPrismatic;
    servo.reference = reference[i];
    const model::JointLimits& limits = model.limits(i);
    const double lower = limits.lower - reference[i];
    const double upper = limits.upper - reference[i];
    if (servo.prismatic) {
      servo.joint = dJointCreateSlider(world, nullptr);
      dJointAttach(servo.joint, body_of(f), body_of(link.parent));
      dJointSetSliderAxis(servo.joint, axis.x(), axis.y(), axis.z());
      if (std::isfinite(lower) && std::isfinite(upper)) {
        dJointSetSliderParam(servo.joint, dParamHiStop, upper);
        dJointSetSliderParam(servo.joint, dParamLoStop, lower);
      }
      servo.motor = dJointCreateLMotor(world, nullptr);
      dJointAttach(servo.motor, body_of(f), body_of(link.parent));
      dJointSetLMotorNumAxes(servo.motor, 1);
      dJointSetLMotorAxis(servo.motor, 0, 1, axis.x(), axis.y(), axis.z());
    } else {
      servo.joint = dJointCreateHinge(world, nullptr);
      dJointAttach(servo.joint, body_of(f), body_of(link.parent));
      const Eigen::Vector3d anchor = joint_frame.translation();
      dJointSetHingeAnchor(servo.joint, anchor.x(), anchor.y(), anchor.z());
      dJointSetHingeAxis(servo.joint, axis.x(), axis.y(), axis.z());
      if (lower >= -kPi && upper <= kPi) {
        dJointSetHingeParam(servo.joint, dParamHiStop, upper);
        dJointSetHingeParam(servo.joint, dParamLoStop, lower);
      }
      servo.motor = dJointCreateAMotor(world, nullptr);
      dJointAttach(servo.motor, body_of(f), body_of(link.parent));
      dJointSetAMotorMode(servo.motor, dAMotorUser);
      dJointSetAMotorNumAxes(servo.motor, 1);
      dJointSetAMotorAxis(servo.motor, 0, 1, axis.x(), axis.y(), axis.z());
    }
    dJointSetFeedback(servo.motor, &motor_feedback[i]);
    for (size_t b = 0; b < layout.bodies.size(); ++b) {
      const std::vector<int>& support = model.supportOf(layout.bodies[b].link);
      if (std::find(support.begin(), support.end(), f) != support.end()) servo.moved.push_back(static_cast<int>(b));
    }
  }

  sensors.resize(config.sensors.size());
  for (int f = 0; f < model.nframes(); ++f) {
    const int s = sensor_of_frame[f];
    if (s < 0) continue;
    Sensor& sensor = sensors[s];
    sensor.body = body_of(f);
    sensor.link_in_body = -layout.bodies[layout.body_of_frame[f]].com;
    sensor.joint = dJointCreateFixed(world, nullptr);
    dJointAttach(sensor.joint, sensor.body, body_of(model.frame(f).parent));
    dJointSetFixed(sensor.joint);
    dJointSetFeedback(sensor.joint, &sensor_feedback[s]);
  }

  for (int f = 0; f < model.nframes(); ++f) {
    const model::Frame& link = model.frame(f);
    const int b = layout.body_of_frame[f];
    for (const model::CollisionShape& shape : link.collisions) {
      dGeomID geom = nullptr;
      switch (shape.type) {
        case model::CollisionShape::Type::kBox:
          geom = dCreateBox(nullptr, shape.box_size.x(), shape.box_size.y(), shape.box_size.z());
          break;
        case model::CollisionShape::Type::kCylinder:
          geom = dCreateCylinder(nullptr, shape.radius, shape.length);
          break;
        case model::CollisionShape::Type::kSphere:
          geom = dCreateSphere(nullptr, shape.radius);
          break;
        case model::CollisionShape::Type::kMesh:
          continue;  // meshes are not loaded: such a link does not collide
      }
      addGeom(geom, GeomInfo{ContactSide{f, -1}, nullptr, sensor_of_frame[f], b < 0, b}, robot_space);
      if (b < 0) {
        placeGeom(geom, data.oMf[f] * shape.origin);
      } else {
        dGeomSetBody(geom, bodies[b]);
        const Eigen::Isometry3d offset =
            Eigen::Translation3d(-layout.bodies[b].com) * layout.in_body_link[f] * shape.origin;
        dMatrix3 rotation;
        toOde(offset.linear(), rotation);
        dGeomSetOffsetPosition(geom, offset.translation().x(), offset.translation().y(), offset.translation().z());
        dGeomSetOffsetRotation(geom, rotation);
      }
    }
  }
}

// Every robot body where the last forwardKinematics put its link.
void Plant::World::placeRobotBodies() {
  for (size_t b = 0; b < layout.bodies.size(); ++b) {
    placeBody(bodies[b], data.oMf[layout.bodies[b].link] * Eigen::Translation3d(layout.bodies[b].com));
  }
}

// The robot at rest at initial_q and every free object at rest where the config puts it.
void Plant::World::placeAtStart() {
  model::forwardKinematics(model, data, initial_q);
  placeRobotBodies();
  for (size_t o = 0; o < object_bodies.size(); ++o) placeBody(object_bodies[o], config.environment.free_objects[o].pose);
  for (int i = 0; i < model.nq(); ++i) servos[i].relative = initial_q[i] - servos[i].reference;
}

// Refuses a robot that starts inside a static environment object, naming the deepest intersection;
// resting on one (a fingertip on a surface it is to press) is allowed. Links fixed to the root never
// collide with static objects, and a free object the robot overlaps is pushed away (a grasp that
// starts with a squeeze).
void Plant::World::checkStartIsClear() {
  double deepest = 0.0;
  dGeomID deepest_link = nullptr, deepest_object = nullptr;
  for (int i = 0; i < dSpaceGetNumGeoms(robot_space); ++i) {
    const dGeomID link = dSpaceGetGeom(robot_space, i);
    for (int j = 0; j < dSpaceGetNumGeoms(environment_space); ++j) {
      const dGeomID object = dSpaceGetGeom(environment_space, j);
      if (infoOf(link).is_static || !infoOf(object).is_static) continue;
      const int found = dCollide(link, object, kMaxContactsPerPair, pair_contacts, sizeof(dContactGeom));
      for (int k = 0; k < found; ++k) {
        if (pair_contacts[k].depth <= deepest) continue;
        deepest = pair_contacts[k].depth;
        deepest_link = link;
        deepest_object = object;
      }
    }
  }
  if (deepest > kRestingDepth) {
    throw error(Code::kStartsInCollision, staticObjectLabel(infoOf(deepest_object).side.object), " intersects link '",
                model.frame(infoOf(deepest_link).side.frame).name, "' at the start pose (initial_q), ", deepest * 1e3,
                " mm deep; a link may only rest on an object at the start (at most ", kRestingDepth * 1e3,
                " mm deep)");
  }
}

// "environment plane 'wall'" for a static object: they are numbered planes, boxes, then spheres.
std::string Plant::World::staticObjectLabel(int object) const {
  const size_t planes = config.environment.planes.size(), boxes = config.environment.boxes.size();
  const size_t index = static_cast<size_t>(object);
  return label(index < planes ? "plane" : index < planes + boxes ? "box" : "sphere", object_names[object]);
}

// Links joined by a joint overlap at the joint, and links that touch where the robot starts (a
// finger's base on the palm) touch by design: neither pair collides. "Touch" is generous: bounding
// boxes within kTouchMargin, so that a link resting exactly on another one is found.
void Plant::World::excludeSelfCollisions() {
  const size_t count = layout.bodies.size() + 1;
  self_collision_off.assign(count * count, 0);
  const auto exclude = [&](int a, int b) { selfCollisionOff(a, b) = selfCollisionOff(b, a) = 1; };
  for (size_t b = 0; b < layout.bodies.size(); ++b) {
    exclude(static_cast<int>(b), layout.body_of_frame[model.frame(layout.bodies[b].link).parent]);
  }
  const int geom_count = dSpaceGetNumGeoms(robot_space);
  for (int i = 0; i < geom_count; ++i) {
    const dGeomID a = dSpaceGetGeom(robot_space, i);
    dReal box_a[6];
    dGeomGetAABB(a, box_a);
    for (int j = i + 1; j < geom_count; ++j) {
      const dGeomID b = dSpaceGetGeom(robot_space, j);
      dReal box_b[6];
      dGeomGetAABB(b, box_b);
      bool near = true;
      for (int axis = 0; axis < 3; ++axis) {
        near = near && box_a[2 * axis] <= box_b[2 * axis + 1] + kTouchMargin &&
               box_b[2 * axis] <= box_a[2 * axis + 1] + kTouchMargin;
      }
      if (near) {
        exclude(infoOf(a).body, infoOf(b).body);
      }
    }
  }
}

void Plant::World::buildEnvironment() {
  const Scene& environment = config.environment;
  int object = 0;
  const auto add_static = [&](dGeomID geom, const ContactMaterial& material) {
    addGeom(geom, GeomInfo{ContactSide{-1, object++}, &material, -1, true}, environment_space);
  };
  for (const PlaneObject& plane : environment.planes) {
    add_static(dCreatePlane(nullptr, plane.normal.x(), plane.normal.y(), plane.normal.z(), plane.offset),
               plane.material);
  }
  for (const BoxObject& box : environment.boxes) {
    const dGeomID geom = dCreateBox(nullptr, box.size.x(), box.size.y(), box.size.z());
    placeGeom(geom, box.pose);
    add_static(geom, box.material);
  }
  for (const SphereObject& sphere : environment.spheres) {
    const dGeomID geom = dCreateSphere(nullptr, sphere.radius);
    dGeomSetPosition(geom, sphere.center.x(), sphere.center.y(), sphere.center.z());
    add_static(geom, sphere.material);
  }
  for (const FreeObject& free_object : environment.free_objects) {
    const dBodyID body = dBodyCreate(world);
    dMass mass;
    dGeomID geom = nullptr;
    if (free_object.shape == FreeObject::Shape::kBox) {
      const Eigen::Vector3d& size = free_object.box_size;
      dMassSetBoxTotal(&mass, free_object.mass, size.x(), size.y(), size.z());
      geom = dCreateBox(nullptr, size.x(), size.y(), size.z());
    } else {
      dMassSetCylinderTotal(&mass, free_object.mass, 3, free_object.radius, free_object.length);
      geom = dCreateCylinder(nullptr, free_object.radius, free_object.length);
    }
    dBodySetMass(body, &mass);
    dGeomSetBody(geom, body);
    object_bodies.push_back(body);
    addGeom(geom, GeomInfo{ContactSide{-1, object++}, &free_object.material, -1, false}, environment_space);
  }
}

void Plant::World::readJoints() {
  for (int i = 0; i < model.nq(); ++i) {
    Servo& servo = servos[i];
    if (servo.prismatic) {
      servo.relative = dJointGetSliderPosition(servo.joint);
      state.velocity[i] = dJointGetSliderPositionRate(servo.joint);
    } else {
      const double angle = dJointGetHingeAngle(servo.joint);
      servo.relative += std::remainder(angle - servo.relative, 2.0 * kPi);
      state.velocity[i] = dJointGetHingeAngleRate(servo.joint);
    }
    state.q[i] = servo.reference + servo.relative;
  }
}

// Puts every joint past a position limit back on it and slows every joint past its velocity limit, or
// moving out of a limit, to within it (see the top of the file). Returns whether it moved anything.
bool Plant::World::holdWithinLimits() {
  bool changed = false;
  for (int i = 0; i < model.nq(); ++i) {
    const model::JointLimits& limits = model.limits(i);
    const double q = state.q[i], rate = state.velocity[i];
    const double past = q > limits.upper ? q - limits.upper : q < limits.lower ? q - limits.lower : 0.0;
    double allowed = std::clamp(rate, -limits.velocity, limits.velocity);
    if (past > 0) allowed = std::min(allowed, 0.0);
    if (past < 0) allowed = std::max(allowed, 0.0);
    if (past == 0 && allowed == rate) continue;
    moveSubtree(servos[i], -past, allowed - rate);
    servos[i].relative -= past;
    changed = true;
  }
  return changed;
}

// Turns (slides) the bodies a joint moves by `displacement` about (along) its axis and adds `rate_change`
// to their motion about (along) it: the joint's q and q̇ change by these, every other joint's stay.
void Plant::World::moveSubtree(const Servo& servo, double displacement, double rate_change) {
  dVector3 axis_ode, anchor_ode = {0, 0, 0};
  if (servo.prismatic) {
    dJointGetSliderAxis(servo.joint, axis_ode);
  } else {
    dJointGetHingeAxis(servo.joint, axis_ode);
    dJointGetHingeAnchor(servo.joint, anchor_ode);
  }
  const Eigen::Vector3d axis = vector(axis_ode), anchor = vector(anchor_ode);
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(servo.prismatic ? 0.0 : displacement, axis).toRotationMatrix();
  for (const int b : servo.moved) {
    const dBodyID body = bodies[b];
    Eigen::Vector3d position = vector(dBodyGetPosition(body));
    Eigen::Vector3d linear = vector(dBodyGetLinearVel(body)), angular = vector(dBodyGetAngularVel(body));
    if (servo.prismatic) {
      position += displacement * axis;
      linear += rate_change * axis;
    } else {
      position = anchor + turn * (position - anchor);
      dMatrix3 rotation;
      toOde(turn * fromOde(dBodyGetRotation(body)), rotation);
      dBodySetRotation(body, rotation);
      angular += rate_change * axis;
      linear += rate_change * axis.cross(position - anchor);
    }
    dBodySetPosition(body, position.x(), position.y(), position.z());
    dBodySetLinearVel(body, linear.x(), linear.y(), linear.z());
    dBodySetAngularVel(body, angular.x(), angular.y(), angular.z());
  }
}

void Plant::World::applyServos() {
  if (config.gravity_compensation) {
    model::forwardKinematics(model, data, state.q);
    gravityTorques(model, data, config.gravity, gravity_torque);
  }
  for (int i = 0; i < model.nq(); ++i) {
    const double velocity_limit = model.limits(i).velocity;
    // The motor is the servo's damper, λ = kd (v_ref - q̇') with CFM = 1 / kd (servo.hpp).
    const double reference_velocity =
        std::clamp(velocity_feedforward[i] + gains.kp[i] / gains.kd[i] * (state.setpoint[i] - state.q[i]),
                   -velocity_limit, velocity_limit);
    const double force_limit = std::max(0.0, model.limits(i).effort - std::abs(gravity_torque[i]));
    // A joint that has reached its velocity limit (driven by the links around it, or cruising) is
    // held to v_ref by a rigid motor: the servo brakes it with up to its effort limit.
    const bool at_velocity_limit = std::abs(state.velocity[i]) >= velocity_limit;
    const double cfm = at_velocity_limit ? 0.0 : 1.0 / gains.kd[i];
    // ODE factorises an unbounded motor row together with the joints, but adds a bounded one row by
    // row, which costs the 15-joint robot a third of its speed. So the bound is set only when the
    // servo comes near it (kd (v_ref - q̇) bounds the damper's torque unless a collision jolts the
    // joint within the substep).
    const double predicted = gains.kd[i] * (reference_velocity - state.velocity[i]);
    const bool far_from_bound = !at_velocity_limit && std::abs(predicted) < kUnboundedMotorShare * force_limit;
    const double motor_bound = far_from_bound ? dInfinity : force_limit;
    const Servo& servo = servos[i];
    if (servo.prismatic) {
      dJointSetLMotorParam(servo.motor, dParamVel, reference_velocity);
      dJointSetLMotorParam(servo.motor, dParamFMax, motor_bound);
      dJointSetLMotorParam(servo.motor, dParamCFM, cfm);
      dJointAddSliderForce(servo.joint, gravity_torque[i]);
    } else {
      dJointSetAMotorParam(servo.motor, dParamVel, reference_velocity);
      dJointSetAMotorParam(servo.motor, dParamFMax, motor_bound);
      dJointSetAMotorParam(servo.motor, dParamCFM, cfm);
      dJointAddHingeTorque(servo.joint, gravity_torque[i]);
    }
  }
}

void Plant::World::nearCallback(void* data, dGeomID a, dGeomID b) {
  static_cast<World*>(data)->addContacts(a, b);
}

void Plant::World::addContacts(dGeomID a, dGeomID b) {
  const GeomInfo* info_a = &infoOf(a);
  const GeomInfo* info_b = &infoOf(b);
  if (info_a->is_static && info_b->is_static) return;
  // The robot is side a.
  if (info_b->side.frame >= 0 && info_a->side.frame < 0) {
    std::swap(a, b);
    std::swap(info_a, info_b);
  }
  dBodyID body_a = dGeomGetBody(a);
  dBodyID body_b = dGeomGetBody(b);
  if (body_a == body_b) return;
  if (info_b->side.frame >= 0 && selfCollisionOff(info_a->body, info_b->body)) return;
  // ODE wants the body first: a static side a (a robot base link, a plane) goes second.
  const bool reversed = body_a == nullptr;
  if (reversed) std::swap(body_a, body_b);
  const int found = dCollide(a, b, kMaxContactsPerPair, pair_contacts, sizeof(dContactGeom));
  const ContactMaterial& material = contactMaterial(info_a->material, info_b->material);
  for (int k = 0; k < found; ++k) {
    const int index = static_cast<int>(state.contacts.size());
    if (index >= config.max_contacts) {
      state.dropped_contacts += static_cast<std::uint64_t>(found - k);
      return;
    }
    dContact contact{};
    contact.geom = pair_contacts[k];
    if (reversed) {
      std::swap(contact.geom.g1, contact.geom.g2);
      for (int j = 0; j < 3; ++j) contact.geom.normal[j] = -contact.geom.normal[j];
    }
    setSurface(contact.surface, material, h);
    const dJointID joint = dJointCreateContact(world, contact_group, &contact);
    dJointAttach(joint, body_a, body_b);
    dJointSetFeedback(joint, &contact_feedback[index]);
    contact_reversed[index] = reversed;
    Contact& out = state.contacts.emplace_back();
    out.a = info_a->side;
    out.b = info_b->side;
    out.position = vector(pair_contacts[k].pos);
    out.normal = vector(pair_contacts[k].normal);
    out.depth = pair_contacts[k].depth;
    if (info_a->sensor >= 0) state.sensors[info_a->sensor].contact = true;
    if (info_b->sensor >= 0) state.sensors[info_b->sensor].contact = true;
  }
}

void Plant::World::collide() {
  dJointGroupEmpty(contact_group);
  state.contacts.clear();
  dSpaceCollide2(reinterpret_cast<dGeomID>(robot_space), reinterpret_cast<dGeomID>(environment_space), this,
                 &nearCallback);
  if (!object_bodies.empty()) dSpaceCollide(environment_space, this, &nearCallback);
  if (config.self_collision) dSpaceCollide(robot_space, this, &nearCallback);
}

// After readJoints (the angle is unwrapped once per substep: a second unwrap can change q by a bit).
void Plant::World::readOutputs() {
  for (int i = 0; i < model.nq(); ++i) {
    // The motor's constraint force is a pure torque (force) along the axis on the link it moves.
    const dJointFeedback& feedback = motor_feedback[i];
    dVector3 axis;
    if (servos[i].prismatic) {
      dJointGetLMotorAxis(servos[i].motor, 0, axis);
    } else {
      dJointGetAMotorAxis(servos[i].motor, 0, axis);
    }
    const double motor = vector(axis).dot(vector(servos[i].prismatic ? feedback.f1 : feedback.t1));
    state.torque[i] = motor + gravity_torque[i];
  }
  for (size_t s = 0; s < sensors.size(); ++s) {
    const Sensor& sensor = sensors[s];
    const SensorConfig& sensor_config = config.sensors[s];
    const dJointFeedback& feedback = sensor_feedback[s];
    const Eigen::Isometry3d body = bodyPose(sensor.body);
    const Eigen::Vector3d origin = body * sensor.link_in_body;
    // The fingertip receives (f1, t1 about its COM) from the link before it, and exerts the opposite.
    const Eigen::Vector3d force = -vector(feedback.f1);
    const Eigen::Vector3d torque = -(vector(feedback.t1) + (body.translation() - origin).cross(vector(feedback.f1)));
    SensorReading& reading = state.sensors[s];
    const Eigen::Matrix3d& rotation = body.linear();
    reading.force_sensor = rotation.transpose() * force + sensor_config.force_bias;
    reading.torque_sensor = rotation.transpose() * torque + sensor_config.torque_bias;
    if (sensor_config.force_noise > 0) {
      for (int j = 0; j < 3; ++j) reading.force_sensor[j] += sensor_config.force_noise * normal(rng);
    }
    if (sensor_config.torque_noise > 0) {
      for (int j = 0; j < 3; ++j) reading.torque_sensor[j] += sensor_config.torque_noise * normal(rng);
    }
    reading.force_base = rotation * reading.force_sensor;
    reading.torque_base = rotation * reading.torque_sensor;
  }
  for (size_t c = 0; c < state.contacts.size(); ++c) {
    const Eigen::Vector3d on_body1 = vector(contact_feedback[c].f1);
    state.contacts[c].force_on_a = contact_reversed[c] ? Eigen::Vector3d(-on_body1) : on_body1;
  }
  for (size_t o = 0; o < object_bodies.size(); ++o) {
    ObjectState& object = state.objects[o];
    object.pose = bodyPose(object_bodies[o]);
    object.linear_velocity = vector(dBodyGetLinearVel(object_bodies[o]));
    object.angular_velocity = vector(dBodyGetAngularVel(object_bodies[o]));
  }
}

const State& Plant::World::advance() {
  // steps_since_command steps have run since the last command: hold once that is longer than the timeout.
  const bool hold = watchdog_steps > 0 && steps_since_command > watchdog_steps;
  if (hold) velocity_feedforward.setZero();
  state.watchdog_hold = hold;
  for (SensorReading& reading : state.sensors) reading.contact = false;
  for (int k = 0; k < config.substeps; ++k) {
    applyServos();
    collide();
    dWorldStep(world, h);
    readJoints();
    if (holdWithinLimits()) readJoints();
  }
  readOutputs();
  ++state.steps;
  state.time = static_cast<double>(state.steps) * config.dt;
  ++steps_since_command;
  return state;
}

// ---- Plant --------------------------------------------------------------------------------------

Plant::Plant(const model::Model& model, const PlantConfig& config) : world_(std::make_unique<World>(model, config)) {}
Plant::~Plant() = default;
Plant::Plant(Plant&&) noexcept = default;
Plant& Plant::operator=(Plant&&) noexcept = default;

const State& Plant::step(const Command& command) {
  World& w = *world_;
  checkJointVector(w.model, command.q, "Command.q");
  if (command.velocity.size() != 0) checkJointVector(w.model, command.velocity, "Command.velocity");
  for (int i = 0; i < w.model.nq(); ++i) {
    const double clamped = std::clamp(command.q[i], w.model.limits(i).lower, w.model.limits(i).upper);
    if (clamped != command.q[i]) ++w.state.clamped_setpoints;
    w.state.setpoint[i] = clamped;
    w.velocity_feedforward[i] = command.velocity.size() != 0 ? command.velocity[i] : 0.0;
  }
  w.steps_since_command = 0;
  return w.advance();
}

const State& Plant::step() { return world_->advance(); }

const State& Plant::state() const { return world_->state; }
const model::Model& Plant::model() const { return world_->model; }
const PlantConfig& Plant::config() const { return world_->config; }
const ServoGains& Plant::gains() const { return world_->gains; }
const std::vector<std::string>& Plant::objectNames() const { return world_->object_names; }

}  // namespace handarm::sim
