// package:// URIs resolved as ROS does (ROS_PACKAGE_PATH, AMENT_PREFIX_PATH, explicit folders, the URDF's own
// package), and every way a URI or a search folder can be wrong named in the error.
#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "handarm/config/robot_config.hpp"
#include "handarm/model/model.hpp"
#include "test_files.hpp"

namespace handarm::model {
namespace {

namespace fs = std::filesystem;
using Code = ModelError::Code;

// A robot whose one link has the mesh `uri`.
std::string robotWithMesh(const std::string& uri) {
  return "<robot name='r'><link name='palm'><collision><geometry><mesh filename='" + uri +
         "'/></geometry></collision></link></robot>";
}

void writeFile(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

// A package folder `name` under `parent`, with a package.xml and meshes/tip.stl.
fs::path makePackage(const fs::path& parent, const std::string& name) {
  writeFile(parent / name / "package.xml", "<package format='2'><name>" + name + "</name></package>");
  writeFile(parent / name / "meshes" / "tip.stl", "solid tip\nendsolid tip\n");
  return parent / name;
}

// Sets (or, for nullptr, clears) an environment variable for the test's length.
class ScopedEnvironment {
 public:
  ScopedEnvironment(const char* name, const char* value) : name_(name) {
    if (const char* old = getenv(name)) old_ = old, had_ = true;
    value ? setenv(name, value, 1) : unsetenv(name);
  }
  ~ScopedEnvironment() { had_ ? setenv(name_, old_.c_str(), 1) : unsetenv(name_); }

 private:
  const char* name_;
  std::string old_;
  bool had_ = false;
};

class PackagePaths : public ::testing::Test {
 protected:
  void SetUp() override { root_ = test::temporaryDirectory("packages"); }
  void TearDown() override { fs::remove_all(root_); }

  // Loads a URDF at ROOT/robot/robot.urdf (outside every package) holding the mesh `uri`.
  Model load(const std::string& uri, const PackageResolver& packages) {
    writeFile(root_ / "robot" / "robot.urdf", robotWithMesh(uri));
    return Model::fromUrdfFile((root_ / "robot" / "robot.urdf").string(), {}, packages);
  }
  std::string meshPath(const Model& model) { return model.frame(0).collisions.at(0).mesh_path; }
  std::string message(const std::function<void()>& call, Code code) {
    try {
      call();
    } catch (const ModelError& e) {
      EXPECT_EQ(e.code(), code) << e.what();
      return e.what();
    }
    ADD_FAILURE() << "no ModelError";
    return "";
  }

  fs::path root_;
  ScopedEnvironment ros_{"ROS_PACKAGE_PATH", nullptr}, ament_{"AMENT_PREFIX_PATH", nullptr},
      handarm_{"HANDARM_PACKAGE_PATH", nullptr};
};

TEST_F(PackagePaths, RosPackagePathFindsAFolderHoldingThePackageOrThePackageItself) {
  const fs::path hand = makePackage(root_ / "ws" / "src", "hand_description");
  const std::string expected = (hand / "meshes" / "tip.stl").string();
  for (const fs::path& entry : {root_ / "ws" / "src", hand}) {
    const std::string value = "/nonexistent:" + entry.string();
    ScopedEnvironment ros("ROS_PACKAGE_PATH", value.c_str());
    EXPECT_EQ(meshPath(load("package://hand_description/meshes/tip.stl", PackageResolver::fromEnvironment())), expected)
        << value;
  }
  // A folder named like the package but without a package.xml is no package to ROS.
  fs::remove(hand / "package.xml");
  const std::string value = (root_ / "ws" / "src").string();
  ScopedEnvironment ros("ROS_PACKAGE_PATH", value.c_str());
  EXPECT_NE(message([&] { load("package://hand_description/meshes/tip.stl", PackageResolver::fromEnvironment()); },
                    Code::kFileNotFound)
                .find("package 'hand_description' not found"),
            std::string::npos);
}

TEST_F(PackagePaths, AmentPrefixPathFindsShareOfThePrefix) {
  const fs::path hand = makePackage(root_ / "install" / "share", "hand_description");
  const std::string value = (root_ / "install").string();
  ScopedEnvironment ament("AMENT_PREFIX_PATH", value.c_str());
  EXPECT_EQ(meshPath(load("package://hand_description/meshes/tip.stl", PackageResolver::fromEnvironment())),
            (hand / "meshes" / "tip.stl").string());
}

TEST_F(PackagePaths, ExplicitFoldersComeFirstAndTwoPackagesResolveEach) {
  const fs::path first = makePackage(root_ / "a", "hand");
  makePackage(root_ / "b", "hand");  // the same name later on ROS_PACKAGE_PATH: the explicit one wins
  const fs::path arm = makePackage(root_ / "b", "arm");
  const std::string value = (root_ / "b").string();
  ScopedEnvironment ros("ROS_PACKAGE_PATH", value.c_str());
  const PackageResolver packages =
      PackageResolver::fromEnvironment(PackageResolver::tagged({(root_ / "a").string()}, "--package-path"));
  EXPECT_EQ(meshPath(load("package://hand/meshes/tip.stl", packages)), (first / "meshes" / "tip.stl").string());
  EXPECT_EQ(meshPath(load("package://arm/meshes/tip.stl", packages)), (arm / "meshes" / "tip.stl").string());
}

TEST_F(PackagePaths, TheUrdfsOwnPackageIsFoundWithoutAnyPath) {
  const fs::path hand = makePackage(root_, "hand_description");
  writeFile(hand / "urdf" / "hand.urdf", robotWithMesh("package://hand_description/meshes/tip.stl"));
  const Model model = Model::fromUrdfFile((hand / "urdf" / "hand.urdf").string(), {}, PackageResolver());
  EXPECT_EQ(meshPath(model), (hand / "meshes" / "tip.stl").string());
}

TEST_F(PackagePaths, AMissingPackageNamesThePackageAndEveryPlaceLooked) {
  const std::string ros = (root_ / "ros").string(), ament = (root_ / "prefix").string();
  fs::create_directories(ros);
  ScopedEnvironment ros_path("ROS_PACKAGE_PATH", ros.c_str());
  ScopedEnvironment ament_path("AMENT_PREFIX_PATH", ament.c_str());
  fs::create_directories(root_ / "mine");
  const PackageResolver packages =
      PackageResolver::fromEnvironment(PackageResolver::tagged({(root_ / "mine").string()}, "--package-path"));
  const std::string what = message([&] { load("package://gripper/meshes/tip.stl", packages); }, Code::kFileNotFound);
  for (const std::string& part :
       {std::string("robot.urdf: link 'palm' has the mesh 'package://gripper/meshes/tip.stl': package 'gripper' "
                    "not found; looked in:"),
        (root_ / "mine" / "gripper").string() + " (--package-path)", ros + "/gripper/package.xml (ROS_PACKAGE_PATH)",
        ament + "/share/gripper (AMENT_PREFIX_PATH)",
        "the folders above " + (root_ / "robot" / "robot.urdf").string()}) {
    EXPECT_NE(what.find(part), std::string::npos) << "missing '" << part << "' in: " << what;
  }
}

TEST_F(PackagePaths, AFileMissingInsideAFoundPackageIsNamed) {
  const fs::path hand = makePackage(root_, "hand");
  const PackageResolver packages(PackageResolver::tagged({root_.string()}, "--package-path"));
  EXPECT_NE(message([&] { load("package://hand/meshes/palm.stl", packages); }, Code::kFileNotFound)
                .find("'package://hand/meshes/palm.stl': no such file " + (hand / "meshes" / "palm.stl").string()),
            std::string::npos);
}

TEST_F(PackagePaths, AUriThatLeavesItsPackageIsRefused) {
  makePackage(root_, "hand");
  writeFile(root_ / "secret.stl", "solid s\nendsolid s\n");
  const PackageResolver packages(PackageResolver::tagged({root_.string()}, "--package-path"));
  EXPECT_NE(message([&] { load("package://hand/../secret.stl", packages); }, Code::kMalformedUrdf)
                .find("'package://hand/../secret.stl': the path leaves the package 'hand' (through '..')"),
            std::string::npos);
  EXPECT_NE(message([&] { load("package://hand/meshes/../../../secret.stl", packages); }, Code::kMalformedUrdf)
                .find("leaves the package"),
            std::string::npos);
  // `..` that stays inside is an ordinary path.
  EXPECT_NO_THROW(load("package://hand/meshes/../meshes/tip.stl", packages));
  for (const char* uri : {"package://", "package://hand", "package://hand/", "package://../x.stl"}) {
    EXPECT_NE(message([&] { load(uri, packages); }, Code::kMalformedUrdf).find("package://PACKAGE/PATH"),
              std::string::npos)
        << uri;
  }
}

TEST_F(PackagePaths, APackagePathThatIsAFileOrMissingIsRefused) {
  writeFile(root_ / "file.txt", "x");
  EXPECT_EQ(
      message([&] { PackageResolver(PackageResolver::tagged({(root_ / "file.txt").string()}, "--package-path")); },
              Code::kFileNotFound),
      "--package-path: the package path '" + (root_ / "file.txt").string() + "' is not a folder");
  EXPECT_EQ(message([&] { PackageResolver(PackageResolver::tagged({(root_ / "none").string()}, "--package-path")); },
                    Code::kFileNotFound),
            "--package-path: the package path '" + (root_ / "none").string() + "' does not exist");
  // ROS's variables may hold folders that are gone (a deleted workspace): no error for those.
  const std::string value = (root_ / "file.txt").string() + ":" + (root_ / "none").string();
  ScopedEnvironment ros("ROS_PACKAGE_PATH", value.c_str());
  EXPECT_NO_THROW(PackageResolver::fromEnvironment());
}

TEST_F(PackagePaths, FileUrisAndRelativePathsAsBefore) {
  writeFile(root_ / "robot" / "meshes" / "tip.stl", "solid tip\nendsolid tip\n");
  const std::string absolute = (root_ / "robot" / "meshes" / "tip.stl").string();
  EXPECT_EQ(meshPath(load("meshes/tip.stl", PackageResolver())), absolute);
  EXPECT_EQ(meshPath(load("file://" + absolute, PackageResolver())), absolute);
}

TEST_F(PackagePaths, ARobotDescriptionsPackagePathsAndHandarmPackagePath) {
  const fs::path hand = makePackage(root_ / "vendor", "hand");
  writeFile(root_ / "robot" / "robot.urdf", robotWithMesh("package://hand/meshes/tip.stl"));
  writeFile(root_ / "robot" / "robot.yaml", "urdf: robot.urdf\npackage_paths: [../vendor]\n");
  const Model model = config::loadRobot((root_ / "robot" / "robot.yaml").string());
  EXPECT_EQ(meshPath(model), (hand / "meshes" / "tip.stl").string());

  writeFile(root_ / "robot" / "bad.yaml", "urdf: robot.urdf\npackage_paths: [../nowhere]\n");
  try {
    config::loadRobot((root_ / "robot" / "bad.yaml").string());
    ADD_FAILURE() << "no ConfigError";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml:2:17: package_paths[0]: the package path '"), std::string::npos)
        << e.what();
  }

  // handarm-run --package-path hands its folders to the run's processes through HANDARM_PACKAGE_PATH.
  config::exportPackagePaths({(root_ / "vendor").string()});
  EXPECT_EQ(std::string(getenv("HANDARM_PACKAGE_PATH")), (root_ / "vendor").string());
  EXPECT_EQ(meshPath(config::loadRobotOrUrdf((root_ / "robot" / "robot.urdf").string())),
            (hand / "meshes" / "tip.stl").string());
  try {
    config::exportPackagePaths({(root_ / "robot" / "robot.urdf").string()});
    ADD_FAILURE() << "no ConfigError";
  } catch (const config::ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "--package-path: the package path '" + (root_ / "robot" / "robot.urdf").string() + "' is not a folder");
  }
}

}  // namespace
}  // namespace handarm::model
