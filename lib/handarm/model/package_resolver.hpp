// Where the files a URDF names (meshes) are: `package://PKG/REST` looked up as ROS does, `file://PATH`,
// and plain paths relative to the URDF. A package is found in the folders given explicitly (a robot
// description's `package_paths:`, a `--package-path` flag, Python's `package_paths=`), then in
// ROS_PACKAGE_PATH (a folder named PKG, or one holding PKG/package.xml), then in AMENT_PREFIX_PATH
// (<prefix>/share/PKG), and last in the URDF's own ancestors (the package that holds it).
#pragma once

#include <string>
#include <vector>

namespace handarm::model {

// One place to look for packages, and where it came from ("--package-path", "ROS_PACKAGE_PATH", ...):
// an error names both. How PKG is found there:
//   kHolding  the folder itself if it is named PKG, else FOLDER/PKG (explicit folders)
//   kRos      the folder itself if it is named PKG, else FOLDER/PKG if it holds a package.xml
//   kPrefix   FOLDER/share/PKG (an ament or cmeel install prefix)
struct PackageSearchPath {
  enum class Layout { kHolding, kRos, kPrefix };
  std::string folder;
  std::string origin;
  Layout layout = Layout::kHolding;
};

// The entries of a colon-separated list such as ROS_PACKAGE_PATH (null: none), empty ones left out.
std::vector<std::string> splitPathList(const char* value);

class PackageResolver {
 public:
  // Only the explicit folders (ROS's variables ignored).
  explicit PackageResolver(std::vector<PackageSearchPath> folders = {});
  // The explicit folders first, then those of ROS_PACKAGE_PATH and AMENT_PREFIX_PATH.
  static PackageResolver fromEnvironment(const std::vector<PackageSearchPath>& explicit_folders = {});

  // `folders` with `origin`, e.g. the entries of a `--package-path` flag.
  static std::vector<PackageSearchPath> tagged(const std::vector<std::string>& folders, const std::string& origin);

  // The existing regular file that `uri` names, in a URDF at `urdf_path`. Throws ModelError
  // (kFileNotFound) naming `uri`, the package and every place looked, or (kMalformedUrdf) for a URI that
  // leaves its package through `..` or is no file at all. `what` names the element for the message
  // ("link 'palm' has the mesh").
  std::string resolve(const std::string& uri, const std::string& urdf_path, const std::string& what) const;

  const std::vector<PackageSearchPath>& folders() const { return folders_; }

 private:
  std::vector<PackageSearchPath> folders_;
};

}  // namespace handarm::model
