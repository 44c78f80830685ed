// The joint servo's model-based parts, free of ODE: default gains from the link inertias and the
// gravity torques for the feed-forward compensation (what users of Unimation controllers expect).
//
// The servo law (applied by Plant every substep h, per joint):
//   v_ref = clamp(v_ff + kp / kd (q_set - q), -v_max, v_max)
//   tau   = clamp(kd (v_ref - q̇'), -(e_max - |g|), e_max - |g|) + g(q)
// which is the PD law kp (q_set - q) + kd (v_ff - q̇') + g(q) while neither the velocity limit v_max
// nor the effort limit e_max binds. The damping acts on the velocity q̇' at the end of the substep
// (ODE's joint motor with CFM = 1 / kd), so the servo is stable whenever (ω h)² < 4 + 4 ζ ω h,
// ω² = kp / M, ζ = kd / (2 sqrt(kp M)), M the inertia the joint moves; and in contact ODE solves it
// with the contact, so that at rest the joint applies exactly kp (q_set - q) + g(q). A joint at its
// velocity limit is held to v_ref by a rigid motor (CFM = 0), braking with up to e_max.
#pragma once

#include <Eigen/Core>

#include "handarm/model/kinematics.hpp"
#include "handarm/sim/plant.hpp"

namespace handarm::sim {

// 10 Hz: a Puma joint servo's position bandwidth; the default gains reach it at the joint's largest
// inertia and are faster and overdamped below it.
constexpr double kDefaultServoBandwidth = 2.0 * 3.14159265358979323846 * 10.0;  // rad/s

// An upper bound on the inertia each joint can move, over all configurations: every link beyond
// the joint counted with its COM at its largest possible distance from the axis (the sum of the
// offsets along the chain) and its largest principal inertia. kg m^2 (kg for prismatic joints).
Eigen::VectorXd largestJointInertia(const model::Model& model);

// Critically damped gains at `bandwidth` for the largest inertia M̄ of each joint:
// kp = M̄ ω², kd = 2 M̄ ω. Where a joint moves less inertia it settles faster and overdamped, so
// one choice settles every joint of every robot in about 6 / ω (0.1 s at 10 Hz) unless a velocity
// or effort limit binds.
ServoGains defaultServoGains(const model::Model& model, double bandwidth = kDefaultServoBandwidth);

// Joint torques that hold the robot still against `gravity` (m/s², base frame) at the q of the
// last forwardKinematics call: τ = -Σ_links J_com(link)ᵀ m_link gravity, over the independent joints (the plant holds a
// mimic joint with a motor of its own). Does not allocate.
void gravityTorques(const model::Model& model, const model::Data& data, const Eigen::Vector3d& gravity,
                    Eigen::Ref<Eigen::VectorXd> torque);

}  // namespace handarm::sim
