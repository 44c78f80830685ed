// Shared helpers for the tests: robot file paths, random configurations, heap-allocation counting.
#pragma once

#include <cstddef>
#include <random>
#include <string>

#include <Eigen/Core>

#include "handarm/model/model.hpp"

namespace handarm::test {

inline std::string robotPath(const std::string& file) { return std::string(HANDARM_ROBOTS_DIR) + "/" + file; }

// A configuration drawn uniformly within the joint limits (±π where a joint has none).
inline Eigen::VectorXd randomConfiguration(const model::Model& model, std::mt19937& rng) {
  Eigen::VectorXd q(model.nq());
  for (int i = 0; i < model.nq(); ++i) {
    const double lower = std::isfinite(model.limits(i).lower) ? model.limits(i).lower : -M_PI;
    const double upper = std::isfinite(model.limits(i).upper) ? model.limits(i).upper : M_PI;
    q[i] = std::uniform_real_distribution<double>(lower, upper)(rng);
  }
  return q;
}

// Counts calls of the global operator new in this process (alloc_counter.cpp replaces it).
std::size_t allocationCount();

}  // namespace handarm::test
