// What a model's tree holds, read from its shape alone: the leaves, the chain from the root to each, and
// the joint groups the shape suggests (`handarm-kin describe`).
//
// A joint "of its own" is a moving joint that is not a mimic joint (it has a coordinate in q). A hand is a
// frame from which two or more branches holding joints of their own leave, with no such frame below it (the
// palm of a hand, each branch a finger). The suggestion: for each hand, an arm from the parent of the first
// joint of its own on the way from the root to the hand, down to the hand, and one finger per branch, down
// to the branch's deepest leaf; a tree without a hand gets one arm, down to the deepest leaf below its last
// joint. Group names come from link names ("left_hand_thumb_2_link" gives "left_hand_thumb"); the arm of
// the only hand is "arm", those of several hands are named after their fingers' common prefix
// ("left_arm").
#pragma once

#include <string>
#include <vector>

#include "handarm/model/model.hpp"

namespace handarm::model {

// The chain from the root to a leaf (a frame with no children).
struct LeafChain {
  int leaf = -1;
  std::vector<int> joint_frames;  // the frames on it whose joints move (mimic joints too), root first
};

struct SuggestedGroup {
  enum class Kind { kArm, kFinger };
  Kind kind = Kind::kArm;
  GroupSpec spec;           // a chain: spec.chain_from down to spec.chain_to
  std::vector<int> joints;  // the q indices the model gives spec (Model::chainJoints)
};

struct Structure {
  std::vector<std::vector<int>> children;  // per frame, in frame order
  std::vector<LeafChain> chains;           // one per leaf, in frame order
  std::vector<int> hands;                  // frame indices, in frame order
  std::vector<SuggestedGroup> groups;      // hand by hand: its arm (if it has joints), then its fingers
  std::vector<int> ungrouped;              // q indices in no suggested group
};

Structure analyzeStructure(const Model& model);

}  // namespace handarm::model
