// What a run's robot is made of, as handarm-run checked it: a fingerprint of the robot file's bytes
// (and, for a robot description, of its URDF's), which the launcher gives its processes so that a
// robot edited during the start is refused rather than run.
#pragma once

#include <string>
#include <vector>

namespace handarm::runtime {

// The robot file, and for a robot description the URDF it names.
std::vector<std::string> robotFiles(const std::string& robot);

// 16 hex digits (FNV-1a over the files' bytes).
std::string robotFingerprint(const std::string& robot);

// Throws std::invalid_argument naming the robot file if its fingerprint is not `expected`; "" checks
// nothing (a process started by hand).
void checkRobotFingerprint(const std::string& robot, const std::string& expected);

}  // namespace handarm::runtime
