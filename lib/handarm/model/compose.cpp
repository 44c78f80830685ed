#include "handarm/model/compose.hpp"

#include <algorithm>
#include <set>

namespace handarm::model {
namespace {

// What addFrame needs besides the frame: an independent joint's limits.
JointLimits limitsOf(const Model& model, const Frame& frame) {
  return frame.q_index >= 0 && frame.mimic_of.empty() ? model.limits(frame.q_index) : JointLimits{};
}

}  // namespace

Model mount(const Model& base, const Model& part, const Mount& mount, const std::vector<GroupSpec>& groups) {
  const int link = base.frameIndex(mount.link);
  const std::string source = base.source() + " + " + part.source();
  std::set<std::string> joints;
  for (int f = 1; f < base.nframes(); ++f) joints.insert(base.frame(f).joint_name);
  const auto shared = [&](const char* what, const std::string& name) {
    throw ModelError(ModelError::Code::kMalformedUrdf, source + ": the " + std::string(what) + " '" + name +
                                                           "' is in both (give the mounted part a prefix)");
  };
  ModelBuilder builder(base.name() + "+" + part.name(), source);
  for (int f = 0; f < base.nframes(); ++f) builder.addFrame(base.frame(f), limitsOf(base, base.frame(f)));
  for (int f = 0; f < part.nframes(); ++f) {
    Frame frame = part.frame(f);
    frame.name = mount.prefix + frame.name;
    if (base.hasFrame(frame.name)) shared("link", frame.name);
    if (f == 0) {
      frame.parent = link;
      frame.joint_name = frame.name + "_mount";
      frame.joint_type = JointType::kFixed;
      frame.origin = mount.origin * frame.origin;
    } else {
      frame.parent += base.nframes();
      frame.joint_name = mount.prefix + frame.joint_name;
      if (!frame.mimic_of.empty()) frame.mimic_of = mount.prefix + frame.mimic_of;
    }
    if (!joints.insert(frame.joint_name).second) shared("joint", frame.joint_name);
    builder.addFrame(std::move(frame), limitsOf(part, part.frame(f)));
  }
  return builder.build(groups);
}

Chain chainTo(const Model& model, int frame) {
  const std::vector<int>& path = model.pathTo(frame);
  std::set<std::string> path_joints;
  for (const int f : path) path_joints.insert(model.frame(f).joint_name);
  const bool leaders_on_path = std::all_of(path.begin(), path.end(), [&](int f) {
    return model.frame(f).mimic_of.empty() || path_joints.count(model.frame(f).mimic_of);
  });
  if (!leaders_on_path) {  // a mimic joint of the path follows one off it: the other frames stay, their joints held
    std::vector<char> moves(static_cast<size_t>(model.nq()), 0);
    for (const int f : model.supportOf(frame)) moves[static_cast<size_t>(model.frame(f).q_index)] = 1;
    std::vector<int> held, kept;
    for (int j = 0; j < model.nq(); ++j) (moves[static_cast<size_t>(j)] ? kept : held).push_back(j);
    return {model.holding(held, Eigen::VectorXd::Zero(model.nq())), kept};
  }
  // The frames from the root to `frame` only: what FK of the chain then computes.
  ModelBuilder builder(model.name(), model.source());
  std::vector<int> joints;
  for (size_t k = 0; k < path.size(); ++k) {
    Frame copy = model.frame(path[k]);
    copy.parent = static_cast<int>(k) - 1;
    const bool independent = copy.q_index >= 0 && copy.mimic_of.empty();
    if (independent) joints.push_back(copy.q_index);
    builder.addFrame(std::move(copy), limitsOf(model, model.frame(path[k])));
  }
  return {builder.build(), joints};
}

}  // namespace handarm::model
