// handarm-ik: the scenario's IK (the memo's hand-arm scheme or a solver) answering every state of the
// run with a joint command, its status and gains. Exit 0 when the supervisor announces the end of the
// run (RUN_CONTROL STOP), 2 on bad input.
#include <iostream>

#include "handarm/runtime/ik_role.hpp"
#include "handarm/runtime/node_process.hpp"

namespace handarm::apps {
namespace {

int runIk(runtime::NodeProcess& process) {
  node::IkNode node(node::ikPart(process.scenario), process.run_id);
  runtime::IkRole role(process.bus, node);
  bool stopped = false;
  transport::Subscription control = process.bus.subscribe<handarm::run_control_t>(
      [&](const handarm::run_control_t& message) {
        stopped = stopped || (message.run_id == process.run_id && message.command == handarm::run_control_t::STOP);
      },
      transport::kUnboundedQueue);
  while (!stopped && process.handleAndService()) process.tick = node.nextTick() - 1;
  std::cerr << "handarm-ik: answered " << node.nextTick() << " ticks; inputs " << node::describe(node.rejected())
            << ", " << role.resentCommands() << " commands re-sent\n";
  return kExitCompleted;
}

}  // namespace
}  // namespace handarm::apps

int main(int argc, char** argv) {
  return handarm::runtime::runNodeProcess(argc, argv, "ik", "the IK of a scenario, one command per state over LCM",
                                          handarm::apps::runIk);
}
