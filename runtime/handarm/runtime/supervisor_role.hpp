// The supervisor's side on a bus: each new state brings the set-points ahead of the IK; the IK's
// status of the last tick completes the run, announced on RUN_CONTROL (STOP).
#pragma once

#include "handarm/node/supervisor_node.hpp"
#include "handarm/transport/bus.hpp"

namespace handarm::runtime {

class SupervisorRole {
 public:
  SupervisorRole(transport::Bus& bus, node::SupervisorNode& node);
  bool complete() const { return node_.complete(); }

 private:
  transport::Bus& bus_;
  node::SupervisorNode& node_;
  transport::Subscription states_, statuses_;
};

}  // namespace handarm::runtime
