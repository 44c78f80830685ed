// What both plants add to a force sensor's true wrench: its bias and noise (SensorConfig), in its own frame.
#pragma once

#include <random>

#include <Eigen/Core>

#include "handarm/sim/plant.hpp"

namespace handarm::sim {

// The reading of a sensor whose frame's axes are `rotation` (in the base frame) and that bears (force, torque)
// (base frame axes, about its origin): bias and noise added in the sensor frame, then the base-frame wrench of
// that reading. The noise is drawn from the plant's seeded generator.
void readSensor(const SensorConfig& config, const Eigen::Matrix3d& rotation, const Eigen::Vector3d& force,
                const Eigen::Vector3d& torque, std::mt19937_64& rng, std::normal_distribution<double>& normal,
                SensorReading& reading);

}  // namespace handarm::sim
