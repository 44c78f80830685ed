#include "handarm/runtime/supervisor_role.hpp"

#include <chrono>

#include "handarm/io/wall_clock.hpp"

namespace handarm::runtime {

SupervisorRole::SupervisorRole(transport::Bus& bus, node::SupervisorNode& node, handarm::run_description_t description)
    : bus_(bus),
      node_(node),
      description_(std::move(description)),
      states_(bus.subscribe<handarm::joint_state_t>(
          [this](const handarm::joint_state_t& state) {
            if (!described_ && state.run_id == description_.run_id) {
              description_.utime = io::wallMicroseconds();
              description_.tick = state.tick;
              bus_.publish(description_);
              described_ = true;
            }
            const std::vector<handarm::setpoint_t>& setpoints = node_.onState(state);
            for (const handarm::setpoint_t& setpoint : setpoints) {
              if (setpoint.tick > node_.lastTick()) hearStatuses();  // before the IK can answer the last tick
              bus_.publish(setpoint);
            }
          },
          transport::kUnboundedQueue)) {}

void SupervisorRole::hearStatuses() {
  if (statuses_active_) return;
  statuses_ = bus_.subscribe<handarm::ik_status_t>(
      [this](const handarm::ik_status_t& status) {
        const bool was_complete = node_.complete();
        if (node_.onIkStatus(status) && !was_complete) bus_.publish(node_.stopMessage(io::wallMicroseconds()));
      },
      transport::kUnboundedQueue);
  statuses_active_ = true;
}

}  // namespace handarm::runtime
