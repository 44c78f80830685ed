// A robot description file (YAML): which URDF, and the named joint groups over it.
//
//   urdf: puma560_salisbury.urdf        # relative to this file
//   groups:
//     arm: {from: base_link, to: flange} # every moving joint on a chain of links
//     finger1: [f1_joint1, f1_joint2, f1_joint3]
#pragma once

#include <stdexcept>
#include <string>

#include "handarm/model/model.hpp"

namespace handarm::config {

// A config file error: "FILE:LINE:COL: KEY: what", LINE and COL 1-based.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RobotDescription {
  std::string urdf_path;  // resolved against the description file's folder
  std::vector<model::GroupSpec> groups;
};

RobotDescription loadRobotDescription(const std::string& path);

// Loads the description and builds the model; model errors become ConfigErrors naming the file.
model::Model loadRobot(const std::string& path);

// A URDF file gives a model without groups; a .yaml/.yml robot description adds them.
model::Model loadRobotOrUrdf(const std::string& path);

}  // namespace handarm::config
