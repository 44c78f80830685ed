// The same robot as a Pinocchio model, built from our Model the way Pinocchio's URDF parser builds it
// (one joint per moving URDF joint, RX/RY/RZ for an axis along +x/+y/+z and RevoluteUnaligned otherwise,
// fixed joints folded into the next joint's placement, one frame per link), so that both libraries are timed
// on the same kinematics. Header-only use of the headers of the `pin` wheel (tools/bench.sh).
#pragma once

#include <string>
#include <vector>

#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/multibody.hpp>

#include "handarm/model/model.hpp"

namespace handarm::bench {

struct PinocchioRobot {
  pinocchio::Model model;
  pinocchio::FrameIndex tip = 0;
  std::vector<int> q_index;  // Pinocchio's q index of each of our joints
};

inline pinocchio::JointModel toPinocchioJoint(const model::Frame& frame) {
  const Eigen::Vector3d& a = frame.axis;
  if (frame.joint_type == model::JointType::kPrismatic) {
    if (a == Eigen::Vector3d::UnitX()) return pinocchio::JointModelPX();
    if (a == Eigen::Vector3d::UnitY()) return pinocchio::JointModelPY();
    if (a == Eigen::Vector3d::UnitZ()) return pinocchio::JointModelPZ();
    return pinocchio::JointModelPrismaticUnaligned(a);
  }
  // A continuous joint as a revolute one (Pinocchio's parser makes it a unit circle with nq = 2).
  if (a == Eigen::Vector3d::UnitX()) return pinocchio::JointModelRX();
  if (a == Eigen::Vector3d::UnitY()) return pinocchio::JointModelRY();
  if (a == Eigen::Vector3d::UnitZ()) return pinocchio::JointModelRZ();
  return pinocchio::JointModelRevoluteUnaligned(a);
}

inline PinocchioRobot toPinocchio(const model::Model& model, const std::string& tip) {
  PinocchioRobot robot;
  std::vector<pinocchio::JointIndex> joint(static_cast<size_t>(model.nframes()), 0);  // the joint moving each link
  std::vector<pinocchio::SE3> in_joint(static_cast<size_t>(model.nframes()));         // the link in that joint's frame
  const auto se3 = [](const Eigen::Isometry3d& t) { return pinocchio::SE3(t.linear(), t.translation()); };
  in_joint[0] = se3(model.frame(0).origin);
  robot.model.addFrame(pinocchio::Frame(model.frame(0).name, 0, in_joint[0], pinocchio::BODY));
  for (int f = 1; f < model.nframes(); ++f) {
    const model::Frame& frame = model.frame(f);
    const auto parent = static_cast<size_t>(frame.parent);
    const pinocchio::SE3 placement = in_joint[parent] * se3(frame.origin);
    if (frame.joint_type == model::JointType::kFixed) {
      joint[f] = joint[parent];
      in_joint[f] = placement;
    } else {
      joint[f] = robot.model.addJoint(joint[parent], toPinocchioJoint(frame), placement, frame.joint_name);
      in_joint[f] = pinocchio::SE3::Identity();
    }
    robot.model.addFrame(pinocchio::Frame(frame.name, joint[f], in_joint[f], pinocchio::BODY));
  }
  robot.tip = robot.model.getFrameId(tip);
  robot.q_index.resize(static_cast<size_t>(model.nq()));
  for (int j = 0; j < model.nq(); ++j) {
    robot.q_index[static_cast<size_t>(j)] = robot.model.idx_qs[robot.model.getJointId(model.jointName(j))];
  }
  return robot;
}

}  // namespace handarm::bench
