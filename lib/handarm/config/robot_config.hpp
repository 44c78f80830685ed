// A robot description file (YAML): which URDF, what is mounted on it, and the named joint groups over it.
//
//   urdf: puma560_salisbury.urdf        # relative to this file, or package://PKG/...
//   package_paths: [../ros_ws/src]      # optional: where package:// URIs are found, relative to this file
//   attach:                             # optional: parts from other URDFs, each fixed on a link
//     - urdf: package://allegro_hand_description/urdf/allegro_right.urdf
//       to: tool0                       # the link it is fixed on
//       xyz: [0, 0, 0.01]               # optional: the part's root in that link's frame (m, rad)
//       rpy: [0, 0, 1.5708]
//       prefix: hand_                   # optional: before each of its link and joint names
//   groups:                             # over the whole robot, with the parts' prefixed names
//     arm: {from: base_link, to: flange} # every moving joint on a chain of links
//     finger1: [f1_joint1, f1_joint2, f1_joint3]
#pragma once

#include <stdexcept>
#include <string>

#include "handarm/model/compose.hpp"
#include "handarm/model/model.hpp"

namespace handarm::config {

// A config file error: "FILE:LINE:COL: KEY: what", LINE and COL 1-based.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RobotDescription {
  struct Part {
    std::string urdf;  // as written (a package:// URI is resolved when the robot is loaded)
    model::Mount mount;
    std::string key;  // "FILE: attach[i]", for its errors
  };
  std::string path;
  std::string urdf;                                     // as written
  std::vector<model::PackageSearchPath> package_paths;  // resolved against the description file's folder
  std::vector<Part> attach;
  std::vector<model::GroupSpec> groups;
};

RobotDescription loadRobotDescription(const std::string& path);

// Where package:// URIs are found: `package_paths` (a --package-path flag's folders) first, then those
// of HANDARM_PACKAGE_PATH (which `handarm-run --package-path` sets for its processes), then `description`'s,
// then ROS_PACKAGE_PATH's and AMENT_PREFIX_PATH's.
model::PackageResolver packageResolver(const std::vector<std::string>& package_paths,
                                       const std::vector<model::PackageSearchPath>& description = {});

// Puts `package_paths` (made absolute) before HANDARM_PACKAGE_PATH's folders, in this process's environment
// and so its children's; throws ConfigError for one that is not a folder.
void exportPackagePaths(const std::vector<std::string>& package_paths);

// The URDF files a description names (its own, then its parts'), found as loadRobot finds them.
std::vector<std::string> descriptionUrdfFiles(const std::string& path,
                                              const std::vector<std::string>& package_paths = {});

// Loads the description and builds the model; model errors become ConfigErrors naming the file.
model::Model loadRobot(const std::string& path, const std::vector<std::string>& package_paths = {});

// A URDF file gives a model without groups; a .yaml/.yml robot description adds them.
model::Model loadRobotOrUrdf(const std::string& path, const std::vector<std::string>& package_paths = {});

}  // namespace handarm::config
