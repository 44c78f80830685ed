// handarm-run sweep: the cartesian product of --grid values, each point a run of its own (its own run id
// and folder OUTPUT/sweep/<point>/), N at once on this machine, then OUTPUT/sweep.csv (one row per
// point: the values, the exit status, the summary's numbers) and a plot of a metric against a value.
// Or, with --emit, the points as a job list for an existing scheduler (a Slurm array script, a GNU
// parallel input file) instead of running them.
//
// Each point runs in a process of its own (forked from this one): in process (--inproc: the node classes
// over memq://, nothing on a network, no port shared, deterministic; the default, and the cheapest: one
// process per point), or, with --isolated, as the four processes in the point's own network namespace.
#pragma once

#include <string>
#include <vector>

#include "handarm/runtime/run_plan.hpp"

namespace handarm::runtime {

// One --grid KEY.PATH=V1,V2,...: commas inside [...] or {...} belong to a value ([0.5, 1]).
struct Grid {
  std::string option;  // as given: "--grid controller.restoring_gain=0.5,1"
  std::string path;
  std::vector<std::string> values;
};

// Throws std::invalid_argument naming the option when it is not KEY.PATH=V1,V2,...
Grid parseGrid(const std::string& text);

struct SweepOptions {
  std::string config;
  RunOptions run;  // for every point: the --set overrides, --output (the sweep's folder), --lcmlog
  std::vector<Grid> grids;
  int jobs = 1;
  bool isolated = false;
  std::string emit;                 // "", "slurm" or "parallel"
  std::vector<std::string> sbatch;  // --sbatch KEY=VALUE: #SBATCH --KEY=VALUE lines of the Slurm script
  std::string plot;                 // "METRIC[:KEY.PATH]" (the key path default: the first grid's); "": no plot
};

// The metrics of sweep.csv (the summary's numbers), which --plot may draw.
const std::vector<std::string>& sweepMetrics();

// Checks every point before any starts (throws std::invalid_argument naming the grid and the point),
// then runs them or writes the job list. Returns the exit code: 0 when every point completed, 1 when
// one failed (each failed point is named on stderr), 130 when stopped.
int runSweep(const SweepOptions& options);

// `sweep collect OUTPUT`: sweep.csv (and `plot`'s PNG, METRIC[:KEY.PATH]) from the folders of the points that
// OUTPUT/sweep.points.json lists, after a scheduler ran them; each point without a run.json, or that did not
// complete, is named on stderr. Returns 0 when every point completed, else 1.
int collectSweep(const std::string& output, const std::string& plot);

}  // namespace handarm::runtime
