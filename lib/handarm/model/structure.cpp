#include "handarm/model/structure.hpp"

#include <algorithm>
#include <cctype>
#include <set>

namespace handarm::model {
namespace {

bool ownJoint(const Frame& frame) { return frame.q_index >= 0 && frame.mimic_of.empty(); }

bool allDigits(const std::string& text) {
  return std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
}

// A link name's words (split at anything but letters and digits), without the trailing ones that name
// no part: "link", "link3", "tip", "end" and, with `drop_numbers`, numbers ("left_hand_thumb_2_link":
// left, hand, thumb).
std::vector<std::string> nameWords(const std::string& link, bool drop_numbers = true) {
  std::vector<std::string> words(1);
  for (const char c : link) {
    if (std::isalnum(static_cast<unsigned char>(c)) != 0) {
      words.back() += c;
    } else if (!words.back().empty()) {
      words.emplace_back();
    }
  }
  if (words.back().empty()) words.pop_back();
  const auto filler = [&](const std::string& word) {
    return (drop_numbers && allDigits(word)) || word == "tip" || word == "end" ||
           (word.rfind("link", 0) == 0 && allDigits(word.substr(4)));
  };
  while (words.size() > 1 && filler(words.back())) words.pop_back();
  return words;
}

std::string joinWords(const std::vector<std::string>& words) {
  std::string name;
  for (const std::string& word : words) name += (name.empty() ? "" : "_") + word;
  return name;
}

class Analysis {
 public:
  explicit Analysis(const Model& model) : model_(model), own_below_(model.nframes(), 0) {
    const int n = model.nframes();
    structure_.children.assign(n, {});
    for (int f = 1; f < n; ++f) structure_.children[model.frame(f).parent].push_back(f);
    // Children come after their parents: from the last frame up, a subtree is complete when reached.
    std::vector<char> branching_below(n, 0);
    for (int f = n - 1; f >= 0; --f) {
      own_below_[f] |= ownJoint(model.frame(f)) ? 1 : 0;
      const bool branching = ownBranches(f).size() >= 2;
      if (branching && !branching_below[f]) structure_.hands.push_back(f);
      const int parent = model.frame(f).parent;
      if (parent >= 0) {
        own_below_[parent] |= own_below_[f];
        branching_below[parent] |= (branching || branching_below[f]) ? 1 : 0;
      }
    }
    std::reverse(structure_.hands.begin(), structure_.hands.end());
    for (int f = 0; f < n; ++f) {
      if (!structure_.children[f].empty()) continue;
      LeafChain chain{f, {}};
      for (const int g : model.pathTo(f)) {
        if (model.frame(g).joint_type != JointType::kFixed) chain.joint_frames.push_back(g);
      }
      structure_.chains.push_back(std::move(chain));
    }
    suggestGroups();
  }

  Structure take() { return std::move(structure_); }

 private:
  // The children of frame f whose subtrees hold joints of their own.
  std::vector<int> ownBranches(int f) const {
    std::vector<int> branches;
    for (const int c : structure_.children[f]) {
      if (own_below_[c]) branches.push_back(c);
    }
    return branches;
  }

  // Down from frame f along the one branch with joints of its own (below a hand there is at most one)
  // to its last joint, then the deepest leaf there (the first in frame order of equally deep ones).
  int tip(int f) const {
    for (std::vector<int> next = ownBranches(f); !next.empty(); next = ownBranches(f)) f = next.front();
    int best = f;
    std::vector<int> stack = {f};
    while (!stack.empty()) {
      const int g = stack.back();
      stack.pop_back();
      const size_t depth = model_.pathTo(g).size(), best_depth = model_.pathTo(best).size();
      if (structure_.children[g].empty() && (depth > best_depth || (depth == best_depth && g < best))) best = g;
      stack.insert(stack.end(), structure_.children[g].begin(), structure_.children[g].end());
    }
    return best;
  }

  // The parent of the first joint of its own from the root to frame f; -1 if there is none.
  int armStart(int f) const {
    for (const int g : model_.pathTo(f)) {
      if (ownJoint(model_.frame(g))) return model_.frame(g).parent;
    }
    return -1;
  }

  void add(SuggestedGroup::Kind kind, std::string name, int from, int to) {
    SuggestedGroup group;
    group.kind = kind;
    group.spec.name = std::move(name);
    group.spec.chain_from = model_.frame(from).name;
    group.spec.chain_to = model_.frame(to).name;
    group.joints = model_.chainJoints(group.spec.chain_from, group.spec.chain_to);
    structure_.groups.push_back(std::move(group));
  }

  // The arm of one of several hands: after its fingers' common leading words ("left_hand_thumb" and
  // "left_hand_index": left, without a last "hand" or "palm"), else after the hand's link.
  std::string armName(int hand, const std::vector<int>& finger_leaves) const {
    std::vector<std::string> prefix = nameWords(model_.frame(finger_leaves.front()).name);
    for (const int leaf : finger_leaves) {
      const std::vector<std::string> words = nameWords(model_.frame(leaf).name);
      size_t common = 0;
      while (common < prefix.size() && common + 1 < words.size() && prefix[common] == words[common]) ++common;
      prefix.resize(common);
    }
    while (!prefix.empty() && (prefix.back() == "hand" || prefix.back() == "palm")) prefix.pop_back();
    if (prefix.empty()) prefix = nameWords(model_.frame(hand).name);
    prefix.push_back("arm");
    return joinWords(prefix);
  }

  void suggestGroups() {
    const std::vector<int>& hands = structure_.hands;
    if (hands.empty()) {
      const int leaf = tip(0);
      const int start = armStart(leaf);
      if (start >= 0) add(SuggestedGroup::Kind::kArm, "arm", start, leaf);
    }
    for (const int hand : hands) {
      std::vector<int> leaves;
      for (const int branch : ownBranches(hand)) leaves.push_back(tip(branch));
      const int start = armStart(hand);
      if (start >= 0) {
        add(SuggestedGroup::Kind::kArm, hands.size() == 1 ? "arm" : armName(hand, leaves), start, hand);
      }
      // Fingers told apart by their numbers alone ("link_3.0_tip", "link_7.0_tip") keep them.
      std::vector<std::string> names;
      for (const int leaf : leaves) names.push_back(joinWords(nameWords(model_.frame(leaf).name)));
      for (size_t i = 0; i < leaves.size(); ++i) {
        const bool shared = std::count(names.begin(), names.end(), names[i]) > 1;
        add(SuggestedGroup::Kind::kFinger,
            shared ? joinWords(nameWords(model_.frame(leaves[i]).name, false)) : names[i], hand, leaves[i]);
      }
    }
    // Valid and unique names: a leading digit gets a "g", a repeated name a number.
    std::set<std::string> taken;
    for (SuggestedGroup& group : structure_.groups) {
      std::string& name = group.spec.name;
      if (name.empty() || std::isdigit(static_cast<unsigned char>(name.front())) != 0) name = "g" + name;
      const std::string base = name;
      for (int k = 2; taken.count(name) != 0; ++k) name = base + "_" + std::to_string(k);
      taken.insert(name);
    }
    std::vector<char> grouped(model_.nq(), 0);
    for (const SuggestedGroup& group : structure_.groups) {
      for (const int q : group.joints) grouped[q] = 1;
    }
    for (int q = 0; q < model_.nq(); ++q) {
      if (!grouped[q]) structure_.ungrouped.push_back(q);
    }
  }

  const Model& model_;
  std::vector<char> own_below_;  // per frame: whether its subtree (its own joint included) holds a joint of its own
  Structure structure_;
};

}  // namespace

Structure analyzeStructure(const Model& model) { return Analysis(model).take(); }

}  // namespace handarm::model
