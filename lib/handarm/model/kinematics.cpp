#include "handarm/model/kinematics.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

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
// [4 c + r], t at [12 + r]), two rows at a time: rows 0-1 and rows 2-3 of a column as one vector of GCC's and
// Clang's vector extension (SSE2 on x86-64), each lane the same IEEE operation as scalar code. Eigen's products
// of 3 x 3 blocks of 4 x 4 matrices are not inlined and cost as much as the arithmetic.
constexpr int kT = 12;
inline int at(int r, int c) { return 4 * c + r; }

typedef double Pair __attribute__((vector_size(16)));
inline Pair splat(double x) { return Pair{x, x}; }
inline Pair load(const double* p) {
  Pair v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// Column `col` of the 3 x 4 block of a 4 x 4 storage; lane 1 of `bottom` (row 3) is never stored.
struct Column {
  Pair top, bottom;
};
inline Column column(const double* m, int col) { return {load(m + 4 * col), load(m + 4 * col + 2)}; }
inline void store(double* m, int col, const Column& v) {
  std::memcpy(m + 4 * col, &v.top, sizeof v.top);
  m[4 * col + 2] = v.bottom[0];
}
inline Column operator+(const Column& a, const Column& b) { return {a.top + b.top, a.bottom + b.bottom}; }
inline Column operator-(const Column& a, const Column& b) { return {a.top - b.top, a.bottom - b.bottom}; }

// A rotation by its columns (named members rather than an array, so that they stay in registers).
struct Rotation {
  Column x, y, z;
};
inline Rotation rotation(const double* m) { return {column(m, 0), column(m, 1), column(m, 2)}; }
inline void store(double* m, const Rotation& r) {
  store(m, 0, r.x);
  store(m, 1, r.y);
  store(m, 2, r.z);
}

// R (a0 a1 a2)ᵀ, summed in the order Eigen sums a 3 x 3 block of a 4 x 4 matrix times a vector (rows 0 and 1 as
// one packet, (a0 + a1) + a2; row 2 on its own, a0 + (a1 + a2)), so that the results stay bit for bit what they
// were with Eigen's products.
inline Column times(const Rotation& r, double a0, double a1, double a2) {
  const Pair p0 = splat(a0), p1 = splat(a1), p2 = splat(a2);
  return {(r.x.top * p0 + r.y.top * p1) + r.z.top * p2, r.x.bottom * p0 + (r.y.bottom * p1 + r.z.bottom * p2)};
}
inline Column times(const Rotation& r, const Eigen::Vector3d& v) { return times(r, v.x(), v.y(), v.z()); }
// R · the rotation of the 4 x 4 storage m.
inline Rotation times(const Rotation& r, const double* m) {
  return {times(r, m[at(0, 0)], m[at(1, 0)], m[at(2, 0)]), times(r, m[at(0, 1)], m[at(1, 1)], m[at(2, 1)]),
          times(r, m[at(0, 2)], m[at(1, 2)], m[at(2, 2)])};
}
// R · m for a 3 x 3 matrix m.
inline Rotation times(const Rotation& r, const Eigen::Matrix3d& m) {
  return {times(r, m(0, 0), m(1, 0), m(2, 0)), times(r, m(0, 1), m(1, 1), m(2, 1)),
          times(r, m(0, 2), m(1, 2), m(2, 2))};
}

// Columns a and b turned in their plane by the angle of sine s and cosine c: R · Rot(axis, angle) for the
// coordinate axis that is the third column, two columns instead of a 3 x 3 product.
inline void turn(Column& a, Column& b, double s, double c) {
  const Pair pc = splat(c), ps = splat(s);
  const Column a0 = a, b0 = b;
  a = {pc * a0.top + ps * b0.top, pc * a0.bottom + ps * b0.bottom};
  b = {pc * b0.top - ps * a0.top, pc * b0.bottom - ps * a0.bottom};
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
  // The joint frame at q = 0, parent · origin, which the joint then turns or shifts.
  Rotation linear = rotation(parent);
  Column translation = column(parent, 3) + times(linear, origin[kT], origin[kT + 1], origin[kT + 2]);
  if (!model.originIsTranslation(f)) linear = times(linear, origin);
  const Eigen::Vector3d& axis = frame.axis;
  switch (frame.joint_type) {
    case JointType::kFixed: break;
    case JointType::kRevolute:
    case JointType::kContinuous: {
      // Every joint of the robots here turns about a coordinate axis, in either direction.
      if (std::abs(axis.z()) == 1.0) {
        turn(linear.x, linear.y, axis.z() * s, c);
      } else if (std::abs(axis.x()) == 1.0) {
        turn(linear.y, linear.z, axis.x() * s, c);
      } else if (std::abs(axis.y()) == 1.0) {
        turn(linear.z, linear.x, axis.y() * s, c);
      } else {
        linear = times(linear, axisRotation(axis, s, c));
      }
      break;
    }
    case JointType::kPrismatic: {
      const Eigen::Vector3d offset = axis * jointValue(frame, q);
      translation = translation + times(linear, offset);
      break;
    }
  }
  store(pose, linear);
  store(pose, 3, translation);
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
      const Frame& frame = model.frame(frame_at(k));
      if (frame.q_index >= 0) {
        sinCos(jointValue(frame, q), sines[k - begin], cosines[k - begin]);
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
// ẋ = J(q) q̇) to `add(q_index, linear x y z, angular x y z)`: a revolute joint with world axis z through o moves
// the point p with velocity z × (p − o) and turns it with z; a prismatic joint translates it along z. A mimic
// joint moves m q̇ of its leader's q̇: its column, times m, is added into the leader's.
template <typename Add>
void forEachJacobianColumn(const Model& model, const Data& data, int frame_index, const Eigen::Vector3d& point,
                           Add&& add) {
  const double* tip = data.oMf[frame_index].data();
  const Column p = times(rotation(tip), point) + column(tip, 3);
  for (const int k : model.supportOf(frame_index)) {
    const Frame& frame = model.frame(k);
    const double* pose = data.oMf[k].data();
    const Column z = times(rotation(pose), frame.axis);
    const double m = frame.multiplier;  // 1 but for mimic joints, and exact then
    const double z0 = m * z.top[0], z1 = m * z.top[1], z2 = m * z.bottom[0];
    if (frame.joint_type == JointType::kPrismatic) {
      add(frame.q_index, z0, z1, z2, 0.0, 0.0, 0.0);
    } else {
      const Column r = p - column(pose, 3);
      const double r0 = r.top[0], r1 = r.top[1], r2 = r.bottom[0];
      add(frame.q_index, z1 * r2 - z2 * r1, z2 * r0 - z0 * r2, z0 * r1 - z1 * r0, z0, z1, z2);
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
                          out[0] += l0, out[1] += l1, out[2] += l2, out[3] += a0, out[4] += a1, out[5] += a2;
                        });
}

void framePositionJacobian(const Model& model, const Data& data, int frame_index, const Eigen::Vector3d& point,
                           Eigen::Ref<Eigen::Matrix3Xd> jacobian) {
  jacobian.setZero();
  forEachJacobianColumn(model, data, frame_index, point,
                        [&](int column, double l0, double l1, double l2, double, double, double) {
                          double* out = &jacobian(0, column);
                          out[0] += l0, out[1] += l1, out[2] += l2;
                        });
}

}  // namespace handarm::model
