#include "handarm/runtime/robot_fingerprint.hpp"

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <vector>

#include "handarm/config/robot_config.hpp"

namespace handarm::runtime {
namespace {

void mix(uint64_t& hash, const std::string& bytes) {
  for (const unsigned char byte : bytes) {
    hash ^= byte;
    hash *= 0x100000001b3ULL;
  }
  hash ^= 0xff;  // a separator: "ab" + "c" differs from "a" + "bc"
  hash *= 0x100000001b3ULL;
}

}  // namespace

std::vector<std::string> robotFiles(const std::string& robot) {
  std::vector<std::string> files = {robot};
  const std::string extension = std::filesystem::path(robot).extension().string();
  if (extension == ".yaml" || extension == ".yml") {
    for (const std::string& urdf : config::descriptionUrdfFiles(robot)) files.push_back(urdf);
  }
  return files;
}

std::string robotFingerprint(const std::string& robot) {
  uint64_t hash = 0xcbf29ce484222325ULL;
  for (const std::string& file : robotFiles(robot)) {
    // The bytes alone: the launcher and the processes may name the same file by different paths (a
    // relative config path, resolved from the launcher's folder there and from --config-dir here).
    std::ifstream in(file, std::ios::binary);
    mix(hash, std::string(std::istreambuf_iterator<char>(in), {}));
  }
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(hash));
  return text;
}

void checkRobotFingerprint(const std::string& robot, const std::string& expected) {
  if (!expected.empty() && robotFingerprint(robot) != expected) {
    throw std::invalid_argument(robot + ": the robot changed since handarm-run checked it; start the run again");
  }
}

}  // namespace handarm::runtime
