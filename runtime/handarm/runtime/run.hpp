// One planned run from its start to its summary: what `handarm-run CONFIG` and each point of a sweep do.
#pragma once

#include "handarm/node/run_summary.hpp"
#include "handarm/runtime/run_plan.hpp"

namespace handarm::runtime {

struct RunMode {
  bool inproc = false;    // the node classes in this process over memq://
  bool isolated = false;  // the processes in a private network namespace (enterPrivateNetwork)
  bool view = false;      // serve the run's page (view.hpp) on 127.0.0.1 while it goes; then write view.html and,
                          // at a terminal, serve the finished run until Ctrl-C
  int view_port = 0;      // 0: a free port
};

// The summary a run of `plan` fills.
node::RunSummary emptySummary(const RunPlan& plan);

// Takes the output folder, runs, reports (stdout and <output>/summary.txt) and returns the exit code
// (launch/exit_codes.hpp). Throws, with nothing started, when the folder, the priority or the network
// namespace cannot be had.
int executeRun(const RunPlan& plan, const RunMode& mode, node::RunSummary& summary);

}  // namespace handarm::runtime
