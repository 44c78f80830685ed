// Inside the plant: the checks of a PlantConfig and a model, everything a user can get wrong, before
// ODE sees it, and the defaults the config leaves open (gains, the start and the reference
// configuration). Each check throws a PlantError naming the setting and its value.
#pragma once

#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "handarm/model/model.hpp"
#include "handarm/sim/plant.hpp"

namespace handarm::sim::detail {

std::string text(const Eigen::Vector3d& v);  // "(x, y, z)"

template <typename... Parts>
PlantError error(PlantError::Code code, const Parts&... parts) {
  std::ostringstream message;
  (message << ... << parts);
  return PlantError(code, message.str());
}

// "environment <kind> '<name>'", how every message names an object of the scene.
std::string objectLabel(const char* kind, const std::string& name);
// Checks every object and returns their names: planes, boxes, spheres, then free objects.
std::vector<std::string> checkScene(const Scene& environment);
void checkGeometry(const model::Model& model);  // the links' collision shapes
void checkSettings(const PlantConfig& config);  // time step, substeps, watchdog, gravity, max_contacts
// `values` has one finite value per moving joint of `model`; `what` names it in the message.
void checkJointVector(const model::Model& model, const Eigen::VectorXd& values, const char* what);
void checkWithinLimits(const model::Model& model, const Eigen::VectorXd& q, const char* what);

// The gains given in the config (checked), or the defaults of servo.hpp at the config's bandwidth.
ServoGains chooseGains(const model::Model& model, const PlantConfig& config);
// 0, or the nearest limit where 0 lies outside the joint's range.
Eigen::VectorXd defaultConfiguration(const model::Model& model);
// The configuration the world is built in: mid-range, 0 where a limit is infinite.
Eigen::VectorXd referenceConfiguration(const model::Model& model);
// Either plant's state before its first step: at rest at q, holding q as its set-point, one reading per
// sensor (named by its link, no force, no contact).
State restState(const Eigen::VectorXd& q, const std::vector<SensorConfig>& sensors);

}  // namespace handarm::sim::detail
