// Moving between a robot's q and the q of one of its chains (model::chainTo): a solve on the chain reads its
// joints out of the robot's q and writes them back, every other joint keeping its value.
#pragma once

#include <optional>
#include <string>

#include <Eigen/Core>

#include "handarm/model/compose.hpp"

namespace handarm::model {

// The chain to `frame` where it leaves joints of the model out (a branch of a tree); none on a chain, or for a
// frame the model lacks (the task made for it reports that).
inline std::optional<Chain> properChainTo(const Model& model, const std::string& frame) {
  if (!model.hasFrame(frame)) return std::nullopt;
  Chain chain = chainTo(model, model.frameIndex(frame));
  if (static_cast<int>(chain.joints.size()) == model.nq()) return std::nullopt;
  return chain;
}

// chain_q[i] = q[chain.joints[i]]; chain_q is resized (allocates only when its size changes).
inline void gatherChain(const Chain& chain, const Eigen::VectorXd& q, Eigen::VectorXd& chain_q) {
  chain_q.resize(static_cast<Eigen::Index>(chain.joints.size()));
  for (size_t i = 0; i < chain.joints.size(); ++i) chain_q[static_cast<Eigen::Index>(i)] = q[chain.joints[i]];
}

// q[chain.joints[i]] = chain_q[i]; the other joints of q are left as they are.
inline void scatterChain(const Chain& chain, const Eigen::VectorXd& chain_q, Eigen::VectorXd& q) {
  for (size_t i = 0; i < chain.joints.size(); ++i) q[chain.joints[i]] = chain_q[static_cast<Eigen::Index>(i)];
}

}  // namespace handarm::model
