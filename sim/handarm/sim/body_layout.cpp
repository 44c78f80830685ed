#include "handarm/sim/body_layout.hpp"

#include <Eigen/Eigenvalues>

#include "handarm/sim/plant_checks.hpp"

namespace handarm::sim::detail {

using Code = PlantError::Code;
using model::JointType;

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
      throw error(Code::kInvalidInertia, model.source(), ": link '", owner.name, "' moves (joint '", owner.joint_name,
                  "') but its inertia", body.merged.size() > 1 ? " with its fixed links" : "",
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

}  // namespace handarm::sim::detail
