#include "handarm/sim/body_layout.hpp"

#include <algorithm>

#include <Eigen/Eigenvalues>

#include "handarm/sim/plant_checks.hpp"

namespace handarm::sim::detail {

using Code = PlantError::Code;
using model::JointType;

namespace {

// The mass properties of `frames` lumped (parallel-axis theorem) in the frame of their body's link.
void lump(const model::Model& model, const BodyLayout& layout, const std::vector<int>& frames, MassProperties& lumped) {
  for (const int f : frames) {
    const model::Frame& link = model.frame(f);
    if (!link.has_inertial) continue;
    if (!(link.inertial.mass >= 0)) {
      throw error(Code::kInvalidMass, model.source(), ": link '", link.name, "' has mass ", link.inertial.mass,
                  " kg; a mass cannot be negative");
    }
    lumped.mass += link.inertial.mass;
    lumped.com += link.inertial.mass * (layout.in_body_link[f] * link.inertial.com.translation());
  }
  if (lumped.mass > 0) lumped.com /= lumped.mass;
  for (const int f : frames) {
    const model::Frame& link = model.frame(f);
    if (!link.has_inertial) continue;
    const Eigen::Isometry3d inertia_frame = layout.in_body_link[f] * link.inertial.com;
    const Eigen::Matrix3d rotation = inertia_frame.linear();
    const Eigen::Vector3d d = inertia_frame.translation() - lumped.com;
    lumped.inertia += rotation * link.inertial.inertia * rotation.transpose() +
                      link.inertial.mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  }
}

// The first frame beyond `frame` moved by a joint of its own, or -1 (parents come before children).
int firstMovingBeyond(const model::Model& model, int frame) {
  for (int f = frame + 1; f < model.nframes(); ++f) {
    if (model.frame(f).joint_type == JointType::kFixed) continue;
    for (int up = model.frame(f).parent; up >= frame; up = model.frame(up).parent) {
      if (up == frame) return f;
    }
  }
  return -1;
}

}  // namespace

BodyLayout layBodies(const model::Model& model, const std::vector<int>& sensor_of_frame) {
  const int frames = model.nframes();
  std::vector<char> moves_beyond(frames, 0);  // a moving joint lies beyond the frame (parents come first)
  for (int f = frames - 1; f > 0; --f) {
    const model::Frame& link = model.frame(f);
    if (moves_beyond[f] || link.joint_type != JointType::kFixed) moves_beyond[link.parent] = 1;
  }
  BodyLayout layout;
  layout.body_of_frame.assign(frames, -1);
  layout.in_body_link.assign(frames, Eigen::Isometry3d::Identity());
  layout.part_of_frame.assign(frames, -1);
  layout.group_of_frame.assign(frames, -1);
  layout.sensor_parts.resize(
      std::count_if(sensor_of_frame.begin(), sensor_of_frame.end(), [](int s) { return s >= 0; }));
  for (int f = 1; f < frames; ++f) {
    const model::Frame& link = model.frame(f);
    const bool moves = link.joint_type != JointType::kFixed;
    const int sensor = sensor_of_frame[f];
    const bool welded = sensor >= 0 && !moves && (moves_beyond[f] || layout.body_of_frame[link.parent] < 0);
    if (moves || welded) {
      layout.body_of_frame[f] = static_cast<int>(layout.bodies.size());
      layout.bodies.emplace_back().link = f;
      layout.bodies.back().merged = {f};
    } else {
      layout.body_of_frame[f] = layout.body_of_frame[link.parent];
      layout.in_body_link[f] = layout.in_body_link[link.parent] * link.origin;
      if (layout.body_of_frame[f] >= 0) layout.bodies[layout.body_of_frame[f]].merged.push_back(f);
    }
    if (moves || sensor >= 0) {
      layout.group_of_frame[f] = static_cast<int>(layout.group_link.size());
      layout.group_link.push_back(f);
    } else {
      layout.group_of_frame[f] = layout.group_of_frame[link.parent];
    }
    layout.part_of_frame[f] = sensor >= 0 ? sensor : moves ? -1 : layout.part_of_frame[link.parent];
    if (sensor >= 0) {
      layout.sensor_parts[sensor].body = layout.body_of_frame[f];
      layout.sensor_parts[sensor].welded = welded;
    }
    if (layout.part_of_frame[f] >= 0) layout.sensor_parts[layout.part_of_frame[f]].frames.push_back(f);
  }
  for (Body& body : layout.bodies) {
    lump(model, layout, body.merged, body);
    const model::Frame& owner = model.frame(body.link);
    if (!(body.mass > 0)) {
      throw error(Code::kInvalidMass, model.source(), ": link '", owner.name, "' moves (joint '", owner.joint_name,
                  "') but has mass ", body.mass, " kg", body.merged.size() > 1 ? " with its fixed links" : "",
                  "; a moving link needs a positive mass");
    }
    const Eigen::Vector3d eigenvalues = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(body.inertia).eigenvalues();
    if (!body.inertia.allFinite() || !(eigenvalues.minCoeff() > 0)) {
      throw error(Code::kInvalidInertia, model.source(), ": link '", owner.name, "' moves (joint '", owner.joint_name,
                  "') but its inertia", body.merged.size() > 1 ? " with its fixed links" : "",
                  " is not positive definite (principal moments ", text(eigenvalues),
                  " kg m^2); a moving link needs every principal moment positive");
    }
  }
  for (SensorPart& part : layout.sensor_parts) lump(model, layout, part.frames, part);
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
    if (link.parent < 0) {
      throw error(Code::kInvalidSensor, "sensor on link '", sensor.link, "': a sensor needs a link before it, but it ",
                  "is the root");
    }
    // A moving sensor link reads what its joint transmits; a joint beyond it would transmit a share of that.
    const int moving_beyond = link.joint_type == JointType::kFixed ? -1 : firstMovingBeyond(model, f);
    if (moving_beyond >= 0) {
      throw error(Code::kInvalidSensor, "sensor on link '", sensor.link, "': its joint '", link.joint_name,
                  "' moves, and so does joint '", model.frame(moving_beyond).joint_name, "' beyond it; a sensor needs ",
                  "a link fixed to the link before it, or a last link of its chain");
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
