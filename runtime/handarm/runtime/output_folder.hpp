// A run's hold on its output folder: locked for the whole run, so that two runs never write into one
// folder, and the previous run's files kept aside until this run has ticked, so that a run that fails
// before its first tick leaves them as they were (and one that ticked is never mixed with them).
//
//   OutputFolder output(plan);        // locks, sets the previous run's files aside, writes run.env, run.yaml
//   ... the run ...
//   output.finish(loggedAnyTick);     // this run's files stay, or the previous run's come back
#pragma once

#include <filesystem>

#include "handarm/node/run_summary.hpp"
#include "handarm/runtime/run_plan.hpp"

namespace handarm::runtime {

class OutputFolder {
 public:
  // Creates the folder and takes <output>/.lock (flock: the kernel releases it however this process
  // ends), which records this run's id and pid; throws std::invalid_argument naming the folder and
  // the run holding it. Finishes what a launcher that died left (a .previous/ folder), then moves the
  // previous run's files (only the run's own, see runFileNames()) into .previous/ and writes run.env
  // and the validated config (runConfigPath()).
  // Throws io::IoError naming the folder when it cannot.
  explicit OutputFolder(const RunPlan& plan);
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  // Whether this run got as far as a tick: the launcher saw one, or the folder's state table has one.
  bool ticked(const node::RunSummary& summary) const;

  // keep_this_run: the previous run's files go; else this run's go and the previous run's come back.
  void finish(bool keep_this_run);

 private:
  std::filesystem::path folder_;
  int lock_fd_ = -1;
};

}  // namespace handarm::runtime
