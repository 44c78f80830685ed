// The same robot as a KDL tree and chain, built from our Model the way kdl_parser builds it from a
// URDF (joint at the origin, axis rotated into the parent frame, the origin as the segment's tip), so
// that both libraries are timed on the same kinematics. The benchmarks check the two agree first.
#pragma once

#include <stdexcept>
#include <string>

#include <kdl/chain.hpp>
#include <kdl/tree.hpp>

#include "handarm/model/model.hpp"

namespace handarm::bench {

inline KDL::Frame toKdl(const Eigen::Isometry3d& t) {
  KDL::Frame frame;
  for (int r = 0; r < 3; ++r) {
    frame.p[r] = t.translation()[r];
    for (int c = 0; c < 3; ++c) frame.M(r, c) = t.linear()(r, c);
  }
  return frame;
}

inline KDL::Segment toKdlSegment(const model::Frame& frame) {
  const KDL::Frame origin = toKdl(frame.origin);
  const KDL::Vector axis = origin.M * KDL::Vector(frame.axis.x(), frame.axis.y(), frame.axis.z());
  switch (frame.joint_type) {
    case model::JointType::kFixed:
      return KDL::Segment(frame.name, KDL::Joint(frame.joint_name, KDL::Joint::Fixed), origin);
    case model::JointType::kPrismatic:
      return KDL::Segment(frame.name, KDL::Joint(frame.joint_name, origin.p, axis, KDL::Joint::TransAxis), origin);
    default: return KDL::Segment(frame.name, KDL::Joint(frame.joint_name, origin.p, axis, KDL::Joint::RotAxis), origin);
  }
}

inline KDL::Tree toKdlTree(const model::Model& model) {
  KDL::Tree tree(model.frame(0).name);
  for (int f = 1; f < model.nframes(); ++f) {
    if (!tree.addSegment(toKdlSegment(model.frame(f)), model.frame(model.frame(f).parent).name)) {
      throw std::runtime_error("KDL rejected segment " + model.frame(f).name);
    }
  }
  return tree;
}

inline KDL::Chain toKdlChain(const model::Model& model, const std::string& tip) {
  KDL::Chain chain;
  if (!toKdlTree(model).getChain(model.frame(0).name, tip, chain)) throw std::runtime_error("no KDL chain to " + tip);
  return chain;
}

}  // namespace handarm::bench
