#include "handarm/ik/force_loop.hpp"

#include <sstream>
#include <stdexcept>

namespace handarm::ik {

ForceLoop::ForceLoop(ForceLoopOptions options) : options_(std::move(options)) {
  for (int i = 0; i < 3; ++i) {
    if (!(options_.compliance[i] >= 0) || !std::isfinite(options_.compliance[i])) {
      std::ostringstream message;
      message << "force loop: compliance[" << i << "] = " << options_.compliance[i] << " must be finite and >= 0";
      throw std::invalid_argument(message.str());
    }
  }
  if (!(options_.period > 0) || !std::isfinite(options_.period)) {
    std::ostringstream message;
    message << "force loop: period = " << options_.period << " must be positive";
    throw std::invalid_argument(message.str());
  }
}

void ForceLoop::update(const Eigen::Vector3d& desired_force, const Eigen::Vector3d& measured_force) {
  if (!desired_force.allFinite() || !measured_force.allFinite()) {
    throw std::invalid_argument(std::string("force loop: the ") + (desired_force.allFinite() ? "measured" : "desired") +
                                " force is not finite");
  }
  force_error_ = desired_force - measured_force;                                       // e_F of §4.5
  const Eigen::Vector3d correction = -options_.compliance.cwiseProduct(force_error_);  // minus: reaction convention
  if (options_.law == ForceLoopOptions::Law::kIntegral) {
    offset_ += options_.period * correction;
  } else {
    offset_ = correction;
  }
}

void ForceLoop::reset() {
  offset_.setZero();
  force_error_.setZero();
}

}  // namespace handarm::ik
