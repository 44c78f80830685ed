// handarm-plant: the ODE plant of a scenario in lockstep. Waits until the run's IK and supervisor
// have sent a heartbeat (or the launcher says START), then publishes tick k's force and state and
// steps on tick k's command, to the last tick. Exit 0 at the end of the run, 2 on bad input, 1 when the IK stops
// answering or, in real time, when more than run.max_missed_share of the steps went without an on-time command.
#include <cmath>
#include <iostream>
#include <set>

#include "handarm/runtime/node_process.hpp"
#include "handarm/runtime/plant_role.hpp"

namespace handarm::apps {
namespace {

int runPlant(runtime::NodeProcess& process) {
  node::PlantNode node(node::plantPart(process.scenario), process.run_id);
  // Re-requests go on for longer than the heartbeat timeout: by then the launcher has seen a stalled
  // process and names it.
  const int attempts =
      1 + static_cast<int>(std::ceil(process.scenario.run.heartbeat_timeout / process.scenario.run.reply_timeout));
  runtime::PlantRole role(process.bus, node, process.scenario.run.replyTimeout(), attempts);

  // The first tick waits for the run's IK and supervisor: their heartbeats (when they run on other
  // hosts), or the launcher's START, sent once every process it started is ready.
  std::set<std::string> peers;
  bool started = false;
  transport::Subscription heartbeats = process.bus.subscribe<handarm::process_status_t>(
      [&](const handarm::process_status_t& status) {
        if (status.run_id == process.run_id) peers.insert(status.name);
      },
      transport::kUnboundedQueue);
  transport::Subscription control = process.bus.subscribe<handarm::run_control_t>(
      [&](const handarm::run_control_t& message) {
        started = started || (message.run_id == process.run_id && message.command == handarm::run_control_t::START);
      },
      transport::kUnboundedQueue);
  while (!started && !(peers.count("ik") && peers.count("supervisor"))) {
    if (!process.handleAndService()) return kExitCompleted;
  }
  const bool completed = role.run([&] {
    process.tick = node.tick();
    return process.service();
  });
  std::cerr << "handarm-plant: " << (completed ? "completed" : "stopped at") << " tick " << node.tick() << "; commands "
            << node::describe(node.rejected()) << ", " << role.resentStates() << " states re-sent";
  if (!node.realTime()) {
    std::cerr << '\n';
    return kExitCompleted;
  }
  const node::MissedSteps missed = node::judgeMissedSteps(node.realTimeCounts(), process.scenario.run.max_missed_share);
  std::cerr << '\n'
            << "handarm-plant: real time: " << missed.text << ": " << node::describe(node.realTimeCounts()) << '\n';
  return completed && missed.failed ? kExitFailed : kExitCompleted;
}

}  // namespace
}  // namespace handarm::apps

int main(int argc, char** argv) {
  return handarm::runtime::runNodeProcess(argc, argv, "plant", "the ODE plant of a scenario, in lockstep over LCM",
                                          handarm::apps::runPlant);
}
