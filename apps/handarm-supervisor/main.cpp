// handarm-supervisor: the scenario over time - the set-points x_d(t), ẋ_d(t), F_d(t) one tick ahead of
// the IK - and the end of the run (RUN_CONTROL STOP once the IK answered the last tick). Exit 0 then
// (and only then: the launcher takes it for the end), 130 when stopped before it, 2 on bad input.
#include <iostream>

#include "handarm/node/run_description.hpp"
#include "handarm/runtime/node_process.hpp"
#include "handarm/runtime/supervisor_role.hpp"

namespace handarm::apps {
namespace {

int runSupervisor(runtime::NodeProcess& process) {
  node::SupervisorNode node(node::supervisorPart(process.scenario), process.run_id);
  runtime::SupervisorRole role(process.bus, node,
                               node::describeRun(process.scenario, process.run_id, process.config_sha256));
  while (!role.complete() && process.handleAndService()) {
  }
  std::cerr << "handarm-supervisor: " << (role.complete() ? "run complete" : "stopped") << "; inputs "
            << node::describe(node.rejected()) << '\n';
  return role.complete() ? kExitCompleted : kExitStopped;
}

}  // namespace
}  // namespace handarm::apps

int main(int argc, char** argv) {
  return handarm::runtime::runNodeProcess(argc, argv, "supervisor", "the scenario's set-points and the end of the run",
                                          handarm::apps::runSupervisor);
}
