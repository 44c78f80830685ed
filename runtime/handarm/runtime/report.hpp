// What handarm-run tells its user: a progress line on a terminal (simulated time / total, real-time
// factor) and the one-screen summary at the end (also written to <output>/summary.txt).
#pragma once

#include <chrono>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "handarm/node/plant_node.hpp"
#include "handarm/node/run_summary.hpp"
#include "handarm/runtime/run_plan.hpp"

namespace handarm::runtime {

class Progress {
 public:
  // Draws only when stderr is a terminal.
  explicit Progress(const RunPlan& plan);
  // Redraws at most 5 times a second: the simulated time, or while `waiting` is not empty "waiting for <waiting>"
  // (the processes that run elsewhere, not heard from yet).
  void update(const node::RunSummary& summary, const std::string& waiting = "");
  // Ends the line (if one was drawn).
  void finish();
  double wallSeconds() const;

 private:
  double period_;
  double duration_;
  bool terminal_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

struct RunOutcome {
  bool completed = false;
  std::string failure;            // e.g. "ik exited with code 1"; "" when completed
  std::vector<std::string> gaps;  // what the tables miss of the run's ticks (completed with gaps)
  double wall_seconds = 0.0;
  std::vector<std::string> notes;                            // e.g. rejected inputs of each process
  std::optional<node::PlantNode::RealTimeCounts> real_time;  // the plant's steps, in real time
  // Per process ("launcher" for handarm-run's own), those that refused messages for their MAC.
  std::map<std::string, transport::Rejections> mac_rejections;
};

// The summary's authentication line: off, not needed in process, or what each process refused for its MAC
// ("every message signed with the run's key; refused for their MAC: logger 12 forged; launcher 12 forged").
std::string authentication(const RunPlan& plan, const RunOutcome& outcome);

// The summary text; `files` are the output folder's files.
std::string summaryText(const RunPlan& plan, const node::RunSummary& summary, const RunOutcome& outcome,
                        const std::vector<std::string>& files);

// Prints the summary to stdout and writes it to <output>/summary.txt, whole or not at all; throws
// io::FileWriteError when it cannot (a full disk).
void reportSummary(const RunPlan& plan, const node::RunSummary& summary, const RunOutcome& outcome);

}  // namespace handarm::runtime
