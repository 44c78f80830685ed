#include "handarm/config/robot_config.hpp"

#include <filesystem>

#include <yaml-cpp/yaml.h>

namespace handarm::config {
namespace {

std::string location(const std::string& file, const YAML::Mark& mark) {
  if (mark.line < 0) return file;
  return file + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
}

[[noreturn]] void fail(const std::string& file, const YAML::Node& node, const std::string& key,
                       const std::string& what) {
  throw ConfigError(location(file, node.Mark()) + ": " + key + ": " + what);
}

std::string scalar(const std::string& file, const YAML::Node& node, const std::string& key) {
  if (!node.IsScalar()) fail(file, node, key, "expected a string");
  return node.Scalar();
}

model::GroupSpec readGroup(const std::string& file, const std::string& name, const YAML::Node& node) {
  const std::string key = "groups." + name;
  model::GroupSpec spec;
  spec.name = name;
  if (node.IsSequence()) {
    for (const YAML::Node& joint : node) spec.joints.push_back(scalar(file, joint, key));
    if (spec.joints.empty()) fail(file, node, key, "an empty list of joints");
  } else if (node.IsMap()) {
    for (const auto& entry : node) {
      const std::string field = entry.first.Scalar();
      if (field == "from") {
        spec.chain_from = scalar(file, entry.second, key + ".from");
      } else if (field == "to") {
        spec.chain_to = scalar(file, entry.second, key + ".to");
      } else {
        fail(file, entry.first, key + "." + field, "unknown key (expected from, to)");
      }
    }
    if (spec.chain_from.empty() || spec.chain_to.empty()) {
      fail(file, node, key, "a chain needs both 'from' and 'to' links");
    }
  } else {
    fail(file, node, key, "expected a list of joint names or {from: LINK, to: LINK}");
  }
  return spec;
}

}  // namespace

RobotDescription loadRobotDescription(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError(path + ": cannot open robot description");
  } catch (const YAML::Exception& e) {
    throw ConfigError(location(path, e.mark) + ": " + e.msg);
  }
  if (!root.IsMap()) fail(path, root, "(top level)", "expected a map with keys urdf, groups");
  RobotDescription description;
  for (const auto& entry : root) {
    const std::string key = entry.first.Scalar();
    if (key == "urdf") {
      const std::filesystem::path urdf = scalar(path, entry.second, key);
      description.urdf_path =
          urdf.is_absolute() ? urdf.string() : (std::filesystem::path(path).parent_path() / urdf).string();
    } else if (key == "groups") {
      if (!entry.second.IsMap()) fail(path, entry.second, key, "expected a map of group names");
      for (const auto& group : entry.second) {
        description.groups.push_back(readGroup(path, group.first.Scalar(), group.second));
      }
    } else {
      fail(path, entry.first, key, "unknown key (expected urdf, groups)");
    }
  }
  if (description.urdf_path.empty()) fail(path, root, "urdf", "missing: the robot's URDF file");
  return description;
}

model::Model loadRobot(const std::string& path) {
  const RobotDescription description = loadRobotDescription(path);
  try {
    return model::Model::fromUrdfFile(description.urdf_path, description.groups);
  } catch (const model::ModelError& e) {
    throw ConfigError(path + ": " + e.what());
  }
}

model::Model loadRobotOrUrdf(const std::string& path) {
  const std::string extension = std::filesystem::path(path).extension().string();
  if (extension == ".yaml" || extension == ".yml") return loadRobot(path);
  return model::Model::fromUrdfFile(path);
}

}  // namespace handarm::config
