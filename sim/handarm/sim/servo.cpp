#include "handarm/sim/servo.hpp"

#include <Eigen/Eigenvalues>

namespace handarm::sim {
namespace {

bool isAncestorOrSelf(const model::Model& model, int ancestor, int frame) {
  for (int f = frame; f >= 0; f = model.frame(f).parent) {
    if (f == ancestor) return true;
  }
  return false;
}

// The farthest the origin of `frame` can be from that of its ancestor `joint_frame`: the lengths of
// the joint offsets in between, plus the travel of the prismatic joints in between.
double largestReach(const model::Model& model, int joint_frame, int frame) {
  double reach = 0.0;
  for (int f = frame; f != joint_frame; f = model.frame(f).parent) {
    const model::Frame& link = model.frame(f);
    reach += link.origin.translation().norm();
    if (link.joint_type == model::JointType::kPrismatic) {
      const model::JointLimits& limits = model.limits(link.q_index);
      reach += std::max(std::abs(limits.lower), std::abs(limits.upper));
    }
  }
  return reach;
}

}  // namespace

Eigen::VectorXd largestJointInertia(const model::Model& model) {
  Eigen::VectorXd inertia = Eigen::VectorXd::Zero(model.nq());
  for (int i = 0; i < model.nq(); ++i) {
    const int joint_frame = model.jointFrame(i);
    const bool prismatic = model.jointType(i) == model::JointType::kPrismatic;
    for (int f = joint_frame; f < model.nframes(); ++f) {
      const model::Frame& link = model.frame(f);
      if (!link.has_inertial || !isAncestorOrSelf(model, joint_frame, f)) continue;
      const model::Inertial& inertial = link.inertial;
      if (prismatic) {
        inertia[i] += inertial.mass;
        continue;
      }
      const double distance = largestReach(model, joint_frame, f) + inertial.com.translation().norm();
      const double principal = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(inertial.inertia, Eigen::EigenvaluesOnly)
                                   .eigenvalues()
                                   .maxCoeff();
      inertia[i] += inertial.mass * distance * distance + principal;
    }
  }
  return inertia;
}

ServoGains defaultServoGains(const model::Model& model, double bandwidth) {
  const Eigen::VectorXd inertia = largestJointInertia(model);
  return ServoGains{inertia * (bandwidth * bandwidth), inertia * (2.0 * bandwidth)};
}

void gravityTorques(const model::Model& model, const model::Data& data, const Eigen::Vector3d& gravity,
                    Eigen::Ref<Eigen::VectorXd> torque) {
  torque.setZero();
  for (int f = 0; f < model.nframes(); ++f) {
    const model::Frame& link = model.frame(f);
    if (!link.has_inertial) continue;
    const Eigen::Vector3d weight = link.inertial.mass * gravity;
    const Eigen::Vector3d com = data.oMf[f] * link.inertial.com.translation();
    for (const int k : model.supportOf(f)) {
      const model::Frame& joint = model.frame(k);
      if (!joint.mimic_of.empty()) continue;  // the plant's follower motor holds a mimic joint (plant_dynamics.cpp)
      const Eigen::Vector3d axis = data.oMf[k].linear() * joint.axis;
      const Eigen::Vector3d motion =
          joint.joint_type == model::JointType::kPrismatic ? axis : axis.cross(com - data.oMf[k].translation());
      torque[joint.q_index] -= motion.dot(weight);
    }
  }
}

}  // namespace handarm::sim
