#include "handarm/sim/kinematic_plant.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <Eigen/Geometry>

#include "handarm/sim/body_layout.hpp"
#include "handarm/sim/mesh_file.hpp"
#include "handarm/sim/plant_checks.hpp"
#include "handarm/sim/sensor_noise.hpp"

namespace handarm::sim {

using namespace detail;
using Code = PlantError::Code;

namespace {

// As in the ODE plant: a fingertip may rest on an object at the start, at most this deep in it.
constexpr double kRestingDepth = 1e-3;  // m

// Where a sphere (centre c, radius r) penetrates an object: depth > 0, the unit normal out of the object
// and the deepest point of the object's surface.
struct Penetration {
  double depth = 0.0;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
};

Penetration penetration(const PlaneObject& plane, const Eigen::Vector3d& c, double r) {
  const double height = plane.normal.dot(c) - plane.offset;
  return {r - height, plane.normal, c - height * plane.normal};
}

Penetration penetration(const SphereObject& sphere, const Eigen::Vector3d& c, double r) {
  const Eigen::Vector3d apart = c - sphere.center;
  const double distance = apart.norm();
  const Eigen::Vector3d normal = distance > 0 ? Eigen::Vector3d(apart / distance) : Eigen::Vector3d::UnitZ();
  return {r + sphere.radius - distance, normal, sphere.center + sphere.radius * normal};
}

Penetration penetration(const BoxObject& box, const Eigen::Vector3d& c, double r) {
  const Eigen::Vector3d local = box.pose.inverse() * c;
  const Eigen::Vector3d half = box.size / 2;
  const Eigen::Vector3d nearest = local.cwiseMax(-half).cwiseMin(half);
  const Eigen::Vector3d outside = local - nearest;
  const double distance = outside.norm();
  if (distance > 0) {
    return {r - distance, box.pose.linear() * (outside / distance), box.pose * nearest};
  }
  // The centre is inside: out through the nearest face.
  Eigen::Index axis = 0;
  (half - local.cwiseAbs()).minCoeff(&axis);
  const double side = local[axis] >= 0 ? 1.0 : -1.0;
  Eigen::Vector3d face = local;
  face[axis] = side * half[axis];
  return {r + half[axis] - std::abs(local[axis]), box.pose.linear() * (side * Eigen::Vector3d::Unit(axis)),
          box.pose * face};
}

// Calls touched(object index, material, penetration) for every object of the scene that penetrate(object)
// finds penetrated.
template <typename Penetrate, typename Touched>
void forEachPenetration(const Scene& scene, Penetrate&& penetrate, Touched&& touched) {
  int object = 0;
  const auto visit = [&](const auto& objects) {
    for (const auto& item : objects) {
      const Penetration found = penetrate(item);
      if (found.depth > 0) touched(object, item.material, found);
      ++object;
    }
  };
  visit(scene.planes);
  visit(scene.boxes);
  visit(scene.spheres);
}

// The vertices the mesh's triangles use, each once, in the link frame (`shape_in_link`), and their
// bounding sphere.
void meshTip(const TriangleMesh& mesh, const Eigen::Isometry3d& shape_in_link, std::vector<Eigen::Vector3d>& vertices,
             Eigen::Vector3d& center, double& radius) {
  for (const std::uint32_t v : mesh.triangles) {
    const Eigen::Vector3f at(mesh.vertices[3 * v], mesh.vertices[3 * v + 1], mesh.vertices[3 * v + 2]);
    vertices.push_back(shape_in_link * at.cast<double>());
  }
  // Each once, also where the file repeats them (an STL repeats every vertex per triangle).
  const auto order = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  };
  std::sort(vertices.begin(), vertices.end(), order);
  vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3d& vertex : vertices) box.extend(vertex);
  center = box.center();
  radius = 0.0;
  for (const Eigen::Vector3d& vertex : vertices) radius = std::max(radius, (vertex - center).norm());
}

}  // namespace

KinematicPlant::KinematicPlant(const model::Model& model, const PlantConfig& config)
    : model_(model), config_(config), data_(model_) {
  checkSettings(config_);
  const Eigen::VectorXd initial_q = config_.initial_q.size() == 0 ? defaultConfiguration(model_) : config_.initial_q;
  checkJointVector(model_, initial_q, "PlantConfig.initial_q");
  checkWithinLimits(model_, initial_q, "PlantConfig.initial_q");
  const std::vector<int> sensor_of_frame = sensorOfFrame(model_, config_.sensors);
  checkGeometry(model_);
  const std::vector<std::string> object_names = checkScene(config_.environment);
  if (!config_.environment.free_objects.empty()) {
    throw error(Code::kInvalidEnvironment, objectLabel("free object", config_.environment.free_objects[0].name),
                ": the kinematic plant has no dynamics to move it (use the ODE plant, plant.type ode)");
  }
  for (int f = 0; f < model_.nframes(); ++f) {
    if (sensor_of_frame[f] < 0) continue;
    for (const model::CollisionShape& shape : model_.frame(f).collisions) {
      using Type = model::CollisionShape::Type;
      if (shape.type == Type::kBox || shape.type == Type::kCylinder) {
        throw error(Code::kInvalidGeometry, "fingertip '", model_.frame(f).name, "' has a collision ",
                    shape.type == Type::kBox ? "box" : "cylinder",
                    ": the kinematic plant's contact takes collision spheres and meshes only (use the ODE plant, "
                    "plant.type ode)");
      }
      Tip& tip = tips_.emplace_back();
      tip.sensor = sensor_of_frame[f];
      tip.frame = f;
      if (shape.type == Type::kSphere) {
        tip.center = shape.origin.translation();
        tip.radius = shape.radius;
      } else {
        meshTip(readCollisionMesh(shape, model_.source(), model_.frame(f).name), shape.origin, tip.vertices, tip.center,
                tip.radius);
      }
    }
  }
  rng_.seed(config_.noise_seed);
  // Rounded as in the ODE plant: a timeout that is a whole number of steps is not cut short.
  watchdog_steps_ = static_cast<std::uint64_t>(std::ceil(config_.watchdog_timeout / config_.dt - 1e-9));

  no_motion_ = Eigen::VectorXd::Zero(model_.nq());
  state_ = restState(initial_q, config_.sensors);
  for (const SensorConfig& sensor : config_.sensors) sensor_frames_.push_back(model_.frameIndex(sensor.link));
  state_.contacts.reserve(tips_.size() * object_names.size());
  touch();
  const size_t planes = config_.environment.planes.size(), boxes = config_.environment.boxes.size();
  for (const Contact& contact : state_.contacts) {
    if (contact.depth > kRestingDepth) {
      const auto object = static_cast<size_t>(contact.b.object);
      const char* kind = object < planes ? "plane" : object < planes + boxes ? "box" : "sphere";
      throw error(Code::kStartsInCollision, objectLabel(kind, object_names[object]), " intersects fingertip '",
                  model_.frame(contact.a.frame).name, "' at the start pose (initial_q), ", contact.depth * 1e3,
                  " mm deep; a link may only rest on an object at the start (at most ", kRestingDepth * 1e3,
                  " mm deep)");
    }
  }
}

const State& KinematicPlant::step(const Command& command) {
  checkJointVector(model_, command.velocity, "Command.velocity");
  steps_since_command_ = 0;
  moveJoints(command.velocity);
  return finishStep();
}

const State& KinematicPlant::step() {
  moveJoints(no_motion_);
  return finishStep();
}

void KinematicPlant::moveJoints(const Eigen::VectorXd& velocity) {
  for (int i = 0; i < model_.nq(); ++i) {
    const model::JointLimits& limits = model_.limits(i);
    const double moved = state_.q[i] + config_.dt * std::clamp(velocity[i], -limits.velocity, limits.velocity);
    const double q = std::clamp(moved, limits.lower, limits.upper);
    if (q != moved) ++state_.clamped_setpoints;
    state_.velocity[i] = (q - state_.q[i]) / config_.dt;
    state_.q[i] = q;
  }
  state_.setpoint = state_.q;
}

const State& KinematicPlant::finishStep() {
  state_.watchdog_hold = watchdog_steps_ > 0 && steps_since_command_ > watchdog_steps_;
  touch();
  ++state_.steps;
  state_.time = static_cast<double>(state_.steps) * config_.dt;
  ++steps_since_command_;
  return state_;
}

void KinematicPlant::touch() {
  model::forwardKinematics(model_, data_, state_.q);
  state_.contacts.clear();
  std::vector<SensorReading>& readings = state_.sensors;
  for (SensorReading& reading : readings) {
    reading.contact = false;
    reading.force_base.setZero();
    reading.torque_base.setZero();
  }
  for (const Tip& tip : tips_) {
    const Eigen::Isometry3d& link = data_.oMf[tip.frame];
    SensorReading& reading = readings[tip.sensor];
    const Eigen::Vector3d center = link * tip.center;
    const auto penetrate = [&](const auto& object) {
      if (tip.vertices.empty()) return penetration(object, center, tip.radius);
      Penetration deepest;  // depth 0: none
      // Clear of the object when its bounding sphere is.
      if (penetration(object, center, tip.radius).depth <= 0) return deepest;
      for (const Eigen::Vector3d& vertex : tip.vertices) {
        const Penetration found = penetration(object, link * vertex, 0.0);
        if (found.depth > deepest.depth) deepest = found;
      }
      return deepest;
    };
    forEachPenetration(config_.environment, penetrate,
                       [&](int object, const ContactMaterial& material, const Penetration& found) {
                         const Eigen::Vector3d force = material.stiffness * found.depth * found.normal;
                         reading.contact = true;
                         reading.force_base += force;
                         reading.torque_base += (found.point - link.translation()).cross(force);
                         Contact& contact = state_.contacts.emplace_back();
                         contact.a.frame = tip.frame;
                         contact.b.object = object;
                         contact.position = found.point;
                         contact.normal = found.normal;
                         contact.depth = found.depth;
                         contact.force_on_a = force;
                       });
  }
  // The sensor's bias and noise in its frame, as the ODE plant adds them.
  for (size_t s = 0; s < readings.size(); ++s) {
    SensorReading& reading = readings[s];
    const Eigen::Vector3d force = reading.force_base, torque = reading.torque_base;
    readSensor(config_.sensors[s], data_.oMf[sensor_frames_[s]].linear(), force, torque, rng_, normal_, reading);
  }
}

}  // namespace handarm::sim
