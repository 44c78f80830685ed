// Two robots as one model: a hand (or any part) from its own URDF mounted on a link of an arm, as a
// robot description's `attach:` does (the memo's Puma + Salisbury hand; a Franka or UR5 with an Allegro hand).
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

}  // namespace handarm::model
