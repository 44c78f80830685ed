// Inside the plant: which ODE body each link belongs to. One body per moving link, with the links fixed
// to it merged in (their mass lumped into it); links fixed to the root are static (body -1). A force
// sensor's link and the links fixed beyond it are a part of the body of the link before it: the plant
// works out the wrench on that part from its motion and its contacts, so the sensor adds no body and no
// constraint to ODE's step. Only a sensor with moving links beyond it, or fixed to the root, gets a body
// of its own, welded to the link before it, and reads the weld's force. A sensor on a last link moved by
// its joint is that link's whole body, its wrench worked out the same way: what the joint transmits.
#pragma once

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/StdVector>

#include "handarm/model/model.hpp"
#include "handarm/sim/plant.hpp"

namespace handarm::sim::detail {

// Lumped over some links, in the frame of the link that owns their body.
struct MassProperties {
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();      // link frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // about com, link axes
};

struct Body : MassProperties {
  int link = -1;            // the frame that owns the body (moved by a joint, or a welded sensor link)
  std::vector<int> merged;  // frames fixed to it, `link` first
};

// A force sensor's link and the links fixed beyond it, within their body.
struct SensorPart : MassProperties {
  int body = -1;
  bool welded = false;      // the part is a body of its own, welded to the link before it
  std::vector<int> frames;  // the sensor's link first
};

struct BodyLayout {
  std::vector<int> body_of_frame;  // -1: static, fixed to the root
  std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>> in_body_link;  // frame -> its body's link
  std::vector<Body> bodies;
  std::vector<SensorPart> sensor_parts;  // per sensor
  std::vector<int> part_of_frame;        // the sensor whose part holds the frame, or -1
  // Self-collision goes by groups: a moving link or a sensor link with the links fixed to it (-1: static).
  std::vector<int> group_of_frame;
  std::vector<int> group_link;  // per group, the frame that owns it
};

// The bodies of `model`, with their lumped mass properties; throws PlantError for a moving body with
// no positive mass or an inertia that is not positive definite.
BodyLayout layBodies(const model::Model& model, const std::vector<int>& sensor_of_frame);
// Per frame, the index of the sensor on it or -1; throws PlantError for a sensor that cannot be.
std::vector<int> sensorOfFrame(const model::Model& model, const std::vector<SensorConfig>& sensors);

}  // namespace handarm::sim::detail
