// Inside the plant: which ODE body each link belongs to. One body per moving link, with the links fixed
// to it merged in (their mass lumped into it), except force-sensor links, which get their own body;
// links fixed to the root are static (body -1).
#pragma once

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/StdVector>

#include "handarm/model/model.hpp"
#include "handarm/sim/plant.hpp"

namespace handarm::sim::detail {

struct Body {
  int link = -1;            // the frame that owns the body (moved by a joint, or a sensor link)
  std::vector<int> merged;  // frames fixed to it, `link` first
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();      // link frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // about com, link axes
};

struct BodyLayout {
  std::vector<int> body_of_frame;  // -1: static, fixed to the root
  std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>> in_body_link;  // frame -> its body's link
  std::vector<Body> bodies;
};

// The bodies of `model`, with their lumped mass properties; throws PlantError for a moving body with
// no positive mass or an inertia that is not positive definite.
BodyLayout layBodies(const model::Model& model, const std::vector<int>& sensor_of_frame);
// Per frame, the index of the sensor on it or -1; throws PlantError for a sensor that cannot be.
std::vector<int> sensorOfFrame(const model::Model& model, const std::vector<SensorConfig>& sensors);

}  // namespace handarm::sim::detail
