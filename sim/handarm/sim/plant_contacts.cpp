// The plant's contacts (ODE's collision callback -> soft contact joints and State::contacts) and its
// outputs: joint torques, force sensors, contact forces and the free objects' motion.
#include <cstdint>
#include <utility>

#include "handarm/sim/ode_conversions.hpp"
#include "handarm/sim/plant_world.hpp"
#include "handarm/sim/sensor_noise.hpp"

namespace handarm::sim {

using namespace detail;

namespace {

// The softer of the two sides' materials; a robot link has none, and two links meet with the default.
const ContactMaterial& contactMaterial(const ContactMaterial* a, const ContactMaterial* b) {
  static const ContactMaterial link_on_link;
  if (!a || !b) return a ? *a : b ? *b : link_on_link;
  return a->stiffness <= b->stiffness ? *a : *b;
}

// Soft contact from a spring-damper, for one substep h (ODE manual, "Soft constraint and CFM").
void setSurface(dSurfaceParameters& surface, const ContactMaterial& material, double h) {
  surface.mode = dContactSoftERP | dContactSoftCFM | dContactApprox1;
  surface.mu = material.friction;
  surface.soft_erp = h * material.stiffness / (h * material.stiffness + material.damping);
  surface.soft_cfm = 1.0 / (h * material.stiffness + material.damping);
}

}  // namespace

void Plant::World::nearCallback(void* data, dGeomID a, dGeomID b) { static_cast<World*>(data)->addContacts(a, b); }

void Plant::World::addContacts(dGeomID a, dGeomID b) {
  const GeomInfo* info_a = &infoOf(a);
  const GeomInfo* info_b = &infoOf(b);
  if (info_a->is_static && info_b->is_static) return;
  // The robot is side a.
  if (info_b->side.frame >= 0 && info_a->side.frame < 0) {
    std::swap(a, b);
    std::swap(info_a, info_b);
  }
  dBodyID body_a = dGeomGetBody(a);
  dBodyID body_b = dGeomGetBody(b);
  if (body_a == body_b) return;
  if (info_b->side.frame >= 0 && selfCollisionOff(info_a->group, info_b->group)) return;
  // ODE wants the body first: a static side a (a robot base link, a plane) goes second.
  const bool reversed = body_a == nullptr;
  if (reversed) std::swap(body_a, body_b);
  const int found = dCollide(a, b, kMaxContactsPerPair, pair_contacts, sizeof(dContactGeom));
  const ContactMaterial& material = contactMaterial(info_a->material, info_b->material);
  for (int k = 0; k < found; ++k) {
    const int index = static_cast<int>(state.contacts.size());
    if (index >= config.max_contacts) {
      state.dropped_contacts += static_cast<std::uint64_t>(found - k);
      return;
    }
    dContact contact{};
    contact.geom = pair_contacts[k];
    if (reversed) {
      std::swap(contact.geom.g1, contact.geom.g2);
      for (int j = 0; j < 3; ++j) contact.geom.normal[j] = -contact.geom.normal[j];
    }
    setSurface(contact.surface, material, h);
    const dJointID joint = dJointCreateContact(world, contact_group, &contact);
    dJointAttach(joint, body_a, body_b);
    dJointSetFeedback(joint, &contact_feedback[index]);
    contact_reversed[index] = reversed;
    Contact& out = state.contacts.emplace_back();
    out.a = info_a->side;
    out.b = info_b->side;
    out.position = vector(pair_contacts[k].pos);
    out.normal = vector(pair_contacts[k].normal);
    out.depth = pair_contacts[k].depth;
    if (info_a->sensor >= 0) state.sensors[info_a->sensor].contact = true;
    if (info_b->sensor >= 0) state.sensors[info_b->sensor].contact = true;
  }
}

void Plant::World::collide() {
  dJointGroupEmpty(contact_group);
  state.contacts.clear();
  dSpaceCollide2(reinterpret_cast<dGeomID>(robot_space), reinterpret_cast<dGeomID>(environment_space), this,
                 &nearCallback);
  if (!object_bodies.empty()) dSpaceCollide(environment_space, this, &nearCallback);
  if (config.self_collision) dSpaceCollide(robot_space, this, &nearCallback);
}

Eigen::Vector3d Plant::World::forceOnA(size_t contact) const {
  const Eigen::Vector3d on_body1 = vector(contact_feedback[contact].f1);
  return contact_reversed[contact] ? Eigen::Vector3d(-on_body1) : on_body1;
}

// The wrench a sensor's part that is not welded received from the rest of the robot in the last substep:
// Newton-Euler on the part as it moved with its body, m dv/h = f + F + m g and I dw/h + w x I w = t + T
// (F, T: its contacts' force and torque about its COM), the lever arms where the substep began, as ODE's
// constraints take them. A weld's feedback is this wrench as ODE solves it.
void Plant::World::partWrench(size_t s) {
  const Sensor& sensor = sensors[s];
  Eigen::Vector3d contact_force = Eigen::Vector3d::Zero(), contact_torque = Eigen::Vector3d::Zero();
  const auto in_part = [&](const ContactSide& side) {
    return side.frame >= 0 && layout.part_of_frame[side.frame] == static_cast<int>(s);
  };
  for (size_t c = 0; c < state.contacts.size(); ++c) {
    const Contact& contact = state.contacts[c];
    const bool on_a = in_part(contact.a);
    if (!on_a && !in_part(contact.b)) continue;
    const Eigen::Vector3d force = on_a ? forceOnA(c) : Eigen::Vector3d(-forceOnA(c));
    contact_force += force;
    contact_torque += (contact.position - sensor.com_before).cross(force);
  }
  const Eigen::Vector3d angular = vector(dBodyGetAngularVel(sensor.body));
  const Eigen::Vector3d turn = angular - sensor.angular_before;
  const Eigen::Vector3d dv =
      vector(dBodyGetLinearVel(sensor.body)) + angular.cross(sensor.lever) - sensor.linear_before;
  const Eigen::Matrix3d inertia = sensor.rotation_before * sensor.inertia * sensor.rotation_before.transpose();
  const Eigen::Vector3d force = sensor.mass * (dv / h - config.gravity) - contact_force;
  const Eigen::Vector3d torque =
      inertia * turn / h + sensor.angular_before.cross(inertia * sensor.angular_before) - contact_torque;
  dJointFeedback& feedback = sensor_feedback[s];
  for (int j = 0; j < 3; ++j) {
    feedback.f1[j] = force[j];
    feedback.t1[j] = torque[j];
  }
}

// After readJoints (the angle is unwrapped once per substep: a second unwrap can change q by a bit).
void Plant::World::readOutputs() {
  for (int i = 0; i < model.nq(); ++i) {
    // The motor's constraint force is a pure torque (force) along the axis on the link it moves.
    const dJointFeedback& feedback = motor_feedback[i];
    dVector3 axis;
    if (servos[i].prismatic) {
      dJointGetLMotorAxis(servos[i].motor, 0, axis);
    } else {
      dJointGetAMotorAxis(servos[i].motor, 0, axis);
    }
    const double motor = vector(axis).dot(vector(servos[i].prismatic ? feedback.f1 : feedback.t1));
    state.torque[i] = motor + gravity_torque[i];
  }
  for (size_t s = 0; s < sensors.size(); ++s) {
    const Sensor& sensor = sensors[s];
    const SensorConfig& sensor_config = config.sensors[s];
    const dJointFeedback& feedback = sensor_feedback[s];
    const Eigen::Isometry3d body = bodyPose(sensor.body);
    const Eigen::Vector3d origin = body * sensor.origin;
    // The part receives (f1, t1 about its COM) from the link before it, and exerts the opposite.
    const Eigen::Vector3d force = -vector(feedback.f1);
    const Eigen::Vector3d torque = -(vector(feedback.t1) + (body * sensor.com - origin).cross(vector(feedback.f1)));
    readSensor(sensor_config, body.linear() * sensor.axes, force, torque, rng, normal, state.sensors[s]);
  }
  for (size_t c = 0; c < state.contacts.size(); ++c) state.contacts[c].force_on_a = forceOnA(c);
  for (size_t o = 0; o < object_bodies.size(); ++o) {
    ObjectState& object = state.objects[o];
    object.pose = bodyPose(object_bodies[o]);
    object.linear_velocity = vector(dBodyGetLinearVel(object_bodies[o]));
    object.angular_velocity = vector(dBodyGetAngularVel(object_bodies[o]));
  }
}

}  // namespace handarm::sim
