#include "handarm/runtime/ik_role.hpp"

namespace handarm::runtime {

IkRole::IkRole(transport::Bus& bus, node::IkNode& node)
    : bus_(bus),
      node_(node),
      states_(bus.subscribe<handarm::joint_state_t>(
          [this](const handarm::joint_state_t& state) {
            if (node_.onState(state) == node::IkNode::StateResult::kRepeat) {
              ++resent_commands_;
              bus_.publish(node_.command());
            }
            answerIfReady();
          },
          transport::kUnboundedQueue)),
      forces_(bus.subscribe<handarm::force_t>(
          [this](const handarm::force_t& force) {
            node_.onForce(force);
            answerIfReady();
          },
          transport::kUnboundedQueue)),
      setpoints_(bus.subscribe<handarm::setpoint_t>(
          [this](const handarm::setpoint_t& setpoint) {
            node_.onSetpoint(setpoint);
            answerIfReady();
          },
          transport::kUnboundedQueue)) {}

void IkRole::answerIfReady() {
  if (!node_.ready()) return;
  node_.answer();
  bus_.publish(node_.command());
  bus_.publish(node_.status());
  bus_.publish(node_.gains());
}

}  // namespace handarm::runtime
