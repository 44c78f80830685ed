#include "handarm/runtime/run_monitor.hpp"

namespace handarm::runtime {
namespace {

// When the message being handled came: an observer reads in batches (transport::Listen).
double arrivalSeconds(const transport::Bus& bus) { return 1e-6 * static_cast<double>(bus.receiveUtime()); }

}  // namespace

RunMonitor::RunMonitor(transport::Bus& bus, node::RunSummary& summary)
    : statuses_(bus.subscribe<handarm::ik_status_t>(
          [&summary](const handarm::ik_status_t& status) { summary.onIkStatus(status); }, transport::kUnboundedQueue)),
      gains_(bus.subscribe<handarm::gains_t>([&summary](const handarm::gains_t& gains) { summary.onGains(gains); },
                                             transport::kUnboundedQueue)),
      setpoints_(bus.subscribe<handarm::setpoint_t>(
          [&summary](const handarm::setpoint_t& setpoint) { summary.onSetpoint(setpoint); },
          transport::kUnboundedQueue)),
      forces_(bus.subscribe<handarm::force_t>([&summary](const handarm::force_t& force) { summary.onForce(force); },
                                              transport::kUnboundedQueue)),
      states_(bus.subscribe<handarm::joint_state_t>(
          [&](const handarm::joint_state_t& state) { summary.onStateReceived(state, arrivalSeconds(bus)); },
          transport::kUnboundedQueue)),
      commands_(bus.subscribe<handarm::joint_command_t>(
          [&](const handarm::joint_command_t& command) { summary.onCommandReceived(command, arrivalSeconds(bus)); },
          transport::kUnboundedQueue)) {}

}  // namespace handarm::runtime
