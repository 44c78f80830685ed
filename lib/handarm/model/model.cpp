#include "handarm/model/model.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "handarm/io/quoting.hpp"

namespace handarm::model {

const char* jointTypeName(JointType type) {
  switch (type) {
    case JointType::kRevolute: return "revolute";
    case JointType::kContinuous: return "continuous";
    case JointType::kPrismatic: return "prismatic";
    case JointType::kFixed: return "fixed";
  }
  return "";
}

namespace {

std::string joinNames(const std::map<std::string, int>& names) {
  std::string out;
  for (const auto& [name, index] : names) {
    (void)index;
    out += out.empty() ? name : ", " + name;
  }
  return out;
}

bool isMoving(JointType type) { return type != JointType::kFixed; }

// The motion of a moving frame's joint at `value`: a turn about its axis, or a shift along it.
Eigen::Isometry3d jointMotion(const Frame& frame, double value) {
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
  if (frame.joint_type == JointType::kPrismatic) {
    motion.translation() = frame.axis * value;
  } else {
    motion.linear() = Eigen::AngleAxisd(value, frame.axis).toRotationMatrix();
  }
  return motion;
}

}  // namespace

int Model::jointIndex(const std::string& joint_name) const {
  for (int i = 0; i < nq(); ++i) {
    if (jointName(i) == joint_name) return i;
  }
  for (const int f : mimic_frames_) {
    if (frames_[f].joint_name == joint_name) {
      throw ModelError(ModelError::Code::kUnknownJoint, source_ + ": joint " + io::quoted(joint_name) +
                                                            " mimics joint '" + frames_[f].mimic_of +
                                                            "' and has no value of its own: name that joint");
    }
  }
  std::string known;
  for (int i = 0; i < nq(); ++i) known += (i ? ", " : "") + jointName(i);
  throw ModelError(ModelError::Code::kUnknownJoint,
                   source_ + ": unknown joint " + io::quoted(joint_name) + " (moving joints: " + known + ")");
}

int Model::frameIndex(const std::string& frame_name) const {
  const auto it = frame_index_.find(frame_name);
  if (it == frame_index_.end()) {
    throw ModelError(ModelError::Code::kUnknownFrame, source_ + ": unknown frame " + io::quoted(frame_name) +
                                                          " (frames: " + joinNames(frame_index_) + ")");
  }
  return it->second;
}

const std::vector<int>& Model::group(const std::string& group_name) const {
  const auto it = groups_.find(group_name);
  if (it == groups_.end()) {
    std::string known;
    for (const auto& [name, joints] : groups_) {
      (void)joints;
      known += known.empty() ? name : ", " + name;
    }
    throw ModelError(ModelError::Code::kUnknownGroup, source_ + ": unknown joint group " + io::quoted(group_name) +
                                                          " (groups: " + (known.empty() ? "none defined" : known) +
                                                          ")");
  }
  return it->second;
}

std::vector<int> Model::chainJoints(const std::string& from, const std::string& to) const {
  const int ancestor = frameIndex(from);
  std::vector<int> joints;
  int f = frameIndex(to);
  while (f != ancestor) {
    if (f < 0) {
      throw ModelError(ModelError::Code::kInvalidGroup, source_ + ": no chain from frame '" + from + "' to frame '" +
                                                            to + "': '" + from + "' is not an ancestor of '" + to +
                                                            "'");
    }
    if (frames_[f].q_index >= 0) joints.push_back(frames_[f].q_index);
    f = frames_[f].parent;
  }
  std::sort(joints.begin(), joints.end());
  joints.erase(std::unique(joints.begin(), joints.end()), joints.end());  // a mimic joint and its leader
  return joints;
}

void Model::checkConfiguration(const Eigen::Ref<const Eigen::VectorXd>& q, const char* what) const {
  if (q.size() != nq()) {
    throw ModelError(ModelError::Code::kWrongSize, std::string(what) + " has " + std::to_string(q.size()) +
                                                       " values but model '" + name_ + "' has " + std::to_string(nq()) +
                                                       " moving joints");
  }
  for (int i = 0; i < nq(); ++i) {
    if (!std::isfinite(q[i])) {
      std::ostringstream message;
      message << what << "[" << i << "] (joint '" << jointName(i) << "') is " << q[i] << ", not a finite number";
      throw ModelError(ModelError::Code::kNotFinite, message.str());
    }
  }
}

bool Model::withinLimits(const Eigen::Ref<const Eigen::VectorXd>& q, double tolerance) const {
  return ((q.array() >= lower_.array() - tolerance) && (q.array() <= upper_.array() + tolerance)).all();
}

Model Model::holding(const std::vector<int>& held, const Eigen::Ref<const Eigen::VectorXd>& q) const {
  checkConfiguration(q, "the held joints' configuration");
  std::vector<char> is_held(static_cast<size_t>(nq()), 0);
  for (const int i : held) {
    if (i < 0 || i >= nq()) {
      throw ModelError(ModelError::Code::kUnknownJoint, source_ + ": no joint " + std::to_string(i) + " to hold (" +
                                                            std::to_string(nq()) + " moving joints)");
    }
    is_held[static_cast<size_t>(i)] = 1;
  }
  ModelBuilder builder(name_, source_);
  for (const Frame& original : frames_) {
    Frame frame = original;
    JointLimits limits;
    if (frame.q_index >= 0 && is_held[static_cast<size_t>(frame.q_index)]) {
      frame.held_type = frame.joint_type;
      frame.held_value = jointValue(frame, q);
      frame.origin = frame.origin * jointMotion(frame, frame.held_value);
      frame.joint_type = JointType::kFixed;
    } else if (frame.q_index >= 0 && frame.mimic_of.empty()) {
      limits = limits_[static_cast<size_t>(frame.q_index)];
    }
    builder.addFrame(std::move(frame), limits);
  }
  std::vector<GroupSpec> groups;
  for (const auto& [name, joints] : groups_) {
    GroupSpec spec{name, {}, {}, {}};
    for (const int j : joints) {
      if (!is_held[static_cast<size_t>(j)]) spec.joints.push_back(jointName(j));
    }
    if (!spec.joints.empty()) groups.push_back(std::move(spec));
  }
  return builder.build(groups);
}

// Each mimic joint onto the independent joint at the end of its chain of leaders: q_index its, the
// multipliers and offsets composed (value = m1 (m2 q + o2) + o1). A follower's own limits bound its leader:
// m q + o within [lower, upper] holds for q within [(lower - o) / m, (upper - o) / m] (the ends swapped for
// m < 0), and |m q̇| <= velocity for |q̇| <= velocity / |m|; so the leader's limits are narrowed to what keeps
// every follower within its own.
void Model::resolveMimics(const std::vector<JointLimits>& follower_limits) {
  std::map<std::string, int> frame_of_joint;
  for (size_t f = 1; f < frames_.size(); ++f) frame_of_joint[frames_[f].joint_name] = static_cast<int>(f);
  const auto fail = [&](ModelError::Code code, const std::string& what) {
    throw ModelError(code, source_ + ": " + what);
  };
  for (size_t i = 0; i < mimic_frames_.size(); ++i) {
    const int f = mimic_frames_[i];
    Frame& follower = frames_[f];
    std::string chain = "'" + follower.joint_name + "'";
    double multiplier = follower.multiplier, offset = follower.offset;
    std::string leader_name = follower.mimic_of;
    for (size_t steps = 0;; ++steps) {
      const auto it = frame_of_joint.find(leader_name);
      chain += " -> '" + leader_name + "'";
      if (it == frame_of_joint.end()) fail(ModelError::Code::kMalformedUrdf, "joint " + chain + ": no such joint");
      const Frame& leader = frames_[it->second];
      if (leader.joint_type == JointType::kFixed) {
        fail(ModelError::Code::kMalformedUrdf, "joint " + chain + ": a joint cannot mimic a fixed joint");
      }
      if (leader.mimic_of.empty()) {
        follower.q_index = leader.q_index;
        break;
      }
      if (it->second == f || steps == mimic_frames_.size()) {
        fail(ModelError::Code::kLoop, "the mimic joints form a loop: " + chain);
      }
      offset = multiplier * leader.offset + offset;
      multiplier *= leader.multiplier;
      leader_name = leader.mimic_of;
    }
    follower.mimic_of = leader_name;
    follower.multiplier = multiplier;
    follower.offset = offset;
    narrowToFollower(follower, follower_limits[i]);
  }
}

void Model::narrowToFollower(const Frame& follower, const JointLimits& own) {
  JointLimits& leader = limits_[static_cast<size_t>(follower.q_index)];
  const double a = (own.lower - follower.offset) / follower.multiplier;
  const double b = (own.upper - follower.offset) / follower.multiplier;
  const double lower = std::max(leader.lower, std::min(a, b));
  const double upper = std::min(leader.upper, std::max(a, b));
  if (!(lower <= upper)) {
    std::ostringstream message;
    message << source_ << ": joint '" << follower.joint_name << "' mimics '" << follower.mimic_of << "' as "
            << follower.multiplier << " q + " << follower.offset << ": its limits [" << own.lower << ", " << own.upper
            << "] leave '" << follower.mimic_of << "' no value within its limits [" << leader.lower << ", "
            << leader.upper << "]";
    throw ModelError(ModelError::Code::kInvalidLimits, message.str());
  }
  leader.lower = lower;
  leader.upper = upper;
  leader.velocity = std::min(leader.velocity, own.velocity / std::abs(follower.multiplier));
}

void Model::finalize(const std::vector<GroupSpec>& groups) {
  const int n = nq();
  lower_.resize(n);
  upper_.resize(n);
  velocity_.resize(n);
  effort_.resize(n);
  for (int i = 0; i < n; ++i) {
    lower_[i] = limits_[i].lower;
    upper_[i] = limits_[i].upper;
    velocity_[i] = limits_[i].velocity;
    effort_[i] = limits_[i].effort;
  }
  support_.assign(frames_.size(), {});
  path_.assign(frames_.size(), {});
  origin_is_translation_.assign(frames_.size(), 0);
  held_frames_.clear();
  for (size_t f = 0; f < frames_.size(); ++f) {
    origin_is_translation_[f] = frames_[f].origin.linear() == Eigen::Matrix3d::Identity();
    if (frames_[f].held_type != JointType::kFixed) held_frames_.push_back(static_cast<int>(f));
  }
  for (size_t f = 0; f < frames_.size(); ++f) {
    const int parent = frames_[f].parent;
    if (parent >= 0) {
      support_[f] = support_[parent];
      path_[f] = path_[parent];
    }
    if (isMoving(frames_[f].joint_type)) support_[f].push_back(static_cast<int>(f));
    path_[f].push_back(static_cast<int>(f));
  }
  for (const GroupSpec& spec : groups) {
    if (spec.name.empty()) {
      throw ModelError(ModelError::Code::kInvalidGroup, source_ + ": a joint group has no name");
    }
    if (groups_.count(spec.name)) {
      throw ModelError(ModelError::Code::kInvalidGroup, source_ + ": joint group '" + spec.name + "' is defined twice");
    }
    const bool by_chain = !spec.chain_from.empty() || !spec.chain_to.empty();
    if (by_chain == !spec.joints.empty()) {
      throw ModelError(ModelError::Code::kInvalidGroup,
                       source_ + ": joint group '" + spec.name +
                           "' needs either a list of joints or a chain (from, to), not " +
                           (by_chain ? "both" : "neither"));
    }
    std::vector<int> indices;
    if (by_chain) {
      indices = chainJoints(spec.chain_from, spec.chain_to);
    } else {
      for (const std::string& joint : spec.joints) indices.push_back(jointIndex(joint));
      std::sort(indices.begin(), indices.end());
      if (std::adjacent_find(indices.begin(), indices.end()) != indices.end()) {
        throw ModelError(ModelError::Code::kInvalidGroup,
                         source_ + ": joint group '" + spec.name + "' names a joint twice");
      }
    }
    if (indices.empty()) {
      throw ModelError(ModelError::Code::kInvalidGroup,
                       source_ + ": joint group '" + spec.name + "' holds no moving joint");
    }
    groups_[spec.name] = indices;
  }
}

ModelBuilder::ModelBuilder(std::string name, std::string source) {
  model_.name_ = std::move(name);
  model_.source_ = std::move(source);
}

ModelBuilder& ModelBuilder::addFrame(Frame frame, const JointLimits& limits) {
  const int index = static_cast<int>(model_.frames_.size());
  const std::string& where = model_.source_;
  if (model_.frame_index_.count(frame.name)) {
    throw ModelError(ModelError::Code::kMalformedUrdf, where + ": frame '" + frame.name + "' defined twice");
  }
  if (index == 0 ? frame.parent != -1 : (frame.parent < 0 || frame.parent >= index)) {
    throw ModelError(ModelError::Code::kMalformedUrdf,
                     where + ": frame '" + frame.name + "' must come after its parent");
  }
  if (isMoving(frame.joint_type)) {
    const double norm = frame.axis.norm();
    if (!(norm > 1e-12) || !frame.axis.allFinite()) {
      throw ModelError(ModelError::Code::kMalformedUrdf,
                       where + ": joint '" + frame.joint_name + "' has a zero or invalid axis");
    }
    frame.axis /= norm;
    if (!(limits.lower <= limits.upper) || !(limits.velocity > 0) || !(limits.effort > 0)) {
      std::ostringstream message;
      message << where << ": joint '" << frame.joint_name << "' has impossible limits (lower " << limits.lower
              << ", upper " << limits.upper << ", velocity " << limits.velocity << ", effort " << limits.effort << ")";
      throw ModelError(ModelError::Code::kInvalidLimits, message.str());
    }
    if (!frame.mimic_of.empty()) {
      if (!std::isfinite(frame.multiplier) || frame.multiplier == 0.0 || !std::isfinite(frame.offset)) {
        std::ostringstream message;
        message << where << ": joint '" << frame.joint_name << "' mimics '" << frame.mimic_of << "' with multiplier "
                << frame.multiplier << " and offset " << frame.offset
                << ": the multiplier must be finite and not 0, the offset finite";
        throw ModelError(ModelError::Code::kMalformedUrdf, message.str());
      }
      frame.q_index = -1;  // its leader's, once build() has them all
      model_.mimic_frames_.push_back(index);
      follower_limits_.push_back(limits);
    } else {
      frame.q_index = static_cast<int>(model_.joint_frames_.size());
      model_.joint_frames_.push_back(index);
      model_.limits_.push_back(limits);
    }
  } else {
    frame.mimic_of.clear();
    frame.multiplier = 1.0, frame.offset = 0.0;
    frame.q_index = -1;
  }
  model_.frame_index_[frame.name] = index;
  model_.frames_.push_back(std::move(frame));
  return *this;
}

Model ModelBuilder::build(const std::vector<GroupSpec>& groups) {
  if (model_.frames_.empty()) {
    throw ModelError(ModelError::Code::kNoRoot, model_.source_ + ": the model has no frames");
  }
  Model model = model_;
  model.resolveMimics(follower_limits_);
  model.finalize(groups);
  return model;
}

}  // namespace handarm::model
