#include "handarm/model/package_resolver.hpp"

#include <cstdlib>
#include <filesystem>
#include <system_error>
#include <utility>

#include "handarm/model/model.hpp"

namespace handarm::model {
namespace {

namespace fs = std::filesystem;

bool isFolder(const fs::path& path) {
  std::error_code error;
  return fs::is_directory(path, error);
}

bool isRegularFile(const fs::path& path) {
  std::error_code error;
  return fs::is_regular_file(path, error);
}

// Where package `name` is under `place`, or "" if not there.
fs::path packageIn(const PackageSearchPath& place, const std::string& name) {
  const fs::path folder = place.folder;
  switch (place.layout) {
    case PackageSearchPath::Layout::kPrefix:
      return isFolder(folder / "share" / name) ? folder / "share" / name : fs::path();
    case PackageSearchPath::Layout::kRos:
      if (folder.lexically_normal().filename() == name && isFolder(folder)) return folder;
      return isRegularFile(folder / name / "package.xml") ? folder / name : fs::path();
    case PackageSearchPath::Layout::kHolding:
      if (folder.lexically_normal().filename() == name && isFolder(folder)) return folder;
      return isFolder(folder / name) ? folder / name : fs::path();
  }
  return {};
}

// How a place was looked in, for the message that lists them all.
std::string describePlace(const PackageSearchPath& place, const std::string& name) {
  switch (place.layout) {
    case PackageSearchPath::Layout::kPrefix: return (fs::path(place.folder) / "share" / name).string();
    case PackageSearchPath::Layout::kRos: return (fs::path(place.folder) / name / "package.xml").string();
    case PackageSearchPath::Layout::kHolding: break;
  }
  return (fs::path(place.folder) / name).string();
}

// The folders above the URDF, nearest first, that are package `name` (hold a package.xml).
fs::path enclosingPackage(const fs::path& urdf_path, const std::string& name) {
  std::error_code error;
  fs::path folder = fs::absolute(urdf_path, error).parent_path();
  for (; !folder.empty(); folder = folder.parent_path()) {
    if (folder.filename() == name && isRegularFile(folder / "package.xml")) return folder;
    if (folder == folder.root_path()) break;
  }
  return {};
}

ModelError notFound(const std::string& what, const std::string& uri, const std::string& detail) {
  return ModelError(ModelError::Code::kFileNotFound, what + " '" + uri + "': " + detail);
}

}  // namespace

std::vector<std::string> splitPathList(const char* value) {
  std::vector<std::string> entries;
  if (value == nullptr) return entries;
  std::string entry;
  for (const char* c = value;; ++c) {
    if (*c == ':' || *c == '\0') {
      if (!entry.empty()) entries.push_back(entry);
      entry.clear();
      if (*c == '\0') break;
    } else {
      entry += *c;
    }
  }
  return entries;
}

PackageResolver::PackageResolver(std::vector<PackageSearchPath> folders) : folders_(std::move(folders)) {
  for (const PackageSearchPath& place : folders_) {
    if (place.layout != PackageSearchPath::Layout::kHolding) continue;  // ROS's variables may name absent folders
    if (!isFolder(place.folder)) {
      std::error_code error;
      const bool exists = fs::exists(place.folder, error);
      throw ModelError(ModelError::Code::kFileNotFound, place.origin + ": the package path '" + place.folder + "' " +
                                                            (exists ? "is not a folder" : "does not exist"));
    }
  }
}

PackageResolver PackageResolver::fromEnvironment(const std::vector<PackageSearchPath>& explicit_folders) {
  std::vector<PackageSearchPath> folders = explicit_folders;
  for (const std::string& entry : splitPathList(std::getenv("ROS_PACKAGE_PATH")))
    folders.push_back({entry, "ROS_PACKAGE_PATH", PackageSearchPath::Layout::kRos});
  for (const std::string& entry : splitPathList(std::getenv("AMENT_PREFIX_PATH")))
    folders.push_back({entry, "AMENT_PREFIX_PATH", PackageSearchPath::Layout::kPrefix});
  return PackageResolver(std::move(folders));
}

std::vector<PackageSearchPath> PackageResolver::tagged(const std::vector<std::string>& folders,
                                                       const std::string& origin) {
  std::vector<PackageSearchPath> out;
  for (const std::string& folder : folders) out.push_back({folder, origin, PackageSearchPath::Layout::kHolding});
  return out;
}

std::string PackageResolver::resolve(const std::string& uri, const std::string& urdf_path,
                                     const std::string& what) const {
  const std::string package_scheme = "package://", file_scheme = "file://";
  fs::path resolved;
  if (uri.rfind(package_scheme, 0) == 0) {
    const std::string rest = uri.substr(package_scheme.size());
    const size_t slash = rest.find('/');
    const std::string name = rest.substr(0, slash);
    const fs::path inside = slash == std::string::npos ? fs::path() : fs::path(rest.substr(slash + 1));
    if (name.empty() || inside.empty() || name == "." || name == "..") {
      throw ModelError(ModelError::Code::kMalformedUrdf,
                       what + " '" + uri + "': a package URI is package://PACKAGE/PATH");
    }
    // A URI stays inside its package: package://p/../../etc/passwd names no file of p.
    const fs::path normal = inside.lexically_normal();
    if (normal.is_absolute() || normal.empty() || *normal.begin() == "..") {
      throw ModelError(ModelError::Code::kMalformedUrdf,
                       what + " '" + uri + "': the path leaves the package '" + name + "' (through '..')");
    }
    fs::path package;
    std::string looked;
    for (const PackageSearchPath& place : folders_) {
      package = packageIn(place, name);
      if (!package.empty()) break;
      looked += "\n  " + describePlace(place, name) + " (" + place.origin + ")";
    }
    if (package.empty()) package = enclosingPackage(urdf_path, name);
    if (package.empty()) {
      looked += "\n  the folders above " + urdf_path + " (a folder '" + name + "' holding a package.xml)";
      throw notFound(what, uri,
                     "package '" + name + "' not found; looked in:" + looked +
                         "\n(add its folder with --package-path, package_paths: or ROS_PACKAGE_PATH)");
    }
    resolved = package / normal;
  } else {
    const fs::path path = uri.rfind(file_scheme, 0) == 0 ? fs::path(uri.substr(file_scheme.size())) : fs::path(uri);
    resolved = path.is_absolute() ? path : fs::path(urdf_path).parent_path() / path;
  }
  if (!isRegularFile(resolved)) throw notFound(what, uri, "no such file " + resolved.string());
  return resolved.lexically_normal().string();
}

}  // namespace handarm::model
