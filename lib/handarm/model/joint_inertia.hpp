// The inertia a joint moves: what its effort must accelerate, for an acceleration limit where the URDF gives
// none (the URDF has an effort limit per joint, no acceleration limit).
#pragma once

#include "handarm/model/kinematics.hpp"
#include "handarm/model/model.hpp"

namespace handarm::model {

// The inertia of every link that joint `q_index` moves, about its axis (kg·m²; for a prismatic joint the mass they
// carry, kg), at the q of the last forwardKinematics call and with the other joints held: the diagonal element
// M_ii of the joint-space inertia matrix. Links without an <inertial> add nothing.
double jointAxisInertia(const Model& model, const Data& data, int q_index);

}  // namespace handarm::model
