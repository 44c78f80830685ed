// The gains α1, α2, α3 of Fig. 3 over time (memo §4.4, eqs. 20-22) and the fixed behaviours.
//
// Eq. 20, generalised from the memo's symmetric −q_T,i < q_i < q_T,i to any threshold range
// [q_T,low,i, q_T,high,i] inside the joint's limits [q_L,low,i, q_L,high,i]:
//   α1 = 1                          if q_T,low,i < q_i < q_T,high,i for every hand joint and ‖e‖ < ‖e‖_max
//   α1 = exp(−μ Δq − ν Δe)          otherwise
//   α2 = (1 − α1) β                 (eq. 21)
//   α3 = (1 − α1) γ                 (eq. 22)
// with Δq = max_i |q_i − q_T,i| / |q_i − q_L,i| over the joints whose threshold is broken (q_T,i, q_L,i on
// the broken side; +∞ once q_i reaches its limit, so α1 = 0 there) and Δe = ‖e‖ − ‖e‖_max.
//
// μ, ν: the memo calls them "two positive scalars which are set to 1 if the relative limit is broken".
// Our reading: each is a switch on its own condition — μ multiplies Δq only while a joint threshold is
// broken and ν multiplies Δe only while ‖e‖ ≥ ‖e‖_max, and 0 otherwise. Without the switch an unbroken
// error condition would give Δe < 0 and push α1 above 1, and an unbroken joint condition has no Δq. The
// value "1" is the default of the configurable weights `mu` and `nu`.
//
// Hysteresis (our addition, `latch`): read literally, eqs. 20-22 give α1 = 1 again as soon as the finger
// is back inside its thresholds — and with α1 = 1 the finger carries the task again, so it stays at the
// threshold instead of being restored to q_Fd as the memo's Fig. 8 shows (the simulation test shows it).
// With `latch` the first failure of eq. 20 hands the task to the arm for good: α1 = 0, α2 = β, α3 = γ,
// until reset() or, with `release`, until every hand joint is back within `release_band` of q_Fd
// and eq. 20 holds, which returns the task to the hand (a cycle: the hand takes the small motions, the
// arm the large ones). Latched, α1 is only ever 0 or 1: eq. 20's exponential acts only without the latch.
//
// The joints' dynamic capabilities (ours, after the memo's §7: "more general rules, based also on the effective
// dynamic capabilities of the individual joints"): eq. 20's conjunction gets two more conditions, on what the
// step demands of the hand rather than where it is,
//   |q̇_i| < ρ_v q̇_max,i   and   |q̈_i| < ρ_a q̈_max,i   for every hand joint,
// q̇_i the step's hand velocity at the gains of eq. 20 (before the velocity limit scales it), q̈_i its change
// since the previous step's over T, q̇_max the URDF's velocity limit, q̈_max `acceleration_limit` (default:
// the effort limit over the inertia the joint moves, model/joint_inertia.hpp, at the first step's posture),
// ρ_v = `velocity_fraction`, ρ_a = `acceleration_fraction` (0: the condition is off, the memo's static rule).
// A step that breaks one hands the task over at once (checkDemand()), before the servos would clamp the
// finger and the error grow: the arm, which has the speed, carries it. Latched only: without the latch the
// hand would take the task back at the next step, its demand being what the arm now carries.
//
// Restoring after contact (`restore_after_contact`, our reading of §5's force task: "the arm begins to move
// until contact with the surface is detected. Finally, during the force application phase, joints 3 and 4 are
// restored"): α3 is held at 0 until the measured force first exceeds this many newtons (measureForce()).
#pragma once

#include <limits>

#include <Eigen/Core>

#include "handarm/ik/hand_arm.hpp"

namespace handarm::ik {

enum class Behaviour {
  kFree,              // α1 = α2 = α3 = 0: the plain Jacobian transpose (Fig. 1)
  kHandOnly,          // α1 = 1: only the hand moves (§4.1)
  kArmOnly,           // α2 = 1: only the arm moves (§4.2, "an object has been grasped")
  kHandFirstThenArm,  // eqs. 20-22 (with the optional latch)
};
const char* behaviourName(Behaviour behaviour);

struct GainScheduleOptions {
  Behaviour behaviour = Behaviour::kHandFirstThenArm;
  // q_T per hand joint (partition order). Empty: the middle `threshold_fraction` of each joint's range.
  Eigen::VectorXd threshold_lower, threshold_upper;
  double threshold_fraction = 0.9;                             // docs/models.md §4: thresholds at 0.9 of the range
  double max_error = std::numeric_limits<double>::infinity();  // ‖e‖_max of eq. 20
  double mu = 1.0, nu = 1.0;                                   // weights of Δq and Δe (see above)
  double beta = 1.0, gamma = 1.0;                              // eqs. 21, 22
  bool latch = true;
  bool release = false;
  double release_band = 0.02;          // rad (m for prismatic joints), max |q_F,i − q_Fd,i| for the release
  double restore_after_contact = 0.0;  // N: α3 = 0 until |F| first exceeds it (0: restore from the switch)
  double velocity_fraction = 0.0;      // ρ_v of the dynamic rule (see above), in [0, 1); 0: off
  double acceleration_fraction = 0.0;  // ρ_a, in [0, 1); 0: off
  Eigen::VectorXd acceleration_limit;  // q̈_max per hand joint, rad/s² (m/s²); empty: effort / inertia
};

// Which part of the system carries the task.
enum class Phase { kHand, kArm };
const char* phaseName(Phase phase);

// Why the schedule last changed phase.
struct ScheduleSwitch {
  enum class Reason {
    kJointThreshold,
    kTrackingError,
    kVelocityDemand,
    kAccelerationDemand,
    kReleased,
    kThresholdsRestored
  };
  double time = 0.0;
  Phase to = Phase::kHand;
  Reason reason = Reason::kJointThreshold;
  int joint = -1;  // for kJointThreshold and the demands: the model joint index that broke its condition first
};
const char* switchReasonName(ScheduleSwitch::Reason reason);

class GainSchedule {
 public:
  GainSchedule(const model::Model& model, const JointPartition& partition, GainScheduleOptions options = {});

  // The gains for the configuration q (all joints), the tracking error norm ‖e‖ and the hand's
  // reference q_Fd (hand order, for the release condition). Returns true when the phase changed (see
  // lastSwitch()).
  bool update(double time, const Eigen::Ref<const Eigen::VectorXd>& q, double error_norm,
              const Eigen::Ref<const Eigen::VectorXd>& hand_reference);

  // The dynamic rule: whether it is on, and the step's demanded hand velocities (hand order) at the gains of
  // update(). Hands the task to the arm if one breaks a condition, and returns true then (the caller combines q̇
  // again with the new gains). `period`: T, for the acceleration.
  bool watchesDemand() const { return options_.velocity_fraction > 0 || options_.acceleration_fraction > 0; }
  bool checkDemand(double time, const Eigen::Ref<const Eigen::VectorXd>& hand_velocity, double period);
  // q̈_max per hand joint where the options give none (the controller's, from the model at the first posture).
  bool needsAccelerationLimits() const { return acceleration_limit_.size() == 0 && options_.acceleration_fraction > 0; }
  void setAccelerationLimits(const Eigen::Ref<const Eigen::VectorXd>& limits);
  const Eigen::VectorXd& accelerationLimits() const { return acceleration_limit_; }

  const HandArmGains& gains() const { return gains_; }
  Phase phase() const { return phase_; }
  const ScheduleSwitch& lastSwitch() const { return last_switch_; }
  double deltaQ() const { return delta_q_; }  // Δq of the last update (0 when no threshold is broken)
  double deltaE() const { return delta_e_; }  // Δe of the last update
  const Eigen::VectorXd& thresholdLower() const { return threshold_lower_; }
  const Eigen::VectorXd& thresholdUpper() const { return threshold_upper_; }
  const GainScheduleOptions& options() const { return options_; }
  // The measured contact force's norm |F| (N) of this period, before update(): contact is detected (for
  // good, until reset()) once it exceeds options().restore_after_contact.
  void measureForce(double force_norm);
  bool contactDetected() const { return contact_detected_; }
  // Back to the hand phase with α from the behaviour (the start of a task).
  void reset();

 private:
  // Evaluates eq. 20's conditions and the exponent's terms; returns α1 of eq. 20.
  double equation20(const Eigen::Ref<const Eigen::VectorXd>& q, double error_norm, int& broken_joint,
                    bool& error_broken);
  void setFromAlpha1(double alpha1);
  void switchTo(Phase phase, double time, ScheduleSwitch::Reason reason, int joint);

  GainScheduleOptions options_;
  int nq_;
  std::vector<int> hand_;
  Eigen::VectorXd limit_lower_, limit_upper_, threshold_lower_, threshold_upper_;
  Eigen::VectorXd velocity_limit_, acceleration_limit_, last_demand_;  // hand order
  HandArmGains gains_;
  Phase phase_ = Phase::kHand;
  ScheduleSwitch last_switch_;
  double delta_q_ = 0.0, delta_e_ = 0.0;
  bool contact_detected_ = false;
};

}  // namespace handarm::ik
