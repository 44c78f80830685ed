// URDF -> Model through urdfdom. urdfdom reports its parse errors through console_bridge and returns
// null; we capture those messages so that the ModelError names what urdfdom found wrong.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include "handarm/model/model.hpp"

namespace handarm::model {
namespace {

class CapturingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) messages.push_back(text);
  }
  std::vector<std::string> messages;
};

// console_bridge's handler is process-global: serialise the parses that swap it.
std::mutex& parseMutex() {
  static std::mutex mutex;
  return mutex;
}

urdf::ModelInterfaceSharedPtr parseCapturingErrors(const std::string& xml, std::vector<std::string>& errors) {
  std::lock_guard<std::mutex> lock(parseMutex());
  CapturingHandler handler;
  console_bridge::useOutputHandler(&handler);
  urdf::ModelInterfaceSharedPtr parsed;
  try {
    parsed = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    handler.messages.push_back(e.what());
    parsed.reset();
  }
  console_bridge::restorePreviousOutputHandler();
  errors = std::move(handler.messages);
  return parsed;
}

Eigen::Isometry3d toIsometry(const urdf::Pose& pose) {
  Eigen::Isometry3d transform = Eigen::Isometry3d::Identity();
  transform.linear() = Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
                           .normalized()
                           .toRotationMatrix();
  transform.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return transform;
}

ModelError urdfError(const std::string& source, const std::string& what) {
  return ModelError(ModelError::Code::kMalformedUrdf, source + ": " + what);
}

Inertial readInertial(const urdf::Inertial& in, const std::string& source, const std::string& link) {
  Inertial out;
  out.mass = in.mass;
  out.com = toIsometry(in.origin);
  out.inertia << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  if (!std::isfinite(in.mass) || in.mass < 0 || !out.inertia.allFinite()) {
    std::ostringstream message;
    message << source << ": link '" << link << "' has an invalid mass " << in.mass << " or inertia";
    throw ModelError(ModelError::Code::kInvalidInertia, message.str());
  }
  const double smallest = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(out.inertia).eigenvalues().minCoeff();
  if (smallest < -1e-12 * std::max(1.0, out.inertia.norm())) {
    std::ostringstream message;
    message << source << ": link '" << link << "' has an inertia tensor that is not positive semi-definite "
            << "(smallest eigenvalue " << smallest << " kg m^2)";
    throw ModelError(ModelError::Code::kInvalidInertia, message.str());
  }
  return out;
}

CollisionShape readCollision(const urdf::Collision& collision, const std::string& source, const std::string& link) {
  if (!collision.geometry) throw urdfError(source, "link '" + link + "' has a <collision> without geometry");
  CollisionShape shape;
  shape.origin = toIsometry(collision.origin);
  const urdf::Geometry& geometry = *collision.geometry;
  switch (geometry.type) {
    case urdf::Geometry::BOX: {
      const urdf::Vector3& dim = static_cast<const urdf::Box&>(geometry).dim;
      shape.type = CollisionShape::Type::kBox;
      shape.box_size = Eigen::Vector3d(dim.x, dim.y, dim.z);
      break;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& cylinder = static_cast<const urdf::Cylinder&>(geometry);
      shape.type = CollisionShape::Type::kCylinder;
      shape.radius = cylinder.radius;
      shape.length = cylinder.length;
      break;
    }
    case urdf::Geometry::SPHERE:
      shape.type = CollisionShape::Type::kSphere;
      shape.radius = static_cast<const urdf::Sphere&>(geometry).radius;
      break;
    case urdf::Geometry::MESH: {
      const auto& mesh = static_cast<const urdf::Mesh&>(geometry);
      shape.type = CollisionShape::Type::kMesh;
      shape.mesh_filename = mesh.filename;
      shape.mesh_scale = Eigen::Vector3d(mesh.scale.x, mesh.scale.y, mesh.scale.z);
      break;
    }
  }
  return shape;
}

JointType readJointType(const urdf::Joint& joint, const std::string& source) {
  switch (joint.type) {
    case urdf::Joint::REVOLUTE: return JointType::kRevolute;
    case urdf::Joint::CONTINUOUS: return JointType::kContinuous;
    case urdf::Joint::PRISMATIC: return JointType::kPrismatic;
    case urdf::Joint::FIXED: return JointType::kFixed;
    default:
      throw urdfError(source, "joint '" + joint.name + "' is of a type handarm does not support " +
                                  "(floating and planar joints: use revolute/prismatic chains)");
  }
}

// Limits as the model keeps them: URDF's 0 velocity or effort means "not given". urdfdom reads a
// missing lower or upper as 0, so a revolute or prismatic <limit> without both would silently freeze
// the joint at 0: an empty range is refused (a joint that must not move is a fixed joint).
JointLimits readLimits(const urdf::Joint& joint, JointType type, const std::string& source) {
  JointLimits limits;
  if (joint.limits) {
    if (type != JointType::kContinuous) {
      limits.lower = joint.limits->lower;
      limits.upper = joint.limits->upper;
      if (type != JointType::kFixed && limits.lower == limits.upper) {
        std::ostringstream message;
        message << source << ": joint '" << joint.name << "' has the empty range [" << limits.lower << ", "
                << limits.upper << "]: its <limit> needs lower < upper (make a joint that must not move fixed)";
        throw ModelError(ModelError::Code::kInvalidLimits, message.str());
      }
    }
    if (joint.limits->velocity > 0) limits.velocity = joint.limits->velocity;
    if (joint.limits->effort > 0) limits.effort = joint.limits->effort;
  }
  return limits;
}

class UrdfLoader {
 public:
  UrdfLoader(const urdf::ModelInterface& urdf, const std::string& source)
      : urdf_(urdf), source_(source), builder_(urdf.getName(), source) {}

  Model load(const std::vector<GroupSpec>& groups) {
    const urdf::LinkConstSharedPtr root = urdf_.getRoot();
    if (!root) throw ModelError(ModelError::Code::kNoRoot, source_ + ": the URDF has no root link");
    Frame frame;
    frame.name = root->name;
    addLinkProperties(*root, frame);
    builder_.addFrame(frame);
    visited_.insert(root->name);
    addChildren(*root, 0);
    checkAllLinksReached();
    return builder_.build(groups);
  }

 private:
  void addLinkProperties(const urdf::Link& link, Frame& frame) {
    if (link.inertial) {
      frame.has_inertial = true;
      frame.inertial = readInertial(*link.inertial, source_, link.name);
    }
    for (const urdf::CollisionSharedPtr& collision : link.collision_array) {
      frame.collisions.push_back(readCollision(*collision, source_, link.name));
    }
  }

  void addChildren(const urdf::Link& link, int parent_index) {
    std::vector<urdf::JointSharedPtr> joints = link.child_joints;
    std::sort(joints.begin(), joints.end(), [](const auto& a, const auto& b) { return a->name < b->name; });
    for (const urdf::JointSharedPtr& joint : joints) {
      const urdf::LinkConstSharedPtr child = urdf_.getLink(joint->child_link_name);
      if (!child) throw urdfError(source_, "joint '" + joint->name + "' names a missing child link");
      if (!visited_.insert(child->name).second) {
        throw ModelError(ModelError::Code::kLoop, source_ + ": link '" + child->name +
                                                      "' is reached twice: the joints form a loop");
      }
      Frame frame;
      frame.name = child->name;
      frame.parent = parent_index;
      frame.joint_name = joint->name;
      frame.joint_type = readJointType(*joint, source_);
      frame.origin = toIsometry(joint->parent_to_joint_origin_transform);
      frame.axis = Eigen::Vector3d(joint->axis.x, joint->axis.y, joint->axis.z);
      addLinkProperties(*child, frame);
      builder_.addFrame(frame, readLimits(*joint, frame.joint_type, source_));
      addChildren(*child, builder_index_++);
    }
  }

  // A link that has a parent but cannot be reached from the root sits on a loop of joints.
  void checkAllLinksReached() const {
    std::vector<urdf::LinkSharedPtr> links;
    urdf_.getLinks(links);
    std::string unreached;
    for (const auto& link : links) {
      if (!visited_.count(link->name)) unreached += (unreached.empty() ? "" : ", ") + link->name;
    }
    if (!unreached.empty()) {
      throw ModelError(ModelError::Code::kLoop, source_ + ": links not connected to the root '" +
                                                    urdf_.getRoot()->name + "' (their joints form a loop): " +
                                                    unreached);
    }
  }

  const urdf::ModelInterface& urdf_;
  const std::string& source_;
  ModelBuilder builder_;
  std::set<std::string> visited_;
  int builder_index_ = 1;
};

// Names the structural fault behind urdfdom's generic failure, from the messages it logged.
ModelError parseFailure(const std::string& source, const std::vector<std::string>& errors) {
  std::string joined;
  for (const std::string& e : errors) joined += (joined.empty() ? "" : "; ") + e;
  if (joined.empty()) joined = "urdfdom rejected the file";
  const auto mentions = [&](const char* word) { return joined.find(word) != std::string::npos; };
  ModelError::Code code = ModelError::Code::kMalformedUrdf;
  if (mentions("No root link") || mentions("no root")) code = ModelError::Code::kNoRoot;
  if (mentions("Two root links") || mentions("multiple parents") || mentions("loop")) code = ModelError::Code::kLoop;
  return ModelError(code, source + ": malformed URDF: " + joined);
}

}  // namespace

Model Model::fromUrdfString(const std::string& xml, const std::vector<GroupSpec>& groups,
                            const std::string& source) {
  std::vector<std::string> errors;
  const urdf::ModelInterfaceSharedPtr parsed = parseCapturingErrors(xml, errors);
  // urdfdom logs an error and carries on without the element for a bad <inertial>, <visual> or
  // <collision> (a mass of "heavy" left the link massless): any error refuses the file.
  if (!parsed || !errors.empty()) throw parseFailure(source, errors);
  return UrdfLoader(*parsed, source).load(groups);
}

// Far above any real robot's URDF (meshes are separate files), far below what would exhaust memory.
constexpr size_t kMaxUrdfBytes = 64 * 1024 * 1024;

Model Model::fromUrdfFile(const std::string& path, const std::vector<GroupSpec>& groups) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw ModelError(ModelError::Code::kFileNotFound, path + ": cannot open URDF file");
  // Read at most one byte past the limit: a device or pipe (/dev/zero) has no size to check first.
  std::string contents(kMaxUrdfBytes + 1, '\0');
  file.read(contents.data(), static_cast<std::streamsize>(contents.size()));
  if (file.bad()) throw ModelError(ModelError::Code::kFileNotFound, path + ": cannot read URDF file");
  contents.resize(static_cast<size_t>(file.gcount()));
  if (contents.size() > kMaxUrdfBytes) {
    throw ModelError(ModelError::Code::kMalformedUrdf,
                     path + ": more than " + std::to_string(kMaxUrdfBytes) + " bytes, larger than any robot's URDF");
  }
  return fromUrdfString(contents, groups, path);
}

}  // namespace handarm::model
