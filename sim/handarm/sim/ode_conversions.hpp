// Inside the plant: Eigen <-> ODE (rotations, vectors, the poses of geoms and bodies).
#pragma once

#include <ode/ode.h>
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace handarm::sim::detail {

inline void toOde(const Eigen::Matrix3d& m, dMatrix3 r) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r[4 * i + j] = m(i, j);
    r[4 * i + 3] = 0.0;
  }
}

inline Eigen::Matrix3d fromOde(const dReal* r) {
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m(i, j) = r[4 * i + j];
  }
  return m;
}

inline Eigen::Vector3d vector(const dReal* v) { return Eigen::Vector3d(v[0], v[1], v[2]); }

inline void placeGeom(dGeomID geom, const Eigen::Isometry3d& pose) {
  dMatrix3 rotation;
  toOde(pose.linear(), rotation);
  dGeomSetPosition(geom, pose.translation().x(), pose.translation().y(), pose.translation().z());
  dGeomSetRotation(geom, rotation);
}

inline void placeBody(dBodyID body, const Eigen::Isometry3d& pose) {
  dMatrix3 rotation;
  toOde(pose.linear(), rotation);
  dBodySetPosition(body, pose.translation().x(), pose.translation().y(), pose.translation().z());
  dBodySetRotation(body, rotation);
  dBodySetLinearVel(body, 0, 0, 0);
  dBodySetAngularVel(body, 0, 0, 0);
}

inline Eigen::Isometry3d bodyPose(dBodyID body) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = fromOde(dBodyGetRotation(body));
  pose.translation() = vector(dBodyGetPosition(body));
  return pose;
}

}  // namespace handarm::sim::detail
