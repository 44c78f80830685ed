// The supervisor's side on a bus: the run's description (node::describeRun) at the first state of the
// run, when every process is up on whichever host; each new state brings the set-points ahead of the
// IK; the IK's status of the last tick completes the run, announced on RUN_CONTROL (STOP). The statuses are
// heard only from the state that brings the last set-points on: the IK cannot answer the last tick before
// they came, and the supervisor does not wake for every tick's status (udpm:// opens the port then).
#pragma once

#include "handarm/node/supervisor_node.hpp"
#include "handarm/run_description_t.hpp"
#include "handarm/transport/bus.hpp"

namespace handarm::runtime {

class SupervisorRole {
 public:
  SupervisorRole(transport::Bus& bus, node::SupervisorNode& node, handarm::run_description_t description);
  bool complete() const { return node_.complete(); }

 private:
  transport::Bus& bus_;
  node::SupervisorNode& node_;
  handarm::run_description_t description_;
  bool described_ = false;
  transport::Subscription states_, statuses_;
  bool statuses_active_ = false;
  void hearStatuses();
};

}  // namespace handarm::runtime
