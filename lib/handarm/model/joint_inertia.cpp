#include "handarm/model/joint_inertia.hpp"

#include <algorithm>

namespace handarm::model {

double jointAxisInertia(const Model& model, const Data& data, int q_index) {
  const int joint_frame = model.jointFrame(q_index);
  const Eigen::Isometry3d& joint_pose = data.oMf[static_cast<size_t>(joint_frame)];
  const Eigen::Vector3d axis = joint_pose.linear() * model.frame(joint_frame).axis;
  const bool prismatic = model.jointType(q_index) == JointType::kPrismatic;
  double inertia = 0.0;
  for (int f = 0; f < model.nframes(); ++f) {
    const Frame& frame = model.frame(f);
    const std::vector<int>& path = model.pathTo(f);
    if (!frame.has_inertial || std::find(path.begin(), path.end(), joint_frame) == path.end()) continue;
    const double mass = frame.inertial.mass;
    if (prismatic) {
      inertia += mass;
      continue;
    }
    // About the axis through the joint: the link's own inertia about its centre of mass, and the parallel axis.
    const Eigen::Isometry3d com = data.oMf[static_cast<size_t>(f)] * frame.inertial.com;
    const Eigen::Vector3d arm = axis.cross(com.translation() - joint_pose.translation());
    inertia +=
        axis.dot(com.linear() * frame.inertial.inertia * com.linear().transpose() * axis) + mass * arm.squaredNorm();
  }
  return inertia;
}

}  // namespace handarm::model
