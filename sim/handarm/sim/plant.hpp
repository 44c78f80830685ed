// The ODE plant: the robot of a handarm::model::Model simulated with ODE (double precision), its
// joint servos (the Puma's Unimation controller, the hand's controllers), fingertip force sensors and
// a static or graspable environment. It stands in for the memo's hardware.
//
// The public types are plain structs; no ODE type appears here. Everything is allocated when the
// Plant is built: step() does not allocate on the heap (tests/test_plant.cpp counts it).
// Units are SI (m, rad, N, N m, s); vectors are in the base frame (the model's root link frame)
// unless a name says otherwise.
#pragma once

#include <cmath>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "handarm/model/model.hpp"

namespace handarm::sim {

// Every error a user can cause while building or driving a Plant; what() names the item and value.
class PlantError : public std::runtime_error {
 public:
  enum class Code {
    kInvalidTimeStep,     // dt <= 0, substeps < 1, watchdog timeout < 0
    kInvalidMass,         // a moving body with zero or negative mass
    kInvalidInertia,      // a moving body whose inertia is not positive definite
    kUnknownLink,         // a sensor on a link the model does not have
    kInvalidSensor,       // a sensor on the root or a moving link with moving links beyond it, or twice
    kInvalidEnvironment,  // negative or zero size, non-unit normal, bad contact material, ...
    kInvalidGeometry,     // a URDF collision shape with a zero or negative size, a mesh that cannot be read
    kInvalidGains,        // wrong number of gains, a negative one, a zero damping gain
    kInvalidJointVector,  // a command or initial_q of the wrong size or not finite
    kStartsInCollision,   // a robot link inside a static environment object at initial_q
  };
  PlantError(Code code, const std::string& message) : std::runtime_error(message), code_(code) {}
  Code code() const { return code_; }

 private:
  Code code_;
};

// Contact between the robot or an object and an environment object: a spring k (N/m) and damper
// c (N s/m) along the normal, Coulomb friction with coefficient mu tangentially. The plant turns
// k and c into ODE's ERP = h k / (h k + c) and CFM = 1 / (h k + c), h the substep. A contact takes
// the material of its environment object; between two objects, the softer one's; between two robot
// links (self-collision), the default.
struct ContactMaterial {
  double stiffness = 1e4;  // N/m (the memo's planar force task, docs/models.md section 4)
  double damping = 50.0;   // N s/m
  double friction = 0.5;   // Coulomb coefficient
};

// A static half-space {p : normal . p <= offset}; `normal` (unit) points out of the solid into free
// space. The memo's wall at x = 1.05 m facing the robot: normal (-1, 0, 0), offset -1.05.
struct PlaneObject {
  std::string name;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;
  ContactMaterial material;
};

// The one test of a plane's normal, shared by the plant's checks and the config loader (which names
// the file and line): finite and of unit length to 1e-9.
inline bool isUnitNormal(const Eigen::Vector3d& normal) {
  return normal.allFinite() && std::abs(normal.norm() - 1.0) <= 1e-9;
}

struct BoxObject {
  std::string name;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // base frame -> box centre
  Eigen::Vector3d size = Eigen::Vector3d::Zero();          // full edge lengths
  ContactMaterial material;
};

struct SphereObject {
  std::string name;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0.0;
  ContactMaterial material;
};

// A free rigid body to be grasped (the whole-hand scenario): a solid box or a cylinder (axis along
// its pose's z) of uniform density, initially at rest.
struct FreeObject {
  enum class Shape { kBox, kCylinder };
  std::string name;
  Shape shape = Shape::kBox;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // base frame -> object centre
  Eigen::Vector3d box_size = Eigen::Vector3d::Zero();      // kBox: full edge lengths
  double radius = 0.0;                                     // kCylinder
  double length = 0.0;                                     // kCylinder
  double mass = 0.0;                                       // kg
  ContactMaterial material;
};

// The objects around the robot (the config's `environment`): static planes, boxes and spheres, and free
// bodies to be grasped.
struct Scene {
  std::vector<PlaneObject> planes;
  std::vector<BoxObject> boxes;
  std::vector<SphereObject> spheres;
  std::vector<FreeObject> free_objects;
};

// A force sensor between link `link` (a fingertip) and the link before it, to which `link` is attached
// by a fixed joint, or by a moving one when no joint moves beyond `link` (a distal phalanx whose mesh is
// the fingertip): then it reads the wrench that joint transmits, its motor's torque about the axis
// included, as a six-axis sensor in the joint would. Optional Gaussian noise (standard deviations) and a constant bias
// are added to the reading in the sensor frame; the noise is drawn from the plant's seeded generator.
struct SensorConfig {
  std::string link;
  double force_noise = 0.0;   // N
  double torque_noise = 0.0;  // N m
  Eigen::Vector3d force_bias = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque_bias = Eigen::Vector3d::Zero();
};

// Per-joint PD gains (N m/rad and N m s/rad; N/m and N s/m for prismatic joints).
struct ServoGains {
  Eigen::VectorXd kp;
  Eigen::VectorXd kd;
};

// The ODE plant (Plant, the default) or the memo's "ideal system" (KinematicPlant, kinematic_plant.hpp).
enum class PlantType { kOde, kKinematic };

struct PlantConfig {
  PlantType type = PlantType::kOde;                            // which plant makePlant builds
  double dt = 1e-3;                                            // s, the time one step() advances
  int substeps = 1;                                            // ODE steps (and servo updates) per step()
  Eigen::Vector3d gravity = Eigen::Vector3d(0.0, 0.0, -9.81);  // m/s^2, base frame

  // Empty: defaults from the model (servo.hpp, defaultServoGains) with `servo_bandwidth`.
  ServoGains gains;
  double servo_bandwidth = 0.0;      // rad/s; 0: kDefaultServoBandwidth; at most 0.5 / substep
  bool gravity_compensation = true;  // feed-forward of the model's gravity torques

  // Within the joint limits, and no link inside a static environment object (resting on one, at most
  // 1 mm deep, is allowed). Empty: every joint at 0, or at the nearest limit when 0 lies outside its range.
  Eigen::VectorXd initial_q;

  std::vector<SensorConfig> sensors;
  Scene environment;
  // Robot links collide with each other, except links joined by a joint and links that touch (or
  // nearly) at initial_q. Off: the robot collides only with the environment.
  bool self_collision = false;

  // With no fresh command for this long the servos hold the last set-point without feed-forward
  // and State::watchdog_hold is raised; 0 disables the watchdog.
  double watchdog_timeout = 0.1;  // s
  std::uint64_t noise_seed = 0;
  int max_contacts = 64;  // contact points kept per substep (memory for them is reserved); more are
                          // dropped and counted; a pair of geometries gives at most 4
};

// The set-point of every joint and an optional velocity feed-forward (empty: zero).
struct Command {
  Eigen::VectorXd q;
  Eigen::VectorXd velocity;
};

struct SensorReading {
  std::string link;
  // The wrench the fingertip exerts on the link before it, about the sensor frame's origin: in
  // static contact, the force of the environment on the fingertip (plus the fingertip's weight).
  Eigen::Vector3d force_sensor = Eigen::Vector3d::Zero();   // N, sensor (link) frame
  Eigen::Vector3d torque_sensor = Eigen::Vector3d::Zero();  // N m, sensor frame
  Eigen::Vector3d force_base = Eigen::Vector3d::Zero();     // N, base frame
  Eigen::Vector3d torque_base = Eigen::Vector3d::Zero();    // N m, base frame axes, about the sensor origin
  bool contact = false;                                     // the fingertip touched something during the last step
};

// One side of a contact: a robot link (model frame index) or an environment object (index into
// Plant::objectNames()); the other index is -1.
struct ContactSide {
  int frame = -1;
  int object = -1;
};

// A contact point of the last substep. When the robot takes part it is side `a`.
struct Contact {
  ContactSide a;
  ContactSide b;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();      // unit, pointing from b into a
  double depth = 0.0;                                    // m, penetration
  Eigen::Vector3d force_on_a = Eigen::Vector3d::Zero();  // N; b receives the opposite force
};

struct ObjectState {
  std::string name;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  Eigen::Vector3d linear_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();
};

struct State {
  double time = 0.0;  // s of simulated time
  std::uint64_t steps = 0;
  Eigen::VectorXd q;                   // rad or m
  Eigen::VectorXd velocity;            // rad/s or m/s
  Eigen::VectorXd torque;              // N m or N the servo applied in the last substep (PD + gravity compensation);
                                       // a joint stop's reaction is not part of it
  Eigen::VectorXd setpoint;            // the set-point in use, after clamping into the joint limits
  std::vector<SensorReading> sensors;  // in PlantConfig::sensors order
  std::vector<Contact> contacts;
  std::vector<ObjectState> objects;     // the free objects, in PlantConfig order
  bool watchdog_hold = false;           // no fresh command for longer than the watchdog timeout
  std::uint64_t clamped_setpoints = 0;  // set-point values clamped into the joint limits so far
  std::uint64_t dropped_contacts = 0;   // contact points beyond max_contacts so far
};

// What the runtime drives, whichever plant it is.
class PlantInterface {
 public:
  virtual ~PlantInterface() = default;
  // Advances dt with a fresh command (throws kInvalidJointVector on a wrong size or a value that is
  // not finite, before anything moves).
  virtual const State& step(const Command& command) = 0;
  // Advances dt without a fresh command (the watchdog runs).
  virtual const State& step() = 0;
  virtual const State& state() const = 0;
};

class Plant : public PlantInterface {
 public:
  // Checks the model and the config (throws PlantError naming the item and value) and builds the
  // world with the robot at rest at initial_q, tracking it as its set-point.
  Plant(const model::Model& model, const PlantConfig& config = {});
  ~Plant() override;
  Plant(Plant&&) noexcept;
  Plant& operator=(Plant&&) noexcept;
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  const State& step(const Command& command) override;
  // Without a fresh command the servos keep the last one.
  const State& step() override;

  const State& state() const override;
  const model::Model& model() const;
  const PlantConfig& config() const;
  const ServoGains& gains() const;                      // the gains in use (given or defaulted)
  const std::vector<std::string>& objectNames() const;  // planes, boxes, spheres, free objects

 private:
  struct World;
  std::unique_ptr<World> world_;
};

// The plant config.type names, built from `model` and `config` (checked as each plant's constructor does).
std::unique_ptr<PlantInterface> makePlant(const model::Model& model, const PlantConfig& config);

}  // namespace handarm::sim
