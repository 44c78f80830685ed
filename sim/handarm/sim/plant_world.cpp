// The ODE world behind Plant. One ODE body per moving link, with the links fixed to it merged in
// (their mass lumped into it), force-sensor links too (body_layout.hpp): every body and joint adds rows
// to the constraint system that ODE's step factorises (O(rows^3)), a weld six. Links fixed to the root
// are static geometry.
//
// Bodies sit at their centre of mass (ODE requires it) with the axes of their link. Hinges are built
// with the robot at a reference configuration q_ref (mid-range), so that ODE's hinge angle,
// q - q_ref, stays within ODE's stop range (-π, π] for every joint whose range is at most 2π; a
// joint with a wider range (the Puma's joint 6, ±266°) gets no stop. The angle is unwrapped every substep.
#include "handarm/sim/plant_world.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <mutex>
#include <utility>

#include "handarm/sim/ode_conversions.hpp"
#include "handarm/sim/plant_checks.hpp"

namespace handarm::sim {

using namespace detail;
using Code = PlantError::Code;
using model::JointType;

namespace {

constexpr double kTouchMargin = 1e-3;  // m, see excludeSelfCollisions
// A link resting on an object at the start sinks F / k into it: 0.5 mm under the memo's 5 N on the
// default 1e4 N/m. Deeper, the robot starts inside the object (a plane through the arm).
constexpr double kRestingDepth = 1e-3;  // m

void initOde() {
  static std::once_flag once;
  std::call_once(once, [] { dInitODE2(0); });
  dAllocateODEDataForThread(dAllocateMaskAll);
}

}  // namespace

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
  for (const CollisionMesh& mesh : meshes) dGeomTriMeshDataDestroy(mesh.data);  // after the spaces, their geoms
  meshes.clear();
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
  state = restState(initial_q, config.sensors);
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
  growMeshColliders();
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

  // A hinge (slider) and its motor at frame f's joint, whose value at the reference configuration is `value`.
  const auto make_joint = [&](int f, double value, dJointFeedback* feedback) {
    const model::Frame& link = model.frame(f);
    const Eigen::Isometry3d joint_frame = data.oMf[link.parent] * link.origin;
    const Eigen::Vector3d axis = joint_frame.linear() * link.axis;
    Servo servo;
    servo.prismatic = link.joint_type == JointType::kPrismatic;
    servo.reference = value;
    const model::JointLimits no_limits;
    const model::JointLimits& limits = link.mimic_of.empty() ? model.limits(link.q_index) : no_limits;
    const double lower = limits.lower - value;
    const double upper = limits.upper - value;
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
    if (feedback) dJointSetFeedback(servo.motor, feedback);
    for (size_t b = 0; b < layout.bodies.size(); ++b) {
      const std::vector<int>& support = model.supportOf(layout.bodies[b].link);
      if (std::find(support.begin(), support.end(), f) != support.end()) servo.moved.push_back(static_cast<int>(b));
    }
    return servo;
  };
  servos.clear();
  for (int i = 0; i < model.nq(); ++i)
    servos.push_back(make_joint(model.jointFrame(i), reference[i], &motor_feedback[i]));
  followers.clear();
  for (const int f : model.mimicFrames())
    followers.push_back(make_joint(f, model::jointValue(model.frame(f), reference), nullptr));

  sensors.resize(config.sensors.size());
  for (size_t s = 0; s < sensors.size(); ++s) {
    const SensorPart& part = layout.sensor_parts[s];
    const Body& body = layout.bodies[part.body];
    const Eigen::Isometry3d& link_in_body = layout.in_body_link[part.frames[0]];
    Sensor& sensor = sensors[s];
    sensor.body = bodies[part.body];
    sensor.origin = link_in_body.translation() - body.com;
    sensor.axes = link_in_body.linear();
    sensor.com = part.com - body.com;
    sensor.mass = part.mass;
    sensor.inertia = part.inertia;
    if (part.welded) {
      sensor.weld = dJointCreateFixed(world, nullptr);
      dJointAttach(sensor.weld, sensor.body, body_of(model.frame(part.frames[0]).parent));
      dJointSetFixed(sensor.weld);
      dJointSetFeedback(sensor.weld, &sensor_feedback[s]);
    }
  }

  // A link fixed to the root meets only free objects and, in self-collision, the robot: without them its mesh
  // is read (a bad one is refused all the same) but not built (a humanoid's held legs: most of its triangles).
  const bool static_links_collide = config.self_collision || !config.environment.free_objects.empty();
  for (int f = 0; f < model.nframes(); ++f) {
    const model::Frame& link = model.frame(f);
    const int b = layout.body_of_frame[f];
    for (const model::CollisionShape& shape : link.collisions) {
      dGeomID geom = nullptr;
      switch (shape.type) {
        case model::CollisionShape::Type::kBox:
          geom = dCreateBox(nullptr, shape.box_size.x(), shape.box_size.y(), shape.box_size.z());
          break;
        case model::CollisionShape::Type::kCylinder: geom = dCreateCylinder(nullptr, shape.radius, shape.length); break;
        case model::CollisionShape::Type::kSphere: geom = dCreateSphere(nullptr, shape.radius); break;
        case model::CollisionShape::Type::kMesh:
          geom = meshGeom(shape, link.name, b >= 0 || static_links_collide);
          break;
      }
      if (!geom) continue;
      addGeom(geom, GeomInfo{ContactSide{f, -1}, nullptr, layout.part_of_frame[f], b < 0, layout.group_of_frame[f]},
              robot_space);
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

// A collision mesh is an ODE trimesh (OPCODE's colliders in Debian's libode), not its convex hull: a hull
// fills a link's concavities (a palm, the gap between a gripper's jaws), and ODE's convex geom meets a box,
// sphere, cylinder or capsule at one contact point, so that a flat fingertip pad pressed on a face would
// rest on a point, where the trimesh gives the four kMaxContactsPerPair asks for. The trimesh takes the
// mesh as it is, open or not 2-manifold (mesh_file.hpp). What it lacks is an inside: it collides with its
// surface, so an object must not pass through it in one substep; and trimesh-trimesh contacts (mesh links
// in self-collision) are rough (ODE gives a 1 mm overlap of two boxes as 20 mm deep). A file used with the
// same scale by several links is read and built once. Without `build`, the mesh is read and no geom made.
dGeomID Plant::World::meshGeom(const model::CollisionShape& shape, const std::string& link, bool build) {
  auto mesh = std::find_if(meshes.begin(), meshes.end(), [&](const CollisionMesh& built) {
    return built.path == shape.mesh_path && built.scale == shape.mesh_scale;
  });
  if (mesh == meshes.end()) {
    detail::TriangleMesh triangles = readCollisionMesh(shape, model.source(), link);
    if (!build) return nullptr;
    mesh = meshes.insert(meshes.end(),
                         {shape.mesh_path, shape.mesh_scale, std::move(triangles), dGeomTriMeshDataCreate()});
    static_assert(sizeof(dTriIndex) == sizeof(std::uint32_t), "ODE's triangle indices are 32-bit");
    // Single precision: OPCODE's tree is of floats either way, and it builds it a third faster from them.
    dGeomTriMeshDataBuildSingle(mesh->data, mesh->triangles.vertices.data(), 3 * sizeof(float),
                                static_cast<int>(mesh->triangles.vertices.size() / 3), mesh->triangles.triangles.data(),
                                static_cast<int>(mesh->triangles.triangles.size()), 3 * sizeof(std::uint32_t));
  }
  return build ? dCreateTriMesh(nullptr, mesh->data, nullptr, nullptr, nullptr) : nullptr;
}

// OPCODE's colliders (one set per thread, dAllocateODEDataForThread) list the triangles a query touches in
// arrays that grow when a query touches more than ever before, and stay. A box and a sphere around the
// largest mesh touch all its triangles, so that no later contact with a box, cylinder or sphere grows
// them in a step. (Two meshes in self-collision query another collider, not grown here.)
void Plant::World::growMeshColliders() {
  dGeomID largest = nullptr;
  for (int i = 0; i < dSpaceGetNumGeoms(robot_space); ++i) {
    const dGeomID geom = dSpaceGetGeom(robot_space, i);
    if (dGeomGetClass(geom) != dTriMeshClass) continue;
    if (!largest || dGeomTriMeshGetTriangleCount(geom) > dGeomTriMeshGetTriangleCount(largest)) largest = geom;
  }
  if (!largest) return;
  dReal bounds[6];
  dGeomGetAABB(largest, bounds);
  const Eigen::Vector3d low(bounds[0], bounds[2], bounds[4]), high(bounds[1], bounds[3], bounds[5]);
  const Eigen::Vector3d size = high - low + Eigen::Vector3d::Constant(2 * kTouchMargin);
  for (const dGeomID around :
       {dCreateBox(nullptr, size.x(), size.y(), size.z()), dCreateSphere(nullptr, size.norm() / 2)}) {
    dGeomSetPosition(around, (low.x() + high.x()) / 2, (low.y() + high.y()) / 2, (low.z() + high.z()) / 2);
    dCollide(largest, around, kMaxContactsPerPair, pair_contacts, sizeof(dContactGeom));
    dGeomDestroy(around);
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
  for (size_t o = 0; o < object_bodies.size(); ++o) {
    placeBody(object_bodies[o], config.environment.free_objects[o].pose);
  }
  for (int i = 0; i < model.nq(); ++i) servos[i].relative = initial_q[i] - servos[i].reference;
  for (size_t k = 0; k < followers.size(); ++k) {
    followers[k].relative = model::jointValue(model.frame(model.mimicFrames()[k]), initial_q) - followers[k].reference;
  }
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
                " mm deep; a link may only rest on an object at the start (at most ", kRestingDepth * 1e3, " mm deep)");
  }
}

// "environment plane 'wall'" for a static object: they are numbered planes, boxes, then spheres.
std::string Plant::World::staticObjectLabel(int object) const {
  const size_t planes = config.environment.planes.size(), boxes = config.environment.boxes.size();
  const size_t index = static_cast<size_t>(object);
  return objectLabel(index < planes ? "plane" : index < planes + boxes ? "box" : "sphere", object_names[object]);
}

// Links joined by a joint overlap at the joint, and links that touch where the robot starts (a
// finger's base on the palm) touch by design: neither pair collides. "Touch" is generous: bounding
// boxes within kTouchMargin, so that a link resting exactly on another one is found. A sensor's part
// is a group of its own, as if it were a body: it shares one with the link before it.
void Plant::World::excludeSelfCollisions() {
  const size_t count = layout.group_link.size() + 1;
  self_collision_off.assign(count * count, 0);
  const auto exclude = [&](int a, int b) { selfCollisionOff(a, b) = selfCollisionOff(b, a) = 1; };
  for (size_t g = 0; g < layout.group_link.size(); ++g) {
    exclude(static_cast<int>(g), layout.group_of_frame[model.frame(layout.group_link[g]).parent]);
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
        exclude(infoOf(a).group, infoOf(b).group);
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

}  // namespace handarm::sim
