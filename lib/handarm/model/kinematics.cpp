#include "handarm/model/kinematics.hpp"

#include <algorithm>
#include <cmath>

namespace handarm::model {
namespace {

// sin and cos of one angle (libm's, which the compiler fuses into one sincos call).
inline void sinCos(double x, double& s, double& c) {
  s = std::sin(x);
  c = std::cos(x);
}

// Rodrigues' formula for a unit axis and the sine and cosine of the angle.
Eigen::Matrix3d axisRotation(const Eigen::Vector3d& a, double s, double c) {
  const double v = 1.0 - c;
  Eigen::Matrix3d r;
  r << c + a.x() * a.x() * v, a.x() * a.y() * v - a.z() * s, a.x() * a.z() * v + a.y() * s,
      a.y() * a.x() * v + a.z() * s, c + a.y() * a.y() * v, a.y() * a.z() * v - a.x() * s,
      a.z() * a.x() * v - a.y() * s, a.z() * a.y() * v + a.x() * s, c + a.z() * a.z() * v;
  return r;
}

// The poses are worked on in Eigen's storage of an Isometry3d, a column-major 4 x 4 matrix (R(r, c) at
// [4 c + r], t at [12 + r]), with loops of constant bounds the compiler unrolls: Eigen's products of 3 x 3
// blocks of 4 x 4 matrices are not inlined and cost as much as the arithmetic.
constexpr int kT = 12;
inline int at(int r, int c) { return 4 * c + r; }

// Row `row` of a 3 x 3 matrix times a 3-vector, a0 + a1 + a2, summed in the order Eigen sums it for a 3 x 3 block
// of a 4 x 4 matrix (rows 0 and 1 as one packet, row 2 on its own), so that the results stay bit for bit
// what they were with Eigen's products.
inline double sum3(int row, double a0, double a1, double a2) { return row < 2 ? (a0 + a1) + a2 : a0 + (a1 + a2); }

// out = R · Rot(axis, angle) from the angle's sine and cosine, R and out 4 x 4 storages. Joints about a
// coordinate axis (every joint of the robots here) take a plane rotation of two columns instead of a full
// 3 x 3 product.
void rotateAboutAxis(const double* r, const Eigen::Vector3d& axis, double s, double c, double* out) {
  for (int k = 0; k < 3; ++k) {
    const double sign = axis[k];
    if (std::abs(sign) != 1.0) continue;
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    const double signed_s = sign * s;
    for (int row = 0; row < 3; ++row) {
      const double ri = r[at(row, i)], rj = r[at(row, j)];
      out[at(row, k)] = r[at(row, k)];
      out[at(row, i)] = c * ri + signed_s * rj;
      out[at(row, j)] = c * rj - signed_s * ri;
    }
    return;
  }
  const Eigen::Matrix3d turn = axisRotation(axis, s, c);
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 3; ++col) {
      out[at(row, col)] =
          sum3(row, r[at(row, 0)] * turn(0, col), r[at(row, 1)] * turn(1, col), r[at(row, 2)] * turn(2, col));
    }
  }
}

}  // namespace

Data::Data(const Model& model) : oMf(model.nframes(), Eigen::Isometry3d::Identity()) {}

namespace {

// oMf[f] of a frame other than the root from its parent's pose, its origin and its joint value.
// `s` and `c`: the sine and cosine of the frame's joint value (used by revolute joints).
inline void updateFrame(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q, int f, double s,
                        double c) {
  const Frame& frame = model.frame(f);
  const double* parent = data.oMf[static_cast<size_t>(frame.parent)].data();
  const double* origin = frame.origin.data();
  double* pose = data.oMf[static_cast<size_t>(f)].data();
  // The joint frame at q = 0: parent · origin (into `pose`, which the joint then turns or shifts).
  double joint_frame[16];
  double* linear =
      frame.joint_type == JointType::kFixed || frame.joint_type == JointType::kPrismatic ? pose : joint_frame;
  for (int row = 0; row < 3; ++row) {
    const double r0 = parent[at(row, 0)], r1 = parent[at(row, 1)], r2 = parent[at(row, 2)];
    pose[kT + row] = parent[kT + row] + sum3(row, r0 * origin[kT], r1 * origin[kT + 1], r2 * origin[kT + 2]);
    if (model.originIsTranslation(f)) {
      for (int col = 0; col < 3; ++col) linear[at(row, col)] = parent[at(row, col)];
    } else {
      for (int col = 0; col < 3; ++col) {
        linear[at(row, col)] = sum3(row, r0 * origin[at(0, col)], r1 * origin[at(1, col)], r2 * origin[at(2, col)]);
      }
    }
  }
  switch (frame.joint_type) {
    case JointType::kFixed: break;
    case JointType::kRevolute:
    case JointType::kContinuous: rotateAboutAxis(joint_frame, frame.axis, s, c, pose); break;
    case JointType::kPrismatic: {
      const Eigen::Vector3d shift = frame.axis * q[frame.q_index];
      for (int row = 0; row < 3; ++row) {
        pose[kT + row] +=
            sum3(row, pose[at(row, 0)] * shift.x(), pose[at(row, 1)] * shift.y(), pose[at(row, 2)] * shift.z());
      }
      break;
    }
  }
}

// The poses of `frames` (each after its parent) in blocks: first the sines and cosines of a block's joints, in a
// pass of their own since they do not depend on each other (the processor overlaps them, where inside the chain
// of poses each would wait for the previous pose), then the block's poses.
// `frame_at(k)` for k in [0, count).
template <typename FrameAt>
void updateFrames(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q, size_t count,
                  FrameAt&& frame_at) {
  constexpr size_t kBlock = 32;
  double sines[kBlock], cosines[kBlock];
  for (size_t begin = 0; begin < count; begin += kBlock) {
    const size_t end = std::min(count, begin + kBlock);
    for (size_t k = begin; k < end; ++k) {
      const int j = model.frame(frame_at(k)).q_index;
      if (j >= 0) {
        sinCos(q[j], sines[k - begin], cosines[k - begin]);
      } else {
        sines[k - begin] = 0.0, cosines[k - begin] = 1.0;
      }
    }
    for (size_t k = begin; k < end; ++k) updateFrame(model, data, q, frame_at(k), sines[k - begin], cosines[k - begin]);
  }
}

}  // namespace

void forwardKinematics(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q) {
  model.checkConfiguration(q);
  data.oMf[0] = model.frame(0).origin;
  updateFrames(model, data, q, static_cast<size_t>(model.nframes() - 1),
               [](size_t k) { return static_cast<int>(k + 1); });
}

void forwardKinematics(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q, int frame_index) {
  model.checkConfiguration(q);
  data.oMf[0] = model.frame(0).origin;
  const std::vector<int>& path = model.pathTo(frame_index);  // path[0] is the root
  updateFrames(model, data, q, path.size() - 1, [&path](size_t k) { return path[k + 1]; });
}

namespace {

// Visits the joints that move frame `frame_index` and hands each one's Jacobian column (memo eq. 3,
// ẋ = J(q) q̇) to `write(q_index, linear x y z, angular x y z)`: a revolute joint with world axis z through o moves
// the point p with velocity z × (p − o) and turns it with z; a prismatic joint translates it along z.
template <typename Write>
void forEachJacobianColumn(const Model& model, const Data& data, int frame_index, const Eigen::Vector3d& point,
                           Write&& write) {
  const double* tip = data.oMf[frame_index].data();
  const auto tipPoint = [&](int row) {
    return sum3(row, tip[at(row, 0)] * point.x(), tip[at(row, 1)] * point.y(), tip[at(row, 2)] * point.z()) +
           tip[kT + row];
  };
  const double p0 = tipPoint(0), p1 = tipPoint(1), p2 = tipPoint(2);
  // Named scalars rather than small arrays: the compiler packs arrays into vector loads of what was just
  // stored lane by lane, a store-forwarding stall that cost more than the arithmetic.
  for (const int k : model.supportOf(frame_index)) {
    const Frame& frame = model.frame(k);
    const double* pose = data.oMf[k].data();
    const double ax = frame.axis.x(), ay = frame.axis.y(), az = frame.axis.z();
    const double z0 = sum3(0, pose[at(0, 0)] * ax, pose[at(0, 1)] * ay, pose[at(0, 2)] * az);
    const double z1 = sum3(1, pose[at(1, 0)] * ax, pose[at(1, 1)] * ay, pose[at(1, 2)] * az);
    const double z2 = sum3(2, pose[at(2, 0)] * ax, pose[at(2, 1)] * ay, pose[at(2, 2)] * az);
    if (frame.joint_type == JointType::kPrismatic) {
      write(frame.q_index, z0, z1, z2, 0.0, 0.0, 0.0);
    } else {
      const double r0 = p0 - pose[kT], r1 = p1 - pose[kT + 1], r2 = p2 - pose[kT + 2];
      write(frame.q_index, z1 * r2 - z2 * r1, z2 * r0 - z0 * r2, z0 * r1 - z1 * r0, z0, z1, z2);
    }
  }
}

}  // namespace

void frameJacobian(const Model& model, const Data& data, int frame_index, const Eigen::Vector3d& point,
                   Eigen::Ref<Matrix6Xd> jacobian) {
  jacobian.setZero();
  forEachJacobianColumn(model, data, frame_index, point,
                        [&](int column, double l0, double l1, double l2, double a0, double a1, double a2) {
                          double* out = &jacobian(0, column);
                          out[0] = l0, out[1] = l1, out[2] = l2, out[3] = a0, out[4] = a1, out[5] = a2;
                        });
}

void framePositionJacobian(const Model& model, const Data& data, int frame_index, const Eigen::Vector3d& point,
                           Eigen::Ref<Eigen::Matrix3Xd> jacobian) {
  jacobian.setZero();
  forEachJacobianColumn(model, data, frame_index, point,
                        [&](int column, double l0, double l1, double l2, double, double, double) {
                          double* out = &jacobian(0, column);
                          out[0] = l0, out[1] = l1, out[2] = l2;
                        });
}

}  // namespace handarm::model
