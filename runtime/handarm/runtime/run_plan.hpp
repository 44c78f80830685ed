// What one run of handarm-run is: the validated scenario and robot, the run's identity on the bus (run
// id, channel prefix, LCM URL) and where its files go. Made before anything starts, so that a bad
// config or option stops the run with nothing started and nothing written.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "handarm/config/scenario.hpp"
#include "handarm/config/yaml_reader.hpp"
#include "handarm/model/model.hpp"
#include "handarm/runtime/port_reservation.hpp"
#include "handarm/transport/message_authentication.hpp"

namespace handarm::runtime {

// The processes of a run in start order (stopped in reverse): the logger first, so that it hears
// everything; the plant last, since its first state starts the ticks.
const std::vector<std::string>& processNames();

struct RunOptions {
  std::string lcm_url;                      // "": the scenario's, else udpm on this host (ttl=0) on a free port
  std::string output;                       // "": the scenario's run.output
  std::string run_id;                       // "": <scenario name>-<pid>
  std::vector<std::string> only;            // the processes to start; empty: all
  std::vector<config::Override> overrides;  // --set key.path=value, put into the config before it is checked
  bool lcmlog = false;                      // also write <output>/run.lcmlog (or the scenario's run.lcmlog)
  bool inproc = false;                      // the run in this process: memq:// is possible, nothing goes on the network
  bool allow_network = false;               // a URL with ttl > 0 (packets beyond this host) is refused without it
  std::string key_file;                     // the run's key (every host of a run the same); "": a new one
  bool allow_unauthenticated = false;       // run.authenticate: false is refused without it
};

struct RunPlan {
  config::Scenario scenario;  // with its robot model
  std::string run_id;
  std::string prefix;  // the run id in capitals, non-alphanumerics as '_', then '_'
  std::string url;
  int ttl = 0;  // url's multicast TTL: > 0 (packets leave this host) only when allowed
  std::string output;
  std::string lcmlog;                  // "" for none
  std::vector<std::string> processes;  // in start order
  // The config's bytes as validated (with the --set values in it: then as YAML written anew): the
  // processes load this copy (<output>/run.yaml), its relative paths from the original's folder, so
  // that an edit after the check changes nothing of the run.
  std::string config_text;
  std::string config_directory;
  std::string robot_fingerprint;  // of the robot as checked (robotFingerprint())
  // What every message of the run is signed with (--key-file's, else drawn for the run); none with
  // run.authenticate: false, or in process (its memq:// bus never leaves it).
  std::optional<transport::RunKey> key;
  // The URL's ports, held from the plan until its last copy goes, when the plan chose them (no --lcm-url nor
  // run.lcm_url) for a run of processes; null otherwise.
  std::shared_ptr<const PortReservation> ports;
};

// The copy of the validated config in the output folder, which every process loads.
std::string runConfigPath(const RunPlan& plan);

// Loads and checks everything. Throws std::invalid_argument (or the loaders' errors) naming the
// file, key or option and the value.
RunPlan makeRunPlan(const std::string& config_path, const RunOptions& options);

// The names of the files a run writes into its output folder (channel CSVs, figure.csv, process logs,
// run.lcmlog, summary.txt, run.json, run.env, run.yaml): what a next run into the same folder replaces, and nothing
// else.
std::vector<std::string> runFileNames();

// The files of the output folder, sorted (not its hidden ones: the lock, the previous run set aside).
std::vector<std::string> outputFiles(const RunPlan& plan);

}  // namespace handarm::runtime
