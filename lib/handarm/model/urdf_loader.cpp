// URDF -> Model through urdfdom. urdfdom reports its parse errors through console_bridge and returns
// null; we capture those messages so that the ModelError names what urdfdom found wrong.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <set>
#include <sstream>
#include <utility>

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>
#include <Eigen/Eigenvalues>

#include "handarm/io/files.hpp"
#include "handarm/model/model.hpp"

namespace handarm::model {
namespace {

// The ranges a URDF's quantities must lie in (docs/config.md, "Ranges"): far beyond any robot, far below
// what overflows ODE (which aborts on a mass near 1e300).
constexpr double kMaxMass = 1e4;     // kg, a link's mass
constexpr double kMaxInertia = 1e4;  // kg m^2, each element of a link's inertia tensor
constexpr double kMaxLength = 1e3;   // m: joint and shape origins, shape sizes, centres of mass

// Far above any real robot's URDF (meshes are separate files), far below what would exhaust memory.
constexpr size_t kMaxUrdfBytes = 64 * 1024 * 1024;
// Several times a humanoid with two hands. The plant's ODE step grows with the cube of the links: the
// one step that `check` takes to build the plant lasts ~1 s at 300 links, 47 s (and 470 MB) at 1,000.
constexpr size_t kMaxUrdfLinks = 256;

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

// Throws unless every coordinate of `pose`'s origin lies within kMaxLength.
void checkOrigin(const Eigen::Isometry3d& pose, const std::string& source, const std::string& what) {
  if (!pose.matrix().allFinite() || pose.translation().cwiseAbs().maxCoeff() > kMaxLength) {
    std::ostringstream message;
    const Eigen::Vector3d& p = pose.translation();
    message << source << ": " << what << " has the origin (" << p.x() << " " << p.y() << " " << p.z()
            << ") m, outside [-" << kMaxLength << ", " << kMaxLength << "] m";
    throw ModelError(ModelError::Code::kMalformedUrdf, message.str());
  }
}

Inertial readInertial(const urdf::Inertial& in, const std::string& source, const std::string& link) {
  Inertial out;
  out.mass = in.mass;
  out.com = toIsometry(in.origin);
  out.inertia << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  if (!(in.mass >= 0 && in.mass <= kMaxMass) || !out.inertia.allFinite() ||
      out.inertia.cwiseAbs().maxCoeff() > kMaxInertia) {
    std::ostringstream message;
    message << source << ": link '" << link << "' has the mass " << in.mass << " kg and inertia (ixx " << in.ixx
            << ", iyy " << in.iyy << ", izz " << in.izz << ", ixy " << in.ixy << ", ixz " << in.ixz << ", iyz "
            << in.iyz << ") kg m^2: a mass must be in [0, " << kMaxMass << "] kg, each inertia element in [-"
            << kMaxInertia << ", " << kMaxInertia << "] kg m^2";
    throw ModelError(ModelError::Code::kInvalidInertia, message.str());
  }
  checkOrigin(out.com, source, "link '" + link + "' <inertial>");
  const double smallest = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(out.inertia).eigenvalues().minCoeff();
  if (smallest < -1e-12 * std::max(1.0, out.inertia.norm())) {
    std::ostringstream message;
    message << source << ": link '" << link << "' has an inertia tensor that is not positive semi-definite "
            << "(smallest eigenvalue " << smallest << " kg m^2)";
    throw ModelError(ModelError::Code::kInvalidInertia, message.str());
  }
  return out;
}

// The geometry of a <collision> or <visual> (`element`) of link `link`.
CollisionShape readGeometry(const urdf::GeometrySharedPtr& element_geometry, const urdf::Pose& origin,
                            const std::string& source, const std::string& link, const std::string& element,
                            const PackageResolver& packages) {
  if (!element_geometry) throw urdfError(source, "link '" + link + "' has a <" + element + "> without geometry");
  CollisionShape shape;
  shape.origin = toIsometry(origin);
  checkOrigin(shape.origin, source, "link '" + link + "' <" + element + ">");
  const urdf::Geometry& geometry = *element_geometry;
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
      // A mesh that cannot be found is a wrong path, or a robot other than the one meant.
      shape.mesh_path = packages.resolve(mesh.filename, source, source + ": link '" + link + "' has the mesh");
      break;
    }
  }
  const double size = std::max({shape.box_size.cwiseAbs().maxCoeff(), std::abs(shape.radius), std::abs(shape.length)});
  if (!(size <= kMaxLength)) {
    std::ostringstream message;
    message << source << ": link '" << link << "' has a " << element << " shape of size " << size << " m, more than "
            << kMaxLength << " m";
    throw ModelError(ModelError::Code::kMalformedUrdf, message.str());
  }
  return shape;
}

VisualShape readVisual(const urdf::Visual& visual, const std::string& source, const std::string& link,
                       const PackageResolver& packages) {
  VisualShape shape;
  shape.geometry = readGeometry(visual.geometry, visual.origin, source, link, "visual", packages);
  if (visual.material) {
    const urdf::Color& colour = visual.material->color;
    shape.has_colour = true;
    shape.rgba = Eigen::Vector4d(colour.r, colour.g, colour.b, colour.a);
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
    if (joint.limits->velocity < 0 || joint.limits->effort < 0) {
      std::ostringstream message;
      message << source << ": joint '" << joint.name << "' has the velocity limit " << joint.limits->velocity
              << " and effort limit " << joint.limits->effort << ": a limit cannot be negative (0: none)";
      throw ModelError(ModelError::Code::kInvalidLimits, message.str());
    }
    if (joint.limits->velocity > 0) limits.velocity = joint.limits->velocity;
    if (joint.limits->effort > 0) limits.effort = joint.limits->effort;
  }
  return limits;
}

class UrdfLoader {
 public:
  UrdfLoader(const urdf::ModelInterface& urdf, const std::string& source, const PackageResolver& packages)
      : urdf_(urdf), source_(source), packages_(packages), builder_(urdf.getName(), source) {}

  Model load(const std::vector<GroupSpec>& groups) {
    if (urdf_.links_.size() > kMaxUrdfLinks) {
      throw ModelError(ModelError::Code::kMalformedUrdf, source_ + ": " + std::to_string(urdf_.links_.size()) +
                                                             " links, more than a robot may have (" +
                                                             std::to_string(kMaxUrdfLinks) + ")");
    }
    const urdf::LinkConstSharedPtr root = urdf_.getRoot();
    if (!root) throw ModelError(ModelError::Code::kNoRoot, source_ + ": the URDF has no root link");
    Frame frame;
    frame.name = root->name;
    addLinkProperties(*root, frame);
    builder_.addFrame(frame);
    visited_.insert(root->name);
    addDescendants(*root);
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
      frame.collisions.push_back(
          readGeometry(collision->geometry, collision->origin, source_, link.name, "collision", packages_));
    }
    for (const urdf::VisualSharedPtr& visual : link.visual_array)
      frame.visuals.push_back(readVisual(*visual, source_, link.name, packages_));
  }

  // Depth first, the children of a link in name order (as frame indices follow), with a stack of its
  // own: a long chain must not exhaust the call stack.
  void addDescendants(const urdf::Link& root) {
    std::vector<std::pair<const urdf::Joint*, int>> pending;  // a joint to add and its parent's frame index
    pushChildJoints(root, 0, pending);
    while (!pending.empty()) {
      const auto [joint, parent_index] = pending.back();
      pending.pop_back();
      const urdf::LinkConstSharedPtr child = urdf_.getLink(joint->child_link_name);
      if (!child) throw urdfError(source_, "joint '" + joint->name + "' names a missing child link");
      if (!visited_.insert(child->name).second) {
        throw ModelError(ModelError::Code::kLoop,
                         source_ + ": link '" + child->name + "' is reached twice: the joints form a loop");
      }
      Frame frame;
      frame.name = child->name;
      frame.parent = parent_index;
      frame.joint_name = joint->name;
      frame.joint_type = readJointType(*joint, source_);
      frame.origin = toIsometry(joint->parent_to_joint_origin_transform);
      checkOrigin(frame.origin, source_, "joint '" + joint->name + "'");
      frame.axis = Eigen::Vector3d(joint->axis.x, joint->axis.y, joint->axis.z);
      if (joint->mimic) {
        frame.mimic_of = joint->mimic->joint_name;
        frame.multiplier = joint->mimic->multiplier;
        frame.offset = joint->mimic->offset;
      }
      addLinkProperties(*child, frame);
      builder_.addFrame(frame, readLimits(*joint, frame.joint_type, source_));
      pushChildJoints(*child, builder_index_++, pending);
    }
  }

  // Pushed in reverse name order, so that the first is taken first.
  static void pushChildJoints(const urdf::Link& link, int index,
                              std::vector<std::pair<const urdf::Joint*, int>>& pending) {
    std::vector<const urdf::Joint*> joints;
    for (const urdf::JointSharedPtr& joint : link.child_joints) joints.push_back(joint.get());
    std::sort(joints.begin(), joints.end(), [](const auto* a, const auto* b) { return a->name > b->name; });
    for (const urdf::Joint* joint : joints) pending.emplace_back(joint, index);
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
                                                    urdf_.getRoot()->name +
                                                    "' (their joints form a loop): " + unreached);
    }
  }

  const urdf::ModelInterface& urdf_;
  const std::string& source_;
  const PackageResolver& packages_;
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

Model Model::fromUrdfString(const std::string& xml, const std::vector<GroupSpec>& groups, const std::string& source,
                            const PackageResolver& packages) {
  std::vector<std::string> errors;
  const urdf::ModelInterfaceSharedPtr parsed = parseCapturingErrors(xml, errors);
  // urdfdom logs an error and carries on without the element for a bad <inertial>, <visual> or
  // <collision> (a mass of "heavy" left the link massless): any error refuses the file.
  if (!parsed || !errors.empty()) throw parseFailure(source, errors);
  return UrdfLoader(*parsed, source, packages).load(groups);
}

Model Model::fromUrdfFile(const std::string& path, const std::vector<GroupSpec>& groups,
                          const PackageResolver& packages) {
  try {
    return fromUrdfString(io::readRegularFile(path, "URDF file", kMaxUrdfBytes), groups, path, packages);
  } catch (const io::FileReadError& e) {
    const bool too_large = e.kind() == io::FileReadError::Kind::kTooLarge;
    throw ModelError(too_large ? ModelError::Code::kMalformedUrdf : ModelError::Code::kFileNotFound, e.what());
  }
}

}  // namespace handarm::model
