#include "handarm/sim/plant_checks.hpp"

#include <algorithm>
#include <cmath>

#include "handarm/sim/servo.hpp"

namespace handarm::sim::detail {

using Code = PlantError::Code;

std::string text(const Eigen::Vector3d& v) {
  std::ostringstream out;
  out << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return out.str();
}

namespace {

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

}  // namespace

std::string objectLabel(const char* kind, const std::string& name) {
  return std::string("environment ") + kind + " '" + name + "'";
}

std::vector<std::string> checkScene(const Scene& environment) {
  std::vector<std::string> names;
  for (size_t i = 0; i < environment.planes.size(); ++i) {
    const PlaneObject& plane = environment.planes[i];
    names.push_back(objectName(plane.name, "plane", i));
    const std::string what = objectLabel("plane", names.back());
    if (!isUnitNormal(plane.normal) || !std::isfinite(plane.offset)) {
      throw error(Code::kInvalidEnvironment, what, " has normal ", text(plane.normal), " and offset ", plane.offset,
                  " m; the normal must be a unit vector and the offset finite");
    }
    checkMaterial(plane.material, what);
  }
  for (size_t i = 0; i < environment.boxes.size(); ++i) {
    const BoxObject& box = environment.boxes[i];
    names.push_back(objectName(box.name, "box", i));
    const std::string what = objectLabel("box", names.back());
    checkSize(box.size, what);
    checkPose(box.pose, what);
    checkMaterial(box.material, what);
  }
  for (size_t i = 0; i < environment.spheres.size(); ++i) {
    const SphereObject& sphere = environment.spheres[i];
    names.push_back(objectName(sphere.name, "sphere", i));
    const std::string what = objectLabel("sphere", names.back());
    checkPositive(sphere.radius, what + " radius", "m");
    if (!sphere.center.allFinite()) throw error(Code::kInvalidEnvironment, what, " has a centre that is not finite");
    checkMaterial(sphere.material, what);
  }
  for (size_t i = 0; i < environment.free_objects.size(); ++i) {
    const FreeObject& object = environment.free_objects[i];
    names.push_back(objectName(object.name, "object", i));
    const std::string what = objectLabel("free object", names.back());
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
      if (shape.type == Type::kMesh && !(shape.mesh_scale.allFinite() && (shape.mesh_scale.array() != 0).all())) {
        throw error(Code::kInvalidGeometry, model.source(), ": link '", link.name, "' collision mesh '",
                    shape.mesh_filename, "' has the scale ", text(shape.mesh_scale),
                    "; each factor must be finite and not zero (a negative one mirrors)");
      }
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
    throw error(Code::kInvalidJointVector, what, " has ", values.size(), " values but model '", model.name(), "' has ",
                model.nq(), " moving joints");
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

Eigen::VectorXd defaultConfiguration(const model::Model& model) {
  return Eigen::VectorXd::Zero(model.nq()).cwiseMax(model.lowerLimits()).cwiseMin(model.upperLimits());
}

Eigen::VectorXd referenceConfiguration(const model::Model& model) {
  Eigen::VectorXd reference = Eigen::VectorXd::Zero(model.nq());
  for (int i = 0; i < model.nq(); ++i) {
    const model::JointLimits& limits = model.limits(i);
    if (std::isfinite(limits.lower) && std::isfinite(limits.upper)) reference[i] = 0.5 * (limits.lower + limits.upper);
  }
  return reference;
}

State restState(const Eigen::VectorXd& q, const std::vector<SensorConfig>& sensors) {
  State state;
  state.q = q;
  state.velocity = Eigen::VectorXd::Zero(q.size());
  state.torque = Eigen::VectorXd::Zero(q.size());
  state.setpoint = q;
  state.sensors.resize(sensors.size());
  for (size_t s = 0; s < sensors.size(); ++s) state.sensors[s].link = sensors[s].link;
  return state;
}

}  // namespace handarm::sim::detail
