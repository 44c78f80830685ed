#include "handarm/ik/gain_schedule.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace handarm::ik {
namespace {

[[noreturn]] void fail(const std::string& message) { throw std::invalid_argument("gain schedule: " + message); }

void require(bool condition, const std::string& message) {
  if (!condition) fail(message);
}

std::string describe(const char* name, double value) {
  std::ostringstream text;
  text << name << " = " << value;
  return text.str();
}

// |q − q_T| / |q − q_L| of eq. 20 for a broken threshold; +∞ at or beyond the limit.
double breach(double q, double threshold, double limit) {
  const double to_limit = std::abs(q - limit);
  const bool beyond_limit = threshold < limit ? q >= limit : q <= limit;
  if (beyond_limit || to_limit == 0.0) return std::numeric_limits<double>::infinity();
  return std::abs(q - threshold) / to_limit;
}

}  // namespace

const char* behaviourName(Behaviour behaviour) {
  switch (behaviour) {
    case Behaviour::kFree: return "free";
    case Behaviour::kHandOnly: return "hand_only";
    case Behaviour::kArmOnly: return "arm_only";
    case Behaviour::kHandFirstThenArm: return "hand_first_then_arm";
  }
  return "unknown";
}

const char* phaseName(Phase phase) { return phase == Phase::kHand ? "hand" : "arm"; }

const char* switchReasonName(ScheduleSwitch::Reason reason) {
  switch (reason) {
    case ScheduleSwitch::Reason::kJointThreshold: return "joint_threshold";
    case ScheduleSwitch::Reason::kTrackingError: return "tracking_error";
    case ScheduleSwitch::Reason::kVelocityDemand: return "velocity_demand";
    case ScheduleSwitch::Reason::kAccelerationDemand: return "acceleration_demand";
    case ScheduleSwitch::Reason::kReleased: return "released";
    case ScheduleSwitch::Reason::kThresholdsRestored: return "thresholds_restored";
  }
  return "unknown";
}

GainSchedule::GainSchedule(const model::Model& model, const JointPartition& partition, GainScheduleOptions options)
    : options_(std::move(options)), nq_(model.nq()), hand_(partition.hand()) {
  require(partition.nq() == model.nq(),
          "the partition has " + std::to_string(partition.nq()) + " joints, the model " + std::to_string(model.nq()));
  const auto n = static_cast<Eigen::Index>(hand_.size());
  limit_lower_.resize(n);
  limit_upper_.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    limit_lower_[i] = model.limits(hand_[i]).lower;
    limit_upper_[i] = model.limits(hand_[i]).upper;
  }
  require(options_.threshold_fraction > 0 && options_.threshold_fraction <= 1,
          describe("threshold_fraction", options_.threshold_fraction) + " must be in (0, 1]");
  for (const auto& [name, value] : {std::pair{"mu", options_.mu}, std::pair{"nu", options_.nu},
                                    std::pair{"beta", options_.beta}, std::pair{"gamma", options_.gamma}}) {
    require(value >= 0 && std::isfinite(value), describe(name, value) + " must be finite and >= 0");
  }
  require(options_.beta <= 1 && options_.gamma <= 1, "beta and gamma must be <= 1 (0 <= alpha_i <= 1)");
  require(options_.max_error > 0, describe("max_error", options_.max_error) + " must be positive");
  require(options_.release_band >= 0, describe("release_band", options_.release_band) + " must be >= 0");
  require(options_.restore_after_contact >= 0 && std::isfinite(options_.restore_after_contact),
          describe("restore_after_contact", options_.restore_after_contact) + " must be finite and >= 0");

  for (const auto& [name, value] : {std::pair{"velocity_fraction", options_.velocity_fraction},
                                    std::pair{"acceleration_fraction", options_.acceleration_fraction}}) {
    require(value >= 0 && value < 1, describe(name, value) + " must be in [0, 1)");
  }
  require(!watchesDemand() || options_.latch, "velocity_fraction and acceleration_fraction need latch: true");
  velocity_limit_.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    velocity_limit_[i] = model.limits(hand_[i]).velocity;
    require(options_.velocity_fraction == 0 || std::isfinite(velocity_limit_[i]),
            "joint '" + model.jointName(hand_[i]) + "' has no velocity limit in its URDF: velocity_fraction needs one");
  }
  for (Eigen::Index i = 0; i < n && options_.acceleration_fraction > 0 && options_.acceleration_limit.size() == 0;
       ++i) {
    require(std::isfinite(model.limits(hand_[i]).effort),
            "joint '" + model.jointName(hand_[i]) +
                "' has no effort limit in its URDF: acceleration_fraction needs one, or acceleration_limit");
  }
  if (options_.acceleration_limit.size() != 0) {
    require(options_.acceleration_limit.size() == n,
            "acceleration_limit needs one value per hand joint (" + std::to_string(n) + ")");
    setAccelerationLimits(options_.acceleration_limit);
  }
  last_demand_ = Eigen::VectorXd::Zero(n);

  const bool defaults = options_.threshold_lower.size() == 0 && options_.threshold_upper.size() == 0;
  if (defaults) {
    threshold_lower_.resize(n);
    threshold_upper_.resize(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const std::string joint = model.jointName(hand_[i]);
      require(std::isfinite(limit_lower_[i]) && std::isfinite(limit_upper_[i]),
              "joint '" + joint + "' has no finite limits: give threshold_lower/threshold_upper");
      const double middle = (limit_lower_[i] + limit_upper_[i]) / 2;
      const double half = options_.threshold_fraction * (limit_upper_[i] - limit_lower_[i]) / 2;
      threshold_lower_[i] = middle - half;
      threshold_upper_[i] = middle + half;
    }
  } else {
    require(options_.threshold_lower.size() == n && options_.threshold_upper.size() == n,
            "threshold_lower and threshold_upper need one value per hand joint (" + std::to_string(n) + ")");
    threshold_lower_ = options_.threshold_lower;
    threshold_upper_ = options_.threshold_upper;
    for (Eigen::Index i = 0; i < n; ++i) {
      const std::string joint = model.jointName(hand_[i]);
      require(threshold_lower_[i] < threshold_upper_[i] && threshold_lower_[i] >= limit_lower_[i] &&
                  threshold_upper_[i] <= limit_upper_[i],
              "joint '" + joint + "': thresholds [" + std::to_string(threshold_lower_[i]) + ", " +
                  std::to_string(threshold_upper_[i]) + "] must be an increasing range inside the limits [" +
                  std::to_string(limit_lower_[i]) + ", " + std::to_string(limit_upper_[i]) + "]");
    }
  }
  reset();
}

void GainSchedule::setAccelerationLimits(const Eigen::Ref<const Eigen::VectorXd>& limits) {
  require(limits.size() == static_cast<Eigen::Index>(hand_.size()) && (limits.array() > 0).all() && limits.allFinite(),
          "acceleration limits must be one positive finite value per hand joint");
  acceleration_limit_ = limits;
}

void GainSchedule::reset() {
  phase_ = Phase::kHand;
  last_demand_.setZero();  // a task starts at rest
  last_switch_ = ScheduleSwitch{};
  delta_q_ = delta_e_ = 0.0;
  contact_detected_ = false;
  gains_ = HandArmGains{};
  switch (options_.behaviour) {
    case Behaviour::kFree: break;
    case Behaviour::kHandOnly: gains_.alpha1 = 1.0; break;
    case Behaviour::kArmOnly: gains_.alpha2 = 1.0; break;
    case Behaviour::kHandFirstThenArm: gains_.alpha1 = 1.0; break;  // §4.4: α1 = 1, α2 = α3 = 0 at the start
  }
}

double GainSchedule::equation20(const Eigen::Ref<const Eigen::VectorXd>& q, double error_norm, int& broken_joint,
                                bool& error_broken) {
  broken_joint = -1;
  delta_q_ = 0.0;
  for (size_t k = 0; k < hand_.size(); ++k) {
    const auto i = static_cast<Eigen::Index>(k);
    const double value = q[hand_[k]];
    double ratio = -1.0;  // not broken
    if (value <= threshold_lower_[i]) ratio = breach(value, threshold_lower_[i], limit_lower_[i]);
    if (value >= threshold_upper_[i]) ratio = breach(value, threshold_upper_[i], limit_upper_[i]);
    if (ratio < 0) continue;
    if (broken_joint == -1 || ratio > delta_q_) {
      delta_q_ = ratio;
      broken_joint = hand_[k];
    }
  }
  delta_e_ = error_norm - options_.max_error;
  error_broken = !(error_norm < options_.max_error);
  if (broken_joint == -1 && !error_broken) return 1.0;
  // μ, ν act only while their own limit is broken (an unbroken Δe is negative, or −∞ without a maximum).
  double exponent = 0.0;
  if (broken_joint != -1 && options_.mu > 0) exponent -= options_.mu * delta_q_;  // (0 · ∞ at a limit)
  if (error_broken) exponent -= options_.nu * delta_e_;
  return std::exp(exponent);
}

void GainSchedule::measureForce(double force_norm) {
  if (options_.restore_after_contact > 0 && force_norm > options_.restore_after_contact) contact_detected_ = true;
}

void GainSchedule::setFromAlpha1(double alpha1) {
  const bool restoring = options_.restore_after_contact == 0 || contact_detected_;
  gains_.alpha1 = alpha1;
  gains_.alpha2 = (1.0 - alpha1) * options_.beta;                     // eq. 21
  gains_.alpha3 = restoring ? (1.0 - alpha1) * options_.gamma : 0.0;  // eq. 22
}

void GainSchedule::switchTo(Phase phase, double time, ScheduleSwitch::Reason reason, int joint) {
  phase_ = phase;
  last_switch_ = ScheduleSwitch{time, phase, reason, joint};
}

bool GainSchedule::update(double time, const Eigen::Ref<const Eigen::VectorXd>& q, double error_norm,
                          const Eigen::Ref<const Eigen::VectorXd>& hand_reference) {
  if (options_.behaviour != Behaviour::kHandFirstThenArm) return false;
  // Checked without building a message unless it fails: this runs in every control step.
  if (hand_reference.size() != static_cast<Eigen::Index>(hand_.size())) {
    fail("hand_reference has " + std::to_string(hand_reference.size()) + " values, expected " +
         std::to_string(hand_.size()));
  }
  if (!(std::isfinite(error_norm) && error_norm >= 0)) {
    fail(describe("the tracking error norm", error_norm) + " must be finite and >= 0");
  }
  if (q.size() != nq_) fail("q has " + std::to_string(q.size()) + " values, expected " + std::to_string(nq_));
  if (!q.allFinite()) fail("q is not finite");
  int broken_joint = -1;
  bool error_broken = false;
  const double alpha1 = equation20(q, error_norm, broken_joint, error_broken);
  const bool holds = broken_joint == -1 && !error_broken;
  const Phase before = phase_;
  const ScheduleSwitch::Reason failure =
      broken_joint != -1 ? ScheduleSwitch::Reason::kJointThreshold : ScheduleSwitch::Reason::kTrackingError;

  if (!options_.latch) {  // eqs. 20-22 as written
    setFromAlpha1(alpha1);
    if (holds && phase_ == Phase::kArm) switchTo(Phase::kHand, time, ScheduleSwitch::Reason::kThresholdsRestored, -1);
    if (!holds && phase_ == Phase::kHand) switchTo(Phase::kArm, time, failure, broken_joint);
    return phase_ != before;
  }
  if (phase_ == Phase::kHand && !holds) {
    switchTo(Phase::kArm, time, failure, broken_joint);
  } else if (phase_ == Phase::kArm && options_.release && holds) {
    double deviation = 0.0;
    for (size_t k = 0; k < hand_.size(); ++k) {
      deviation = std::max(deviation, std::abs(q[hand_[k]] - hand_reference[static_cast<Eigen::Index>(k)]));
    }
    if (deviation <= options_.release_band) switchTo(Phase::kHand, time, ScheduleSwitch::Reason::kReleased, -1);
  }
  // Latched: the arm carries the task while the hand is restored, or the hand carries it alone.
  setFromAlpha1(phase_ == Phase::kArm ? 0.0 : 1.0);
  return phase_ != before;
}

bool GainSchedule::checkDemand(double time, const Eigen::Ref<const Eigen::VectorXd>& hand_velocity, double period) {
  if (hand_velocity.size() != last_demand_.size()) {
    fail("hand_velocity has " + std::to_string(hand_velocity.size()) + " values, expected " +
         std::to_string(last_demand_.size()));
  }
  if (acceleration_limit_.size() == 0 && options_.acceleration_fraction > 0) {
    fail("acceleration_fraction without acceleration limits (setAccelerationLimits)");
  }
  int joint = -1;
  ScheduleSwitch::Reason reason = ScheduleSwitch::Reason::kVelocityDemand;
  if (options_.behaviour == Behaviour::kHandFirstThenArm && phase_ == Phase::kHand) {
    for (Eigen::Index i = 0; i < hand_velocity.size() && joint == -1; ++i) {
      const double speed = std::abs(hand_velocity[i]);
      const double acceleration = std::abs(hand_velocity[i] - last_demand_[i]) / period;
      if (options_.velocity_fraction > 0 && !(speed < options_.velocity_fraction * velocity_limit_[i])) {
        joint = hand_[static_cast<size_t>(i)];
      } else if (options_.acceleration_fraction > 0 &&
                 !(acceleration < options_.acceleration_fraction * acceleration_limit_[i])) {
        joint = hand_[static_cast<size_t>(i)];
        reason = ScheduleSwitch::Reason::kAccelerationDemand;
      }
    }
  }
  last_demand_ = hand_velocity;
  if (joint == -1) return false;
  switchTo(Phase::kArm, time, reason, joint);
  setFromAlpha1(0.0);
  return true;
}

}  // namespace handarm::ik
