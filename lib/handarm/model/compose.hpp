// Models made from models: two robots as one (a hand from its own URDF mounted on a link of an arm, as a robot
// description's `attach:` does: the memo's Puma + Salisbury hand; a UR5 with an Allegro hand), and the chain of
// one frame of a tree (what a solve for that frame needs, at the cost of its chain rather than of the tree).
#pragma once

#include <string>
#include <vector>

#include "handarm/model/model.hpp"

namespace handarm::model {

struct Mount {
  std::string link;                                          // of the base
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // that link's frame -> the part's root frame
  std::string prefix;                                        // before every link and joint name of the part
};

// `base` with `part` fixed on it at `mount`, and `groups` over the whole. The part's frames follow the base's (its
// joints after the base's in q); the fixed joint that carries it is named <prefix><part's root link>_mount.
// Throws kUnknownFrame for a mount link the base lacks, kMalformedUrdf for a name the two share.
Model mount(const Model& base, const Model& part, const Mount& mount, const std::vector<GroupSpec>& groups = {});

// The frames from the root to frame `frame` as a model of their own: the same poses of that frame for the values
// of its joints, at the cost of its chain. (Where a mimic joint of the chain follows a joint off it, all frames stay
// and the joints that do not move `frame` are held, at 0: exact, as no such joint is an ancestor of it.)
// `joints[i]` is the index in `model`'s q of the chain's joint i.
struct Chain {
  Model model;
  std::vector<int> joints;
};
Chain chainTo(const Model& model, int frame);

}  // namespace handarm::model
