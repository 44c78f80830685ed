// Collision meshes on both plants (issue 25 item 4): the same cube read from STL, OBJ and DAE (a DAE's
// unit and node transform applied, a mirroring scale undone); a fingertip whose only collision shape is a
// mesh presses a box and its force sensor reads the servo's force, as with a box primitive, on the ODE
// plant, and k d on the kinematic plant; a free block rests on a mesh fixed to the root; no step allocates
// when a fine mesh comes into contact; and the meshes a user can get wrong (empty, unreadable, another
// format, ten million or a million and one triangles, a vertex that is not finite, a zero scale), refused
// with their file named by both plants and by `handarm-run check` (exit 2), the 10-million-triangle STL at
// once and without reading it.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <thread>

#include <Eigen/Geometry>

#include "handarm/sim/kinematic_plant.hpp"
#include "handarm/sim/mesh_file.hpp"
#include "handarm/sim/plant.hpp"
#include "run_command.hpp"
#include "test_files.hpp"
#include "test_support.hpp"

namespace handarm::sim {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using detail::TriangleMesh;
using model::Model;
using test::CommandResult;
using test::runCommand;

const std::string kPackage = HANDARM_TEST_MESHES_DIR;  // the package handarm_test_meshes
const std::string kPusher = kPackage + "/urdf/pusher.urdf";
const std::string kRun = std::string(HANDARM_BIN_DIR) + "/handarm-run";
const std::string kCollision = "package://handarm_test_meshes/meshes/box.stl";
constexpr double kFaceX = 0.06;  // the tip's +x face at q = 0 (pusher.urdf)

// pusher.urdf with its collision mesh's URI replaced by `collision` (the URDF's own path still the
// source, so that its package is found), or by a box primitive of the cube's size if `collision` is "".
Model pusher(const std::string& collision) {
  std::string urdf = test::readFile(kPusher);
  const std::string mesh = "<mesh filename=\"" + kCollision + "\"/>";
  const size_t at = urdf.find(mesh);
  EXPECT_NE(at, std::string::npos);
  urdf.replace(at, mesh.size(),
               collision.empty() ? "<box size=\"0.02 0.02 0.02\"/>" : "<mesh filename=\"" + collision + "\"/>");
  return Model::fromUrdfString(urdf, {}, kPusher);
}

model::CollisionShape meshShape(const std::string& file, const Eigen::Vector3d& scale = Eigen::Vector3d::Ones()) {
  model::CollisionShape shape;
  shape.type = model::CollisionShape::Type::kMesh;
  shape.mesh_filename = file;
  shape.mesh_path = kPackage + "/meshes/" + file;
  shape.mesh_scale = scale;
  return shape;
}

// The volume the triangles enclose (divergence theorem): negative if they face inwards.
double enclosedVolume(const TriangleMesh& mesh) {
  double volume = 0.0;
  for (size_t t = 0; t < mesh.triangles.size(); t += 3) {
    Eigen::Vector3d corner[3];
    for (int k = 0; k < 3; ++k) {
      const float* v = &mesh.vertices[3 * mesh.triangles[t + k]];
      corner[k] = Eigen::Vector3d(v[0], v[1], v[2]);
    }
    volume += corner[0].dot(corner[1].cross(corner[2])) / 6.0;
  }
  return volume;
}

Eigen::AlignedBox3d bounds(const TriangleMesh& mesh) {
  Eigen::AlignedBox3d box;
  for (size_t v = 0; v < mesh.vertices.size(); v += 3) {
    box.extend(Eigen::Vector3d(mesh.vertices[v], mesh.vertices[v + 1], mesh.vertices[v + 2]));
  }
  return box;
}

TEST(MeshFile, TheSameCubeFromStlObjAndDae) {
  const Eigen::AlignedBox3d cube(Eigen::Vector3d::Constant(-0.01), Eigen::Vector3d::Constant(0.01));
  for (const char* file : {"box.stl", "box.obj", "box.dae"}) {
    SCOPED_TRACE(file);
    const TriangleMesh mesh = detail::readCollisionMesh(meshShape(file), "robot.urdf", "tip");
    EXPECT_EQ(mesh.triangles.size(), 3u * 12);
    EXPECT_LE((bounds(mesh).min() - cube.min()).norm(), 1e-8);
    EXPECT_LE((bounds(mesh).max() - cube.max()).norm(), 1e-8);
    EXPECT_NEAR(enclosedVolume(mesh), 8e-6, 1e-12);  // outwards, as the file has it
    // Scaled, and mirrored in z: the triangles still face outwards.
    const TriangleMesh scaled = detail::readCollisionMesh(meshShape(file, {2, 1, -0.5}), "robot.urdf", "tip");
    EXPECT_LE((bounds(scaled).max() - Eigen::Vector3d(0.02, 0.01, 0.005)).norm(), 1e-8);
    EXPECT_NEAR(enclosedVolume(scaled), 8e-6, 1e-12);
  }
  // An open mesh is taken as it is.
  const TriangleMesh open = detail::readCollisionMesh(meshShape("open_box.obj"), "robot.urdf", "tip");
  EXPECT_EQ(open.triangles.size(), 3u * 10);
}

struct Press {
  Eigen::Vector3d sensor_force;  // base frame: the box's force on the tip (and its weight)
  double servo_force;            // the slide's servo, along +x
  double speed;
  size_t contacts;
};

// The tip starts touching the face x = kFaceX of a static box, and its servo pushes with `push` N.
PlantConfig boxConfig() {
  PlantConfig config;
  config.initial_q = Eigen::VectorXd::Zero(1);
  config.sensors = {{"tip"}};
  BoxObject box;
  box.name = "block";
  box.size = Eigen::Vector3d::Constant(0.1);
  box.pose.translation() = Eigen::Vector3d(kFaceX + 0.05, 0, 0.1);
  config.environment.boxes.push_back(box);
  return config;
}

Press press(const Model& model, double push) {
  Plant plant(model, boxConfig());
  const Command command{Eigen::VectorXd::Constant(1, push / plant.gains().kp[0]), {}};
  for (int k = 0; k < 2000; ++k) plant.step(command);
  const State& state = plant.state();
  const int tip = model.frameIndex("tip");
  for (const Contact& contact : state.contacts) {
    EXPECT_EQ(contact.a.frame, tip);
    EXPECT_EQ(contact.b.object, 0);
  }
  return {state.sensors[0].force_base, state.torque[0], std::abs(state.velocity[0]), state.contacts.size()};
}

TEST(PlantMeshes, AMeshFingertipPressesABoxAndItsSensorReadsTheServoForce) {
  const double push = 5.0;
  const Press box = press(pusher(""), push);
  ASSERT_GT(box.contacts, 0u);
  ASSERT_GT(box.servo_force, 0.5 * push);
  for (const char* file : {"box.stl", "box.obj", "box.dae", "open_box.obj"}) {
    SCOPED_TRACE(file);
    const Press mesh = press(pusher(std::string("package://handarm_test_meshes/meshes/") + file), push);
    std::cout << file << ": sensor " << mesh.sensor_force.transpose() << " N, servo " << mesh.servo_force
              << " N, contacts " << mesh.contacts << "; the box primitive's sensor " << box.sensor_force.transpose()
              << " N\n";
    ASSERT_GT(mesh.contacts, 0u);
    EXPECT_LT(mesh.speed, 1e-4);
    // At rest, the box's push on the tip is the servo's force.
    EXPECT_NEAR(-mesh.sensor_force.x(), mesh.servo_force, 0.01 * mesh.servo_force);
    EXPECT_NEAR(mesh.sensor_force.x(), box.sensor_force.x(), 0.01 * push);
    EXPECT_NEAR(mesh.sensor_force.y(), 0.0, 0.01 * push);
  }
}

TEST(PlantMeshes, TheKinematicPlantPressesAMeshFingertipByItsDeepestVertex) {
  const Model model = pusher(kCollision);
  PlantConfig config = boxConfig();
  const double stiffness = config.environment.boxes[0].material.stiffness;
  config.initial_q[0] = 5e-4;  // 0.5 mm into the box
  KinematicPlant plant(model, config);
  const Eigen::VectorXd speed = Eigen::VectorXd::Constant(1, 0.01);
  for (int k = 0; k < 5; ++k) {
    const State& state = k == 0 ? plant.state() : plant.step({config.initial_q, speed});
    const double depth = state.q[0];  // the cube's vertices are floats: 0.01 to 2e-10 m
    ASSERT_EQ(state.contacts.size(), 1u);
    EXPECT_EQ(state.contacts[0].a.frame, model.frameIndex("tip"));
    EXPECT_NEAR(state.contacts[0].depth, depth, 1e-9);
    EXPECT_TRUE(state.sensors[0].contact);
    EXPECT_LE((state.sensors[0].force_base - Eigen::Vector3d(-stiffness * depth, 0, 0)).norm(), 1e-5);
  }
  // Drawn back clear of the box: no contact.
  config.initial_q[0] = -1e-3;
  const KinematicPlant clear(model, config);
  EXPECT_TRUE(clear.state().contacts.empty());
  EXPECT_EQ(clear.state().sensors[0].force_base, Eigen::Vector3d::Zero());
}

// A link fixed to the root collides by its mesh with a free object: a block falls on the base, a 20 x 20 x 2 cm
// slab (the cube scaled), and rests on it.
TEST(PlantMeshes, AFreeObjectRestsOnAMeshFixedToTheRoot) {
  std::string urdf = test::readFile(kPusher);
  const std::string base = "<link name=\"base_link\">";
  urdf.replace(urdf.find(base) + base.size(), 0,
               "<collision><geometry><mesh filename=\"" + kCollision + "\" scale=\"10 10 1\"/></geometry></collision>");
  PlantConfig config = boxConfig();
  config.environment.boxes.clear();
  config.environment.free_objects.push_back({"block",
                                             FreeObject::Shape::kBox,
                                             Eigen::Isometry3d(Eigen::Translation3d(-0.05, 0, 0.04)),
                                             Eigen::Vector3d::Constant(0.02),
                                             0,
                                             0,
                                             0.2,
                                             {}});
  Plant plant(Model::fromUrdfString(urdf, {}, kPusher), config);
  for (int k = 0; k < 1500; ++k) plant.step();
  const ObjectState& block = plant.state().objects[0];
  EXPECT_NEAR(block.pose.translation().z(), 0.02, 1e-3);  // the slab's top at 1 cm, the block's half height 1 cm
  EXPECT_LT(block.linear_velocity.norm(), 1e-3);
}

// A binary STL of a sphere of radius `radius` in `rings` x 2 `rings` quads (4 `rings`² - 4 `rings` triangles).
void writeSphereStl(const std::string& path, double radius, int rings) {
  const auto point = [&](int ring, int segment) {
    const double polar = M_PI * ring / rings, azimuth = M_PI * segment / rings;
    return Eigen::Vector3f(
        Eigen::Vector3d(std::sin(polar) * std::cos(azimuth), std::sin(polar) * std::sin(azimuth), std::cos(polar))
            .cast<float>() *
        static_cast<float>(radius));
  };
  std::vector<std::array<Eigen::Vector3f, 3>> triangles;
  for (int ring = 0; ring < rings; ++ring) {
    for (int segment = 0; segment < 2 * rings; ++segment) {
      const Eigen::Vector3f a = point(ring, segment), b = point(ring + 1, segment), c = point(ring + 1, segment + 1),
                            d = point(ring, segment + 1);
      if (ring > 0) triangles.push_back({a, b, d});
      if (ring < rings - 1) triangles.push_back({b, c, d});
    }
  }
  std::ofstream out(path, std::ios::binary);
  out << std::string(80, '\0');
  const auto count = static_cast<std::uint32_t>(triangles.size());
  out.write(reinterpret_cast<const char*>(&count), sizeof count);
  for (const auto& triangle : triangles) {
    const float normal[3] = {0, 0, 0};
    out.write(reinterpret_cast<const char*>(normal), sizeof normal);
    for (const Eigen::Vector3f& corner : triangle) out.write(reinterpret_cast<const char*>(corner.data()), 12);
    out.write("\0\0", 2);
  }
}

// A finely meshed fingertip from off contact into contact with a box's edge, a sphere, a plane and a free
// cylinder, each case in a thread of its own (OPCODE's arrays are per thread: a case must not grow them for
// the next).
TEST(PlantMeshes, StepDoesNotAllocateWhenAMeshComesIntoContact) {
  const std::string folder = test::temporaryDirectory("meshes");
  writeSphereStl(folder + "/sphere.stl", 0.01, 40);  // 6,240 triangles
  const Model model = pusher(folder + "/sphere.stl");
  for (const char* object : {"box edge", "sphere", "plane", "free cylinder"}) {
    SCOPED_TRACE(object);
    PlantConfig config = boxConfig();
    config.initial_q[0] = -0.003;
    config.gravity.setZero();
    Scene& scene = config.environment;
    const std::string name = object;
    if (name == "box edge") {
      scene.boxes[0].pose.translation().z() -= 0.05;  // its top edge at the tip's centre
    } else {
      scene.boxes.clear();
    }
    if (name == "sphere") scene.spheres.push_back({"ball", Eigen::Vector3d(kFaceX + 0.02, 0, 0.1), 0.02, {}});
    if (name == "plane") scene.planes.push_back({"wall", -Eigen::Vector3d::UnitX(), -kFaceX, {}});
    if (name == "free cylinder") {
      scene.free_objects.push_back({"can",
                                    FreeObject::Shape::kCylinder,
                                    Eigen::Isometry3d(Eigen::Translation3d(kFaceX + 0.02, 0, 0.1)),
                                    Eigen::Vector3d::Zero(),
                                    0.02,
                                    0.1,
                                    1.0,
                                    {}});
    }
    std::size_t allocations = 0, most_contacts = 0;
    std::thread([&] {
      Plant plant(model, config);
      const Command command{Eigen::VectorXd::Constant(1, 0.002), {}};
      const std::size_t before = test::allocationCount();
      for (int k = 0; k < 1000; ++k) most_contacts = std::max(most_contacts, plant.step(command).contacts.size());
      allocations = test::allocationCount() - before;
    }).join();
    EXPECT_EQ(allocations, 0u);
    EXPECT_GE(most_contacts, 1u);
  }
  fs::remove_all(folder);
}

// The message both plants give for `model`.
std::string geometryError(const Model& model) {
  std::string messages[2];
  for (int kinematic = 0; kinematic < 2; ++kinematic) {
    PlantConfig config = boxConfig();
    config.initial_q[0] = -0.01;
    config.type = kinematic ? PlantType::kKinematic : PlantType::kOde;
    try {
      makePlant(model, config);
      ADD_FAILURE() << "no error from the " << (kinematic ? "kinematic" : "ODE") << " plant";
    } catch (const PlantError& e) {
      EXPECT_EQ(e.code(), PlantError::Code::kInvalidGeometry);
      messages[kinematic] = e.what();
    }
  }
  EXPECT_EQ(messages[0], messages[1]);
  return messages[0];
}

// A binary STL whose header says 10,000,000 triangles, 500 MB long but sparse.
void writeHugeStl(const std::string& path) {
  const std::uint32_t triangles = 10000000;
  {
    std::ofstream out(path, std::ios::binary);
    out << std::string(80, '\0');
    out.write(reinterpret_cast<const char*>(&triangles), sizeof triangles);
  }
  fs::resize_file(path, 84 + 50ull * triangles);
}

class PlantMeshErrors : public ::testing::Test {
 protected:
  void SetUp() override { folder_ = test::temporaryDirectory("meshes"); }
  void TearDown() override { fs::remove_all(folder_); }
  std::string folder_;
};

TEST_F(PlantMeshErrors, AnEmptyOrUnreadableMesh) {
  const std::string prefix = kPusher + ": link 'tip' has the collision mesh 'package://handarm_test_meshes/meshes/";
  EXPECT_EQ(geometryError(pusher("package://handarm_test_meshes/meshes/empty.obj")),
            prefix + "empty.obj': " + kPackage + "/meshes/empty.obj: it has no triangles (an empty mesh)");
  EXPECT_EQ(geometryError(pusher("package://handarm_test_meshes/meshes/not_a_mesh.stl")),
            prefix + "not_a_mesh.stl': " + kPackage +
                "/meshes/not_a_mesh.stl: assimp cannot read it: Failed to determine STL storage representation for "
                "not_a_mesh.stl.");
  const std::string ply = folder_ + "/tip.ply";
  fs::copy_file(kPackage + "/meshes/box.obj", ply);
  EXPECT_EQ(geometryError(pusher(ply)), kPusher + ": link 'tip' has the collision mesh '" + ply + "': " + ply +
                                            ": not an STL, DAE or OBJ file (by its extension), the formats the plant "
                                            "reads");
  std::string urdf = test::readFile(kPusher);
  urdf.replace(urdf.find(kCollision) + kCollision.size() + 1, 0, " scale=\"1 0 1\"");
  EXPECT_EQ(geometryError(Model::fromUrdfString(urdf, {}, kPusher)),
            kPusher + ": link 'tip' collision mesh '" + kCollision +
                "' has the scale (1, 0, 1); each factor must be finite and not zero (a negative one mirrors)");
}

// The mesh of a link fixed to the root, which nothing can touch here (no free object, no self-collision), is
// not built but still read.
TEST_F(PlantMeshErrors, ABadMeshOnALinkFixedToTheRoot) {
  std::string urdf = test::readFile(kPusher);
  const std::string base = "<link name=\"base_link\">";
  urdf.replace(urdf.find(base) + base.size(), 0,
               "<collision><geometry><mesh filename=\"package://handarm_test_meshes/meshes/empty.obj\"/></geometry>"
               "</collision>");
  try {
    Plant plant(Model::fromUrdfString(urdf, {}, kPusher), boxConfig());
    FAIL() << "an empty mesh on the base";
  } catch (const PlantError& e) {
    EXPECT_EQ(std::string(e.what()), kPusher +
                                         ": link 'base_link' has the collision mesh "
                                         "'package://handarm_test_meshes/meshes/empty.obj': " +
                                         kPackage + "/meshes/empty.obj: it has no triangles (an empty mesh)");
  }
}

TEST_F(PlantMeshErrors, AVertexThatIsNotFinite) {
  const std::string far = folder_ + "/far.obj";
  std::ofstream(far) << "v 0 0 0\nv 1e39 0 0\nv 0 0.01 0\nf 1 2 3\n";  // 1e39: beyond a float
  EXPECT_EQ(geometryError(pusher(far)), kPusher + ": link 'tip' has the collision mesh '" + far + "': " + far +
                                            ": vertex 1 is (inf, 0, 0) in the file: not finite");
  // Finite in the file, but not once scaled.
  std::string urdf = test::readFile(kPusher);
  urdf.replace(urdf.find(kCollision) + kCollision.size() + 1, 0, " scale=\"1e300 1 1\"");
  EXPECT_EQ(geometryError(Model::fromUrdfString(urdf, {}, kPusher)),
            kPusher + ": link 'tip' has the collision mesh '" + kCollision + "': " + kPackage +
                "/meshes/box.stl: vertex 0 at (-1e+298, -0.01, -0.01) m is not finite as a float");
}

// Refused by its size before it is read: at once and without the memory to read it.
TEST_F(PlantMeshErrors, TenMillionTrianglesAreRefusedBeforeTheFileIsRead) {
  const std::string huge = folder_ + "/huge.stl";
  writeHugeStl(huge);
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const long peak_before_kb = usage.ru_maxrss;
  const auto start = Clock::now();
  EXPECT_EQ(geometryError(pusher(huge)), kPusher + ": link 'tip' has the collision mesh '" + huge + "': " + huge +
                                             ": the collision mesh holds more than 33554432 bytes (a collision mesh "
                                             "has at most 1000000 triangles)");
  EXPECT_LT(Clock::now() - start, std::chrono::seconds(1));
  getrusage(RUSAGE_SELF, &usage);
  EXPECT_LT(usage.ru_maxrss - peak_before_kb, 16 * 1024) << "kB more at the peak";
}

// Small enough for the size limit, too many triangles once read.
TEST_F(PlantMeshErrors, AMeshOfMoreThanAMillionTriangles) {
  const std::string many = folder_ + "/many.obj";
  {
    std::ofstream out(many);
    out << "v 0 0 0\nv 0.01 0 0\nv 0 0.01 0\n";
    for (int f = 0; f <= 1000000; ++f) out << "f 1 2 3\n";
  }
  EXPECT_EQ(geometryError(pusher(many)), kPusher + ": link 'tip' has the collision mesh '" + many + "': " + many +
                                             ": 1000001 triangles and 3000003 vertices, more than a collision mesh "
                                             "may have (1000000 triangles, 3000000 vertices)");
}

// handarm-run check builds the plant: a bad mesh is bad input (exit 2), a good one passes.
TEST_F(PlantMeshErrors, HandarmRunCheckRefusesABadMeshWithExit2) {
  const std::string huge = folder_ + "/huge.stl";
  writeHugeStl(huge);
  const auto check =
      [&](const std::string& collision) {
        std::string urdf = test::readFile(kPusher);
        urdf.replace(urdf.find(kCollision), kCollision.size(), collision);
        const std::string visual = "package://handarm_test_meshes/meshes/box.obj";
        urdf.replace(urdf.find(visual), visual.size(), kPackage + "/meshes/box.obj");
        std::ofstream(folder_ + "/robot.urdf") << urdf;
        std::ofstream(folder_ + "/run.yaml")
            << "name: pusher\nrobot: robot.urdf\ninitial_q: [0.0]\ntask: {type: position, frame: tip}\n"
               "trajectory: {start_time: 0.0, duration: 0.5, displacement: [0.01, 0.0, 0.0]}\n"
               "controller: {scheme: solver, solver: dls, period: 0.005}\n"
               "plant: {dt: 0.001, sensors: [{link: tip}]}\nrun: {duration: 0.5}\n";
        return runCommand({kRun, "check", folder_ + "/run.yaml"});
      };
  const CommandResult good = check(kPackage + "/meshes/box.dae");
  EXPECT_EQ(good.exit_code, 0) << good.err;
  const CommandResult empty = check(kPackage + "/meshes/empty.obj");
  EXPECT_EQ(empty.exit_code, 2);
  EXPECT_NE(empty.err.find("link 'tip' has the collision mesh '" + kPackage + "/meshes/empty.obj': " + kPackage +
                           "/meshes/empty.obj: it has no triangles (an empty mesh)"),
            std::string::npos)
      << empty.err;
  const auto start = Clock::now();
  const CommandResult big = check(huge);
  EXPECT_EQ(big.exit_code, 2);
  EXPECT_NE(big.err.find(huge + ": the collision mesh holds more than 33554432 bytes"), std::string::npos) << big.err;
  EXPECT_LT(Clock::now() - start, std::chrono::seconds(20));  // a hang guard: the check itself takes well under 1 s
}

}  // namespace
}  // namespace handarm::sim
