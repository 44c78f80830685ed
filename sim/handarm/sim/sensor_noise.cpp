#include "handarm/sim/sensor_noise.hpp"

namespace handarm::sim {

void readSensor(const SensorConfig& config, const Eigen::Matrix3d& rotation, const Eigen::Vector3d& force,
                const Eigen::Vector3d& torque, std::mt19937_64& rng, std::normal_distribution<double>& normal,
                SensorReading& reading) {
  reading.force_sensor = rotation.transpose() * force + config.force_bias;
  reading.torque_sensor = rotation.transpose() * torque + config.torque_bias;
  if (config.force_noise > 0) {
    for (int j = 0; j < 3; ++j) reading.force_sensor[j] += config.force_noise * normal(rng);
  }
  if (config.torque_noise > 0) {
    for (int j = 0; j < 3; ++j) reading.torque_sensor[j] += config.torque_noise * normal(rng);
  }
  reading.force_base = rotation * reading.force_sensor;
  reading.torque_base = rotation * reading.torque_sensor;
}

}  // namespace handarm::sim
