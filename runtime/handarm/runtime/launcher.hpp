// The two ways handarm-run runs a plan. Both leave the same CSV files; both return the outcome and
// fill the summary from the run's messages.
#pragma once

#include <atomic>
#include <filesystem>

#include "handarm/node/run_summary.hpp"
#include "handarm/runtime/report.hpp"
#include "handarm/runtime/run_plan.hpp"

namespace handarm::runtime {

// Where handarm-run itself lies (its fellow programs, and ../share/java/ for the types jar).
std::filesystem::path programDirectory();

// The memo's processor split: each process of plan.processes as its own program (the handarm-* next
// to this one), on plan.url, started in order behind readiness gates and stopped in reverse. A
// process that exits with an error, dies or stalls stops the run. `stop`: set by a signal handler.
RunOutcome runProcesses(const RunPlan& plan, node::RunSummary& summary, Progress& progress,
                        const std::atomic<bool>& stop);

// The same node classes in this process over memq:// (no network): deterministic and fast.
RunOutcome runInProcess(const RunPlan& plan, node::RunSummary& summary, Progress& progress,
                        const std::atomic<bool>& stop);

}  // namespace handarm::runtime
