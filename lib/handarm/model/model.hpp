// The immutable robot model: a tree of frames (one per URDF link) joined by revolute, continuous,
// prismatic or fixed joints, with joint limits and named joint groups. Built once from a URDF; the
// algorithms (kinematics.hpp) take it by const reference together with a preallocated Data.
#pragma once

#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "handarm/model/package_resolver.hpp"

namespace handarm::model {

// Every error a user can cause while building or querying a model. `code` says which kind, `what()`
// says what, naming the file, the element and the value.
class ModelError : public std::runtime_error {
 public:
  enum class Code {
    kFileNotFound,
    kMalformedUrdf,
    kNoRoot,
    kLoop,
    kInvalidInertia,
    kInvalidLimits,
    kUnknownFrame,
    kUnknownJoint,
    kUnknownGroup,
    kInvalidGroup,
    kWrongSize,
    kNotFinite,
  };
  ModelError(Code code, const std::string& message) : std::runtime_error(message), code_(code) {}
  Code code() const { return code_; }

 private:
  Code code_;
};

enum class JointType { kFixed, kRevolute, kContinuous, kPrismatic };
const char* jointTypeName(JointType type);  // "revolute", "continuous", "prismatic" or "fixed", as in URDF

// Position limits are ±infinity for continuous joints; velocity and effort limits are +infinity
// where the URDF gives none (or gives 0, which urdfdom also uses for "absent").
struct JointLimits {
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
  double velocity = std::numeric_limits<double>::infinity();
  double effort = std::numeric_limits<double>::infinity();
};

// Mass properties of a link, in the link frame (for the ODE plant).
struct Inertial {
  double mass = 0.0;
  Eigen::Isometry3d com = Eigen::Isometry3d::Identity();  // link frame -> inertia frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();      // about the COM, in the inertia frame
};

// A collision shape of a link (a URDF <collision> element), placed in the link frame. As in URDF, a
// cylinder's axis is the z axis of its shape frame and a box is centred on its shape frame.
struct CollisionShape {
  enum class Type { kBox, kCylinder, kSphere, kMesh };
  Type type = Type::kSphere;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // link frame -> shape frame
  Eigen::Vector3d box_size = Eigen::Vector3d::Zero();        // full edge lengths (kBox)
  double radius = 0.0;                                       // kCylinder, kSphere
  double length = 0.0;                                       // kCylinder
  std::string mesh_filename;                                 // kMesh, as written in the URDF
  std::string mesh_path;                                     // kMesh, the file it resolved to (package_resolver.hpp)
  Eigen::Vector3d mesh_scale = Eigen::Vector3d::Ones();      // kMesh
};

// A visual shape of a link (a URDF <visual> element): its geometry, placed as a collision shape is, and
// the colour of its material (rgba in 0..1; has_colour false where the URDF gives none).
struct VisualShape {
  CollisionShape geometry;
  bool has_colour = false;
  Eigen::Vector4d rgba = Eigen::Vector4d::Ones();
};

// One named frame: a URDF link, placed relative to its parent through its parent joint.
struct Frame {
  std::string name;
  int parent = -1;         // frame index; -1 for the root
  std::string joint_name;  // the URDF joint from the parent ("" for the root)
  JointType joint_type = JointType::kFixed;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // parent frame -> joint frame at q = 0
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();           // unit joint axis, joint frame
  int q_index = -1;                                          // index into q for moving joints, -1 for fixed ones
  // A mimic joint (URDF <mimic>) has no coordinate of its own: its value is multiplier · q[q_index] + offset,
  // q_index being its leader's. A mimic of a mimic is resolved: mimic_of names the independent joint at the end
  // of the chain and multiplier and offset are the composed ones. An independent joint has 1 and 0.
  std::string mimic_of;  // the leader's joint name; "" for an independent joint
  double multiplier = 1.0;
  double offset = 0.0;
  // A joint held at a value (Model::holding) is fixed here: joint_type kFixed, the value's motion folded into
  // origin. It keeps its own type and the value, for the tables and the view.
  JointType held_type = JointType::kFixed;  // kFixed: no held joint
  double held_value = 0.0;
  bool has_inertial = false;
  Inertial inertial;
  std::vector<CollisionShape> collisions;  // in URDF order
  std::vector<VisualShape> visuals;        // in URDF order (what a viewer draws; the plant ignores them)
};

// A joint group described by name: either an explicit list of joint names, or every moving joint on
// the chain from one link to another (`chain_from` an ancestor of `chain_to`).
struct GroupSpec {
  std::string name;
  std::vector<std::string> joints;
  std::string chain_from;
  std::string chain_to;
};

class Model {
 public:
  // Loads a URDF. `groups` adds named joint groups; `source` names the input in error messages (and
  // is the path relative meshes are found from); `packages` finds the package:// meshes.
  static Model fromUrdfFile(const std::string& path, const std::vector<GroupSpec>& groups = {},
                            const PackageResolver& packages = PackageResolver::fromEnvironment());
  static Model fromUrdfString(const std::string& xml, const std::vector<GroupSpec>& groups = {},
                              const std::string& source = "<string>",
                              const PackageResolver& packages = PackageResolver::fromEnvironment());

  const std::string& name() const { return name_; }
  const std::string& source() const { return source_; }

  // Joint space: nq moving joints, in depth-first order from the root with children visited in
  // ascending order of joint name (the order `handarm-kin --list-joints` prints). Mimic joints are not
  // among them (mimicFrames lists them).
  int nq() const { return static_cast<int>(joint_frames_.size()); }
  const std::string& jointName(int q_index) const { return frames_[joint_frames_[q_index]].joint_name; }
  JointType jointType(int q_index) const { return frames_[joint_frames_[q_index]].joint_type; }
  const JointLimits& limits(int q_index) const { return limits_[q_index]; }
  const Eigen::VectorXd& lowerLimits() const { return lower_; }
  const Eigen::VectorXd& upperLimits() const { return upper_; }
  const Eigen::VectorXd& velocityLimits() const { return velocity_; }
  const Eigen::VectorXd& effortLimits() const { return effort_; }
  int jointIndex(const std::string& joint_name) const;  // throws kUnknownJoint

  // Frames: one per link, parents before children.
  int nframes() const { return static_cast<int>(frames_.size()); }
  const Frame& frame(int index) const { return frames_[index]; }
  int frameIndex(const std::string& frame_name) const;  // throws kUnknownFrame
  bool hasFrame(const std::string& frame_name) const { return frame_index_.count(frame_name) != 0; }
  // Frames whose joints move frame `index`, root first (moving joints only).
  const std::vector<int>& supportOf(int index) const { return support_[index]; }
  // Every frame from the root to frame `index` (itself included), root first.
  const std::vector<int>& pathTo(int index) const { return path_[index]; }
  // The frame whose parent joint is joint q_index.
  int jointFrame(int q_index) const { return joint_frames_[q_index]; }
  // The frames whose joints are mimic joints, parents before children.
  const std::vector<int>& mimicFrames() const { return mimic_frames_; }
  // The frames whose joints are held (Frame::held_type), parents before children.
  const std::vector<int>& heldFrames() const { return held_frames_; }

  // This model with the joints `held` (q indices) fixed at their values in q: the model of a task that does
  // not move them. Their mimic joints are held with them; each group keeps the joints left, and a group left
  // with none is dropped. Throws kWrongSize or kNotFinite for a bad q, kUnknownJoint for a bad index.
  Model holding(const std::vector<int>& held, const Eigen::Ref<const Eigen::VectorXd>& q) const;
  // Whether frame `index`'s origin only translates (no rotation), which FK can exploit.
  bool originIsTranslation(int index) const { return origin_is_translation_[index] != 0; }

  // Named joint groups: sorted q indices.
  const std::vector<int>& group(const std::string& group_name) const;  // throws kUnknownGroup
  bool hasGroup(const std::string& group_name) const { return groups_.count(group_name) != 0; }
  const std::map<std::string, std::vector<int>>& groups() const { return groups_; }
  // Moving joints on the chain from frame `from` down to frame `to` (throws kInvalidGroup when
  // `from` is not an ancestor of `to`).
  std::vector<int> chainJoints(const std::string& from, const std::string& to) const;

  // Throws kWrongSize or kNotFinite naming `what` when q is not a finite vector of size nq.
  void checkConfiguration(const Eigen::Ref<const Eigen::VectorXd>& q, const char* what = "q") const;
  bool withinLimits(const Eigen::Ref<const Eigen::VectorXd>& q, double tolerance = 0.0) const;

 private:
  friend class ModelBuilder;
  Model() = default;
  void finalize(const std::vector<GroupSpec>& groups);
  // follower_limits: each mimic frame's own URDF limits, in mimicFrames() order.
  void resolveMimics(const std::vector<JointLimits>& follower_limits);
  void narrowToFollower(const Frame& follower, const JointLimits& own);

  std::string name_;
  std::string source_;
  std::vector<Frame> frames_;
  std::map<std::string, int> frame_index_;
  std::vector<int> joint_frames_;
  std::vector<int> mimic_frames_;
  std::vector<int> held_frames_;
  std::vector<JointLimits> limits_;
  Eigen::VectorXd lower_, upper_, velocity_, effort_;
  std::vector<std::vector<int>> support_;
  std::vector<std::vector<int>> path_;
  std::vector<char> origin_is_translation_;
  std::map<std::string, std::vector<int>> groups_;
};

// The value of frame `frame`'s joint in configuration q (its mimic relation applied; 0 for a fixed joint).
inline double jointValue(const Frame& frame, const Eigen::Ref<const Eigen::VectorXd>& q) {
  return frame.q_index < 0 ? 0.0 : frame.multiplier * q[frame.q_index] + frame.offset;
}

// Builds a Model frame by frame; the URDF loader uses it, and so can code that makes models directly.
class ModelBuilder {
 public:
  explicit ModelBuilder(std::string name, std::string source = "<builder>");
  // The first frame added is the root; every other names an already added parent. A mimic joint's leader
  // (Frame::mimic_of) may come later: build() resolves it.
  ModelBuilder& addFrame(Frame frame, const JointLimits& limits = {});
  Model build(const std::vector<GroupSpec>& groups = {});

 private:
  Model model_;
  std::vector<JointLimits> follower_limits_;  // of each mimic frame added, in order
};

}  // namespace handarm::model
