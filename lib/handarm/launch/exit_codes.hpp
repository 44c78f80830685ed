// The exit codes of every handarm program (README, "Exit codes"). The launcher reads its processes'
// codes by these meanings: a process that exits kExitBadInput had nothing started.
#pragma once

namespace handarm {

constexpr int kExitCompleted = 0;          // the run (or the command) completed
constexpr int kExitFailed = 1;             // the run failed
constexpr int kExitBadInput = 2;           // bad input: the config, an option, a file; nothing started
constexpr int kExitCompletedWithGaps = 3;  // every process finished, but a table misses ticks
constexpr int kExitStopped = 130;          // stopped by SIGINT or SIGTERM (128 + SIGINT)

// The code's meaning as a word (run.json's exit.name), "" for another code.
constexpr const char* exitCodeName(int code) {
  return code == kExitCompleted           ? "completed"
         : code == kExitFailed            ? "failed"
         : code == kExitBadInput          ? "bad_input"
         : code == kExitCompletedWithGaps ? "completed_with_gaps"
         : code == kExitStopped           ? "stopped"
                                          : "";
}

}  // namespace handarm
