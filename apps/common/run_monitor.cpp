#include "common/run_monitor.hpp"

namespace handarm::apps {

RunMonitor::RunMonitor(transport::Bus& bus, node::RunSummary& summary)
    : statuses_(bus.subscribe<handarm::ik_status_t>(
          [&summary](const handarm::ik_status_t& status) { summary.onIkStatus(status); }, transport::kUnboundedQueue)),
      gains_(bus.subscribe<handarm::gains_t>([&summary](const handarm::gains_t& gains) { summary.onGains(gains); },
                                             transport::kUnboundedQueue)),
      setpoints_(bus.subscribe<handarm::setpoint_t>(
          [&summary](const handarm::setpoint_t& setpoint) { summary.onSetpoint(setpoint); },
          transport::kUnboundedQueue)),
      forces_(bus.subscribe<handarm::force_t>([&summary](const handarm::force_t& force) { summary.onForce(force); },
                                              transport::kUnboundedQueue)) {}

}  // namespace handarm::apps
