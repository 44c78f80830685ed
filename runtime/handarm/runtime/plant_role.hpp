// The plant's side of the loop on a bus. Lockstep: tick k's force and state go out, the bus is handled
// until tick k's command has come (a reply not in after the reply timeout is asked for again by
// re-sending the state: the IK answers a repeat from its cache), then the plant steps. The last tick's
// state goes out without waiting for an answer.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>

#include "handarm/node/plant_node.hpp"
#include "handarm/transport/bus.hpp"

namespace handarm::runtime {

class PlantRole {
 public:
  PlantRole(transport::Bus& bus, node::PlantNode& node, std::chrono::milliseconds reply_timeout, int attempts);

  // Runs every remaining tick, in lockstep or (as the scenario says) in real time. `keep_going` is called between ticks
  // and while waiting (the process's heartbeat and stop check); false ends the run early and run() returns false.
  // Throws TransportError when a command did not come after every attempt.
  bool run(const std::function<bool()>& keep_going);

  // Real time: tick k's state goes out at start + k T on the wall clock and the plant steps at
  // start + (k+1) T with the newest command that came in between (PlantNode::advanceOnTime), never
  // waiting for one. Same `keep_going` and return value as run().
  bool runRealTime(const std::function<bool()>& keep_going);

  int64_t resentStates() const { return resent_states_; }

 private:
  void publishTick();
  bool awaitCommand(const std::function<bool()>& keep_going);

  transport::Bus& bus_;
  node::PlantNode& node_;
  transport::Subscription commands_;
  std::chrono::milliseconds reply_timeout_;
  int attempts_;
  int64_t resent_states_ = 0;
};

}  // namespace handarm::runtime
