// One step of the plant: the servos, ODE's step, the joints read back and held within their limits.
//
// ODE's stops act only once a joint is past them and then push it back softly, and a servo at its
// effort limit cannot keep its neighbours from driving its joint faster than its velocity limit. So
// after every substep a joint past a position limit is put back on it, and one past its velocity
// limit (or moving out of a limit) slowed to it, its links and all beyond them moved as one rigid body
// (holdWithinLimits): the robot, not only its set-points, stays within the URDF's limits.
#include <algorithm>
#include <cmath>

#include "handarm/sim/ode_conversions.hpp"
#include "handarm/sim/plant_world.hpp"
#include "handarm/sim/servo.hpp"

namespace handarm::sim {

using namespace detail;

namespace {

constexpr double kUnboundedMotorShare = 0.5;  // of the effort limit, see applyServos
// A mimic joint's servo closes its gap to the leader's value with this time constant (s): a stiff coupling,
// as a gear or tendon makes it, that ODE's motor keeps within the leader's effort limit.
constexpr double kFollowerTimeConstant = 0.005;

}  // namespace

// The unwrapped value of a joint's hinge or slider, relative to its reference, and its rate.
void Plant::World::readJoint(Servo& servo, double& rate) {
  if (servo.prismatic) {
    servo.relative = dJointGetSliderPosition(servo.joint);
    rate = dJointGetSliderPositionRate(servo.joint);
  } else {
    const double angle = dJointGetHingeAngle(servo.joint);
    servo.relative += std::remainder(angle - servo.relative, 2.0 * kPi);
    rate = dJointGetHingeAngleRate(servo.joint);
  }
}

void Plant::World::setMotor(const Servo& servo, double velocity, double bound, double cfm) {
  if (servo.prismatic) {
    dJointSetLMotorParam(servo.motor, dParamVel, velocity);
    dJointSetLMotorParam(servo.motor, dParamFMax, bound);
    dJointSetLMotorParam(servo.motor, dParamCFM, cfm);
  } else {
    dJointSetAMotorParam(servo.motor, dParamVel, velocity);
    dJointSetAMotorParam(servo.motor, dParamFMax, bound);
    dJointSetAMotorParam(servo.motor, dParamCFM, cfm);
  }
}

void Plant::World::readJoints() {
  for (int i = 0; i < model.nq(); ++i) {
    readJoint(servos[i], state.velocity[i]);
    state.q[i] = servos[i].reference + servos[i].relative;
  }
  double rate = 0.0;
  for (Servo& follower : followers) readJoint(follower, rate);
}

// Puts every joint past a position limit back on it and slows every joint past its velocity limit, or
// moving out of a limit, to within it (see the top of the file). Returns whether it moved anything.
bool Plant::World::holdWithinLimits() {
  bool changed = false;
  for (int i = 0; i < model.nq(); ++i) {
    const model::JointLimits& limits = model.limits(i);
    const double q = state.q[i], rate = state.velocity[i];
    const double past = q > limits.upper ? q - limits.upper : q < limits.lower ? q - limits.lower : 0.0;
    double allowed = std::clamp(rate, -limits.velocity, limits.velocity);
    if (past > 0) allowed = std::min(allowed, 0.0);
    if (past < 0) allowed = std::max(allowed, 0.0);
    if (past == 0 && allowed == rate) continue;
    moveSubtree(servos[i], -past, allowed - rate);
    servos[i].relative -= past;
    changed = true;
  }
  return changed;
}

// Turns (slides) the bodies a joint moves by `displacement` about (along) its axis and adds `rate_change`
// to their motion about (along) it: the joint's q and q̇ change by these, every other joint's stay.
void Plant::World::moveSubtree(const Servo& servo, double displacement, double rate_change) {
  dVector3 axis_ode, anchor_ode = {0, 0, 0};
  if (servo.prismatic) {
    dJointGetSliderAxis(servo.joint, axis_ode);
  } else {
    dJointGetHingeAxis(servo.joint, axis_ode);
    dJointGetHingeAnchor(servo.joint, anchor_ode);
  }
  const Eigen::Vector3d axis = vector(axis_ode), anchor = vector(anchor_ode);
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(servo.prismatic ? 0.0 : displacement, axis).toRotationMatrix();
  for (const int b : servo.moved) {
    const dBodyID body = bodies[b];
    Eigen::Vector3d position = vector(dBodyGetPosition(body));
    Eigen::Vector3d linear = vector(dBodyGetLinearVel(body)), angular = vector(dBodyGetAngularVel(body));
    if (servo.prismatic) {
      position += displacement * axis;
      linear += rate_change * axis;
    } else {
      position = anchor + turn * (position - anchor);
      dMatrix3 rotation;
      toOde(turn * fromOde(dBodyGetRotation(body)), rotation);
      dBodySetRotation(body, rotation);
      angular += rate_change * axis;
      linear += rate_change * axis.cross(position - anchor);
    }
    dBodySetPosition(body, position.x(), position.y(), position.z());
    dBodySetLinearVel(body, linear.x(), linear.y(), linear.z());
    dBodySetAngularVel(body, angular.x(), angular.y(), angular.z());
  }
}

void Plant::World::applyServos() {
  if (config.gravity_compensation) {
    model::forwardKinematics(model, data, state.q);
    gravityTorques(model, data, config.gravity, gravity_torque);
  }
  for (int i = 0; i < model.nq(); ++i) {
    const double velocity_limit = model.limits(i).velocity;
    // The motor is the servo's damper, λ = kd (v_ref - q̇') with CFM = 1 / kd (servo.hpp).
    const double reference_velocity =
        std::clamp(velocity_feedforward[i] + gains.kp[i] / gains.kd[i] * (state.setpoint[i] - state.q[i]),
                   -velocity_limit, velocity_limit);
    const double force_limit = std::max(0.0, model.limits(i).effort - std::abs(gravity_torque[i]));
    // A joint that has reached its velocity limit (driven by the links around it, or cruising) is
    // held to v_ref by a rigid motor: the servo brakes it with up to its effort limit.
    const bool at_velocity_limit = std::abs(state.velocity[i]) >= velocity_limit;
    const double cfm = at_velocity_limit ? 0.0 : 1.0 / gains.kd[i];
    // ODE factorises an unbounded motor row together with the joints, but adds a bounded one row by
    // row, which costs the 15-joint robot a third of its speed. So the bound is set only when the
    // servo comes near it (kd (v_ref - q̇) bounds the damper's torque unless a collision jolts the
    // joint within the substep).
    const double predicted = gains.kd[i] * (reference_velocity - state.velocity[i]);
    const bool far_from_bound = !at_velocity_limit && std::abs(predicted) < kUnboundedMotorShare * force_limit;
    const double motor_bound = far_from_bound ? dInfinity : force_limit;
    const Servo& servo = servos[i];
    setMotor(servo, reference_velocity, motor_bound, cfm);
    if (servo.prismatic) {
      dJointAddSliderForce(servo.joint, gravity_torque[i]);
    } else {
      dJointAddHingeTorque(servo.joint, gravity_torque[i]);
    }
  }
  // A mimic joint is held on multiplier · q_leader + offset by a rigid motor of its own, as a gear or tendon
  // holds it, bounded by the leader's effort limit.
  for (size_t k = 0; k < followers.size(); ++k) {
    const model::Frame& frame = model.frame(model.mimicFrames()[k]);
    const Servo& follower = followers[k];
    const double gap = model::jointValue(frame, state.q) - (follower.reference + follower.relative);
    const double velocity = frame.multiplier * state.velocity[frame.q_index] + gap / kFollowerTimeConstant;
    setMotor(follower, velocity, model.limits(frame.q_index).effort, 0.0);
  }
}

// ODE's step, and the wrench on every sensor part that is not welded, from its body's motion over it.
void Plant::World::stepWorld() {
  for (Sensor& sensor : sensors) {
    if (sensor.weld) continue;
    // The part moves as the last substep's constraints left it, about the lever where that substep began.
    sensor.angular_before = vector(dBodyGetAngularVel(sensor.body));
    sensor.linear_before = vector(dBodyGetLinearVel(sensor.body)) + sensor.angular_before.cross(sensor.lever);
    sensor.rotation_before = fromOde(dBodyGetRotation(sensor.body));
    sensor.lever = sensor.rotation_before * sensor.com;
    sensor.com_before = vector(dBodyGetPosition(sensor.body)) + sensor.lever;
  }
  dWorldStep(world, h);
  for (size_t s = 0; s < sensors.size(); ++s) {
    if (!sensors[s].weld) partWrench(s);
  }
}

const State& Plant::World::advance() {
  // steps_since_command steps have run since the last command: hold once that is longer than the timeout.
  const bool hold = watchdog_steps > 0 && steps_since_command > watchdog_steps;
  if (hold) velocity_feedforward.setZero();
  state.watchdog_hold = hold;
  for (SensorReading& reading : state.sensors) reading.contact = false;
  for (int k = 0; k < config.substeps; ++k) {
    applyServos();
    collide();
    stepWorld();
    readJoints();
    if (holdWithinLimits()) readJoints();
  }
  readOutputs();
  ++state.steps;
  state.time = static_cast<double>(state.steps) * config.dt;
  ++steps_since_command;
  return state;
}

}  // namespace handarm::sim
