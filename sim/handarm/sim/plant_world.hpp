// Inside the plant: the ODE world behind Plant (plant_world.cpp builds it, plant_dynamics.cpp steps it,
// plant_contacts.cpp makes its contacts and reads its sensors).
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <ode/ode.h>
#include <Eigen/Core>

#include "handarm/model/kinematics.hpp"
#include "handarm/model/model.hpp"
#include "handarm/sim/body_layout.hpp"
#include "handarm/sim/mesh_file.hpp"
#include "handarm/sim/plant.hpp"

namespace handarm::sim {
namespace detail {

constexpr int kMaxContactsPerPair = 4;
constexpr double kPi = 3.14159265358979323846;

}  // namespace detail

struct Plant::World {
  // What a geom belongs to (dGeomSetData holds its index in `geoms`).
  struct GeomInfo {
    ContactSide side;
    const ContactMaterial* material = nullptr;  // environment objects only
    int sensor = -1;
    bool is_static = false;
    int group = -1;  // robot links: the self-collision group (layout.group_of_frame), -1 for links fixed to the root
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
  static void readJoint(Servo& servo, double& rate);  // servo.relative unwrapped, and the joint's rate
  static void setMotor(const Servo& servo, double velocity, double bound, double cfm);
  // A force sensor reads the wrench its part (layout.sensor_parts) receives from the rest of the robot,
  // kept in sensor_feedback as a weld's feedback would be: the weld's where the part is welded, else the
  // part's motion over the substep less its weight and its contacts (partWrench). Body coordinates have
  // their origin at the body's COM and the axes of its link.
  struct Sensor {
    dBodyID body = nullptr;
    dJointID weld = nullptr;                             // a welded part only
    Eigen::Vector3d origin = Eigen::Vector3d::Zero();    // of the sensor frame, body coordinates
    Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  // of the sensor frame, body axes
    Eigen::Vector3d com = Eigen::Vector3d::Zero();       // of the part, body coordinates
    double mass = 0.0;                                   // of the part
    Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();   // of the part about its COM, body axes
    // The part at the start of the substep: the lever from the body's COM to its COM, its COM, axes and motion.
    Eigen::Vector3d lever = Eigen::Vector3d::Zero();
    Eigen::Vector3d com_before = Eigen::Vector3d::Zero();
    Eigen::Matrix3d rotation_before = Eigen::Matrix3d::Identity();
    Eigen::Vector3d linear_before = Eigen::Vector3d::Zero();
    Eigen::Vector3d angular_before = Eigen::Vector3d::Zero();
  };

  // A collision mesh's triangles and ODE's data, which points into them: kept until destroy(). Moving
  // one keeps its arrays where they are.
  struct CollisionMesh {
    std::string path;
    Eigen::Vector3d scale;
    detail::TriangleMesh triangles;
    dTriMeshDataID data = nullptr;
  };

  World(const model::Model& model_in, const PlantConfig& config_in);
  ~World();

  void destroy();
  void build();
  void checkStartIsClear();
  std::string staticObjectLabel(int object) const;
  void buildRobot();
  dGeomID meshGeom(const model::CollisionShape& shape, const std::string& link, bool build);
  void buildEnvironment();
  void placeRobotBodies();
  void placeAtStart();
  void allocateStepMemory();
  void growMeshColliders();
  void addGeom(dGeomID geom, const GeomInfo& info, dSpaceID space);
  const GeomInfo& infoOf(dGeomID geom) const { return geoms[reinterpret_cast<std::intptr_t>(dGeomGetData(geom))]; }
  void readJoints();
  bool holdWithinLimits();
  void moveSubtree(const Servo& servo, double displacement, double rate_change);
  void applyServos();
  void collide();
  static void nearCallback(void* data, dGeomID a, dGeomID b);
  void excludeSelfCollisions();
  char& selfCollisionOff(int group_a, int group_b) {
    const size_t side = layout.group_link.size() + 1;  // group -1, the static links, is row 0
    return self_collision_off[(group_a + 1) * side + (group_b + 1)];
  }
  void addContacts(dGeomID a, dGeomID b);
  void stepWorld();
  void partWrench(size_t s);
  Eigen::Vector3d forceOnA(size_t contact) const;
  void readOutputs();
  const State& advance();

  model::Model model;
  PlantConfig config;
  double h;  // substep, s
  ServoGains gains;
  Eigen::VectorXd initial_q;
  std::vector<int> sensor_of_frame;
  detail::BodyLayout layout;
  std::vector<std::string> object_names;

  // ODE
  dWorldID world = nullptr;
  dSpaceID robot_space = nullptr;
  dSpaceID environment_space = nullptr;
  dJointGroupID contact_group = nullptr;
  std::vector<dBodyID> bodies;         // per layout body
  std::vector<dBodyID> object_bodies;  // per free object
  std::vector<Servo> servos;           // per joint
  std::vector<Servo> followers;        // per mimic joint (Model::mimicFrames), driven to follow its leader
  std::vector<Sensor> sensors;         // per sensor
  std::vector<GeomInfo> geoms;
  std::vector<CollisionMesh> meshes;             // one per file and scale
  std::vector<char> self_collision_off;          // per pair of self-collision groups
  std::vector<dJointFeedback> motor_feedback;    // per joint
  std::vector<dJointFeedback> sensor_feedback;   // per sensor
  std::vector<dJointFeedback> contact_feedback;  // per contact of the current substep
  std::vector<char> contact_reversed;            // side a is body 2 of the contact joint
  dContactGeom pair_contacts[detail::kMaxContactsPerPair];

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

}  // namespace handarm::sim
