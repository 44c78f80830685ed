// Forward kinematics and Jacobians over a Model, writing into a preallocated Data. None of these
// calls allocates on the heap once the Data exists (tests/test_kinematics.cpp counts allocations).
#pragma once

#include <vector>

#include "handarm/model/model.hpp"

namespace handarm::model {

using Matrix6Xd = Eigen::Matrix<double, 6, Eigen::Dynamic>;

// The workspace of the kinematics algorithms, sized for one model.
struct Data {
  explicit Data(const Model& model);
  // Pose of every frame in the base (root) frame, from the last forwardKinematics call.
  std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>> oMf;
};

// Poses of all frames at q. Throws ModelError (kWrongSize, kNotFinite) on a bad q.
void forwardKinematics(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q);
// Poses of the frames from the root to `frame_index` only (Model::pathTo), which is all that frame's
// Jacobian needs: on a tree the other branches are not computed (and keep their last poses).
void forwardKinematics(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q, int frame_index);

// Geometric Jacobian (6 x nq, linear rows first, base frame) of the point `point` fixed in frame
// `frame_index` (given in that frame's coordinates), at the q of the last forwardKinematics call.
void frameJacobian(const Model& model, const Data& data, int frame_index, const Eigen::Vector3d& point,
                   Eigen::Ref<Matrix6Xd> jacobian);
inline void frameJacobian(const Model& model, const Data& data, int frame_index, Eigen::Ref<Matrix6Xd> jacobian) {
  frameJacobian(model, data, frame_index, Eigen::Vector3d::Zero(), jacobian);
}

// The 3 x nq position Jacobian of the same point.
void framePositionJacobian(const Model& model, const Data& data, int frame_index, const Eigen::Vector3d& point,
                           Eigen::Ref<Eigen::Matrix3Xd> jacobian);

}  // namespace handarm::model
