// handarm-run view: the 3-D view of a run in the browser. One page (runtime/handarm/view/web, three.js from
// Debian's libjs-three, both embedded in the program at build time) draws the robot of the run's config at
// the measured q of state.csv, the command as a ghost, the paths, the environment, the force, the gains and
// the plots. The page computes the frames' poses itself from the model's joint tree (the same products as
// model::forwardKinematics), so the run's data is the joint values once, not poses per tick and frame.
#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include "handarm/config/scenario.hpp"

namespace handarm::runtime {

// Writes RUN_FOLDER/view.html whole or not at all, one self-contained page (nothing fetched when it opens), and
// returns its path. `config`: the run's config ("": the folder's run.yaml, with robot paths from run.json's
// config.path). The folder's files are read as the run's own regular files (io::readRunFile). Throws
// std::invalid_argument naming the folder or file for a folder that is not a run, a run without state.csv, a
// robot that cannot be loaded (a missing mesh); io::FileReadError naming a file of the folder that is not the
// run's own (a FIFO, a directory, a link out of the folder); io::FileWriteError when the page cannot be written.
std::string writeRunView(const std::string& run_folder, const std::string& config = "");
// The same for the run of `scenario` (handarm-run CONFIG --view, at the run's end).
std::string writeRunView(const std::string& run_folder, const config::Scenario& scenario);

// The page of the run of `scenario` that is going in `run_folder`, served on http://127.0.0.1:PORT/ (loopback only)
// from a thread of its own: GET / the page, GET /data?from=ROW the rows of the tables the logger wrote from ROW on
// (read from the CSV files at each request: the one data path of the static page). Stops when destroyed.
class ViewServer {
 public:
  // `port` 0: a free one. Throws std::runtime_error when it cannot listen.
  ViewServer(const std::string& run_folder, const config::Scenario& scenario, int port);
  ~ViewServer();
  ViewServer(const ViewServer&) = delete;
  ViewServer& operator=(const ViewServer&) = delete;
  int port() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace handarm::runtime
