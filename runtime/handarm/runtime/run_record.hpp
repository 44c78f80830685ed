// run.json: what a run was, for scripts and readers that must not parse summary.txt - the config's
// hash and the config itself, the robot's joints, frames and groups, the versions of what ran it, the
// start and end times, the exit status and the summary's numbers (docs/data.md lists every key).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "handarm/node/run_summary.hpp"
#include "handarm/run_description_t.hpp"
#include "handarm/runtime/report.hpp"
#include "handarm/runtime/run_plan.hpp"

namespace handarm::runtime {

// When a run started and ended, UNIX time in seconds.
struct RunTimes {
  double start_wall_s = 0.0;
  double end_wall_s = 0.0;
};

// The wall clock now, UNIX time in seconds.
double wallTimeNow();

// Writes <output>/run.json whole or not at all, `mode` "processes" or "inproc"; throws io::FileWriteError when it
// cannot (a full disk).
void writeRunRecord(const RunPlan& plan, const node::RunSummary& summary, const RunOutcome& outcome,
                    const std::string& mode, const RunTimes& times, int exit_code);

// Writes <output>/run.json of `handarm-run replay LOG` whole or not at all: what the log's run description says
// (else the config's robot), the replay's versions, times and files. Throws io::FileWriteError when it cannot.
void writeReplayRecord(const std::string& output, const std::string& log,
                       const std::optional<handarm::run_description_t>& description,
                       const std::optional<RunPlan>& replayed, std::vector<std::string> files, const RunTimes& times);

}  // namespace handarm::runtime
