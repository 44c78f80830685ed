#include "handarm/config/robot_config.hpp"

#include <filesystem>

#include "handarm/config/yaml_reader.hpp"

namespace handarm::config {
namespace {

model::GroupSpec readGroup(const std::string& name, const YamlNode& node) {
  model::GroupSpec spec;
  spec.name = name;
  if (node.isSequence()) {
    for (const YamlNode& joint : node.items()) spec.joints.push_back(joint.string());
    if (spec.joints.empty()) node.fail("an empty list of joints");
  } else if (node.isMap()) {
    node.allowOnly({"from", "to"});
    if (!node.has("from") || !node.has("to")) node.fail("a chain needs both 'from' and 'to' links");
    spec.chain_from = node.required("from").string();
    spec.chain_to = node.required("to").string();
  } else {
    node.fail("expected a list of joint names or {from: LINK, to: LINK}");
  }
  return spec;
}

}  // namespace

RobotDescription loadRobotDescription(const std::string& path) {
  const YamlNode root = YamlNode::loadFile(path);
  root.allowOnly({"urdf", "groups"});
  RobotDescription description;
  const std::filesystem::path urdf = root.required("urdf").string();
  description.urdf_path =
      urdf.is_absolute() ? urdf.string() : (std::filesystem::path(path).parent_path() / urdf).string();
  if (const auto groups = root.optional("groups")) {
    for (const auto& [name, group] : groups->entries()) description.groups.push_back(readGroup(name, group));
  }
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
