// The IK's side on a bus: state, force and set-points in; whenever the next tick has everything, its
// command (first: the plant waits for it), status and gains go out. A repeated state (the plant did not
// get our command) gets the same command again.
#pragma once

#include "handarm/node/ik_node.hpp"
#include "handarm/transport/bus.hpp"

namespace handarm::runtime {

class IkRole {
 public:
  IkRole(transport::Bus& bus, node::IkNode& node);

  int64_t resentCommands() const { return resent_commands_; }

 private:
  void answerIfReady();

  transport::Bus& bus_;
  node::IkNode& node_;
  int64_t resent_commands_ = 0;
  transport::Subscription states_, forces_, setpoints_;
};

}  // namespace handarm::runtime
