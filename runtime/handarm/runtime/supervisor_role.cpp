#include "handarm/runtime/supervisor_role.hpp"

#include <chrono>

namespace handarm::runtime {

SupervisorRole::SupervisorRole(transport::Bus& bus, node::SupervisorNode& node)
    : bus_(bus),
      node_(node),
      states_(bus.subscribe<handarm::joint_state_t>(
          [this](const handarm::joint_state_t& state) {
            for (const handarm::setpoint_t& setpoint : node_.onState(state)) bus_.publish(setpoint);
          },
          transport::kUnboundedQueue)),
      statuses_(bus.subscribe<handarm::ik_status_t>(
          [this](const handarm::ik_status_t& status) {
            const bool was_complete = node_.complete();
            if (node_.onIkStatus(status) && !was_complete) {
              const auto now = std::chrono::system_clock::now().time_since_epoch();
              bus_.publish(node_.stopMessage(std::chrono::duration_cast<std::chrono::microseconds>(now).count()));
            }
          },
          transport::kUnboundedQueue)) {}

}  // namespace handarm::runtime
