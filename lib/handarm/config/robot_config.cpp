#include "handarm/config/robot_config.hpp"

#include <cstdlib>
#include <filesystem>

#include "handarm/config/yaml_reader.hpp"
#include "handarm/io/quoting.hpp"

namespace handarm::config {
namespace {

constexpr double kMaxMountOffset = 1e3;  // m, as a URDF origin
constexpr double kMaxMountAngle = 1e3;   // rad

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
  root.allowOnly({"urdf", "package_paths", "attach", "groups"});
  RobotDescription description;
  description.path = path;
  const auto relative = [&](const std::filesystem::path& file) {
    return file.is_absolute() ? file.string() : (std::filesystem::path(path).parent_path() / file).string();
  };
  description.urdf = root.required("urdf").string();
  if (const auto parts = root.optional("attach")) {
    if (!parts->isSequence()) parts->fail("expected a list of parts, each {urdf, to, xyz, rpy, prefix}");
    const std::vector<YamlNode> items = parts->items();
    for (size_t i = 0; i < items.size(); ++i) {
      const YamlNode& item = items[i];
      item.allowOnly({"urdf", "to", "xyz", "rpy", "prefix"});
      RobotDescription::Part part;
      part.urdf = item.required("urdf").string();
      part.mount.link = item.required("to").string();
      const Eigen::Vector3d xyz = item.vector3("xyz", Eigen::Vector3d::Zero(), -kMaxMountOffset, kMaxMountOffset);
      const Eigen::Vector3d rpy = item.vector3("rpy", Eigen::Vector3d::Zero(), -kMaxMountAngle, kMaxMountAngle);
      part.mount.origin = Eigen::Translation3d(xyz) * Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                          Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX());  // URDF's fixed-axis roll, pitch, yaw
      part.mount.prefix = item.string("prefix", "");
      part.key = path + ": attach[" + std::to_string(i) + "]";
      description.attach.push_back(std::move(part));
    }
  }
  if (const auto folders = root.optional("package_paths")) {
    if (!folders->isSequence()) folders->fail("expected a list of folders");
    for (const YamlNode& folder : folders->items()) {
      const std::string resolved = relative(folder.string());
      std::error_code error;
      if (!std::filesystem::is_directory(resolved, error))
        folder.fail("the package path " + io::quoted(resolved, io::kQuotedPathCharacters) + " is not a folder");
      description.package_paths.push_back(
          {resolved, path + ": package_paths", model::PackageSearchPath::Layout::kHolding});
    }
  }
  if (const auto groups = root.optional("groups")) {
    for (const auto& [name, group] : groups->entries()) description.groups.push_back(readGroup(name, group));
  }
  return description;
}

model::PackageResolver packageResolver(const std::vector<std::string>& package_paths,
                                       const std::vector<model::PackageSearchPath>& description) {
  std::vector<model::PackageSearchPath> folders = model::PackageResolver::tagged(package_paths, "--package-path");
  for (const model::PackageSearchPath& folder : model::PackageResolver::tagged(
           model::splitPathList(std::getenv("HANDARM_PACKAGE_PATH")), "HANDARM_PACKAGE_PATH"))
    folders.push_back(folder);
  folders.insert(folders.end(), description.begin(), description.end());
  return model::PackageResolver::fromEnvironment(folders);
}

void exportPackagePaths(const std::vector<std::string>& package_paths) {
  if (package_paths.empty()) return;
  std::string value;
  for (const std::string& folder : package_paths) {
    std::error_code error;
    if (!std::filesystem::is_directory(folder, error)) {
      throw ConfigError("--package-path: the package path " + io::quoted(folder, io::kQuotedPathCharacters) + " " +
                        (std::filesystem::exists(folder, error) ? "is not a folder" : "does not exist"));
    }
    value += (value.empty() ? "" : ":") + std::filesystem::absolute(folder).lexically_normal().string();
  }
  const char* previous = std::getenv("HANDARM_PACKAGE_PATH");
  if (previous != nullptr && *previous != '\0') value += std::string(":") + previous;
  ::setenv("HANDARM_PACKAGE_PATH", value.c_str(), 1);
}

std::vector<std::string> descriptionUrdfFiles(const std::string& path, const std::vector<std::string>& package_paths) {
  const RobotDescription description = loadRobotDescription(path);
  const model::PackageResolver packages = packageResolver(package_paths, description.package_paths);
  try {
    std::vector<std::string> files{packages.resolve(description.urdf, path, "urdf")};
    for (const RobotDescription::Part& part : description.attach)
      files.push_back(packages.resolve(part.urdf, path, "urdf"));
    return files;
  } catch (const model::ModelError& e) {
    throw ConfigError(path + ": " + e.what());
  }
}

model::Model loadRobot(const std::string& path, const std::vector<std::string>& package_paths) {
  const RobotDescription description = loadRobotDescription(path);
  const model::PackageResolver packages = packageResolver(package_paths, description.package_paths);
  const auto urdf = [&](const std::string& uri, const std::string& what) {
    return model::Model::fromUrdfFile(packages.resolve(uri, path, what), {}, packages);
  };
  std::string key = path;
  try {
    if (description.attach.empty()) {
      return model::Model::fromUrdfFile(packages.resolve(description.urdf, path, "urdf"), description.groups, packages);
    }
    model::Model robot = urdf(description.urdf, "urdf");
    for (size_t i = 0; i < description.attach.size(); ++i) {
      const RobotDescription::Part& part = description.attach[i];
      key = part.key;
      const bool last = i + 1 == description.attach.size();
      robot = model::mount(robot, urdf(part.urdf, "urdf"), part.mount,
                           last ? description.groups : std::vector<model::GroupSpec>{});
    }
    return robot;
  } catch (const model::ModelError& e) {
    throw ConfigError(key + ": " + e.what());
  }
}

model::Model loadRobotOrUrdf(const std::string& path, const std::vector<std::string>& package_paths) {
  const std::string extension = std::filesystem::path(path).extension().string();
  if (extension == ".yaml" || extension == ".yml") return loadRobot(path, package_paths);
  return model::Model::fromUrdfFile(path, {}, packageResolver(package_paths));
}

}  // namespace handarm::config
