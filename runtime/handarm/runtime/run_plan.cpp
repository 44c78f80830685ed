#include "handarm/runtime/run_plan.hpp"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <optional>
#include <stdexcept>

#include "handarm/config/robot_config.hpp"
#include "handarm/config/yaml_reader.hpp"
#include "handarm/io/csv.hpp"
#include "handarm/io/files.hpp"
#include "handarm/io/quoting.hpp"
#include "handarm/node/ik_node.hpp"
#include "handarm/node/plant_node.hpp"
#include "handarm/node/supervisor_node.hpp"
#include "handarm/runtime/channel_recorder.hpp"
#include "handarm/runtime/robot_fingerprint.hpp"
#include "handarm/transport/channels.hpp"
#include "handarm/transport/messages.hpp"
#include "handarm/transport/run_url.hpp"
#include "handarm/transport/transport_error.hpp"

namespace handarm::runtime {
namespace {

namespace fs = std::filesystem;

std::string prefixOf(const std::string& run_id) {
  std::string prefix;
  for (const unsigned char c : run_id) prefix += std::isalnum(c) ? static_cast<char>(std::toupper(c)) : '_';
  return prefix + '_';
}

// The run id and '_' are the prefix of every channel of the run.
size_t maxRunIdLength() { return transport::maxChannelPrefixLength() - 1; }

void checkRunId(const std::string& run_id) {
  const bool ok = !run_id.empty() && run_id.size() <= maxRunIdLength() &&
                  std::all_of(run_id.begin(), run_id.end(),
                              [](unsigned char c) { return std::isalnum(c) || c == '-' || c == '_' || c == '.'; });
  if (!ok) {
    throw std::invalid_argument("--run-id " + io::quoted(run_id) + ": use 1 to " + std::to_string(maxRunIdLength()) +
                                " letters, digits, '-', '_' or '.' (LCM channel names end at " +
                                std::to_string(transport::kMaxChannelLength) + " characters)");
  }
}

// What the run may use: udpm://, memq:// only in process, a TTL above 0 (multicast beyond this host)
// only when allowed. Returns the TTL the run's packets get. `where` names the key or option.
int checkUrl(const std::string& url, const std::string& where, const RunOptions& options) {
  const auto refuse = [&](const std::string& what) {
    throw std::invalid_argument(where + ": " + io::quoted(url, io::kQuotedPathCharacters) + ": " + what);
  };
  transport::RunUrl parsed;
  try {
    parsed = transport::parseRunUrl(url);
  } catch (const transport::TransportError& e) {
    refuse(e.what());
  }
  if (options.inproc) return 0;  // the in-process run uses its own memq:// bus
  if (parsed.in_process) refuse("memq:// works only within one process: run with --inproc, or use udpm://");
  if (parsed.ttl > 0 && !options.allow_network) {
    refuse("ttl=" + std::to_string(parsed.ttl) +
           " sends the run's packets beyond this host: pass --allow-network "
           "if that is meant");
  }
  return parsed.ttl;
}

struct FileVersion {
  std::uintmax_t size;
  fs::file_time_type modified;
  bool operator!=(const FileVersion& other) const { return size != other.size || modified != other.modified; }
};

std::optional<FileVersion> fileVersion(const std::string& path) {
  std::error_code size_error, time_error;
  const FileVersion version{fs::file_size(path, size_error), fs::last_write_time(path, time_error)};
  if (size_error || time_error) return std::nullopt;
  return version;
}

// The key of a run across processes: the --key-file's (a run across hosts has one key), else a new one. A run
// without (run.authenticate: false) takes anything that comes to its ports: that must be asked for.
std::optional<transport::RunKey> runKey(const config::Scenario& scenario, const std::string& config_path,
                                        const RunOptions& options) {
  if (options.inproc) return std::nullopt;
  if (!scenario.run.authenticate) {
    if (!options.allow_unauthenticated) {
      throw std::invalid_argument(config_path +
                                  ": run.authenticate: false lets any process that can send to the run's ports write "
                                  "its tables: pass --allow-unauthenticated if that is meant");
    }
    if (!options.key_file.empty()) {
      throw std::invalid_argument("--key-file: " + config_path +
                                  " has run.authenticate: false (the run signs nothing)");
    }
    return std::nullopt;
  }
  if (!options.key_file.empty()) {
    try {
      return transport::readRunKeyFile(options.key_file);
    } catch (const transport::TransportError& e) {
      throw std::invalid_argument(std::string("--key-file ") + e.what());
    }
  }
  if (!options.only.empty()) {
    throw std::invalid_argument(
        "--only needs --key-file: the processes on every host sign with the run's key (make one with 'handarm-run "
        "key FILE', copy it to each host, mode 0600, and give --key-file FILE on each)");
  }
  return transport::newRunKey();
}

std::vector<std::string> selectProcesses(const std::vector<std::string>& only) {
  if (only.empty()) return processNames();
  for (const std::string& name : only) {
    if (std::find(processNames().begin(), processNames().end(), name) == processNames().end()) {
      throw std::invalid_argument("--only: unknown process " + io::quoted(name) +
                                  " (processes: logger, supervisor, ik, plant)");
    }
  }
  std::vector<std::string> selected;
  for (const std::string& name : processNames()) {
    if (std::find(only.begin(), only.end(), name) != only.end()) selected.push_back(name);
  }
  return selected;
}

}  // namespace

const std::vector<std::string>& processNames() {
  static const std::vector<std::string> names = {"logger", "supervisor", "ik", "plant"};
  return names;
}

RunPlan makeRunPlan(const std::string& config_path, const RunOptions& options) {
  const std::vector<config::Override>& overrides = options.overrides;
  const std::optional<FileVersion> checked = fileVersion(config_path);
  const fs::file_time_type check_start = fs::file_time_type::clock::now();
  config::Scenario scenario = config::loadScenario(config_path, "", overrides);
  // The bytes the processes get are the ones checked: an edit during the check is refused.
  std::ifstream config_file(config_path, std::ios::binary);
  const std::string bytes(std::istreambuf_iterator<char>(config_file), {});
  std::string text = bytes;
  if (!overrides.empty()) {
    text = "# " + config_path;
    for (const config::Override& override_ : overrides) text += " --set " + override_.path + "=" + override_.value;
    std::replace(text.begin(), text.end(), '\n', ' ');  // the comment is one line
    text += "\n" + config::YamlNode::loadFile(config_path, overrides).text();
  }
  if (!checked) throw std::invalid_argument(config_path + ": not a regular file (the processes read a copy of it)");
  if (fileVersion(config_path) != checked || bytes.size() != checked->size) {
    throw std::invalid_argument(config_path + ": the file changed while it was being checked; start the run again");
  }
  // So is the robot: the fingerprint is of the files the model was made from, none written since the check began.
  const std::string robot = robotFingerprint(scenario.robot);
  for (const std::string& file : robotFiles(scenario.robot)) {
    std::error_code error;
    if (fs::last_write_time(file, error) >= check_start || error) {
      throw std::invalid_argument(file + ": the file changed while it was being checked; start the run again");
    }
  }
  RunPlan plan;
  plan.scenario = std::move(scenario);
  plan.config_text = text;
  plan.config_directory = fs::absolute(config_path).parent_path().string();
  plan.robot_fingerprint = robot;
  // Everything the processes will build, built once here, so that what the loader cannot see (a
  // controller or plant that cannot be made as described) stops the run before anything starts.
  try {
    const node::PlantNode plant(node::plantPart(plan.scenario), "check");
    const node::IkNode ik(node::ikPart(plan.scenario), "check");
    const node::SupervisorNode supervisor(node::supervisorPart(plan.scenario), "check");
  } catch (const std::exception& e) {
    throw std::invalid_argument(config_path + ": " + e.what());
  }
  plan.processes = selectProcesses(options.only);
  if (options.inproc && plan.scenario.run.receive_loss > 0) {
    throw std::invalid_argument(config_path +
                                ": run.receive_loss simulates a lossy network between the processes, "
                                "and --inproc has none: run without --inproc, or without the key");
  }
  if (!options.only.empty() && (options.lcm_url.empty() || options.run_id.empty())) {
    // The processes on the other hosts must be on the same URL and run: nothing can be made up here.
    throw std::invalid_argument(
        "--only needs --lcm-url (the URL every host uses, with ttl >= 1 and --allow-network, e.g. "
        "udpm://239.255.76.67:7667?ttl=1) and --run-id (the same on every host)");
  }
  plan.run_id = options.run_id.empty() ? plan.scenario.name + "-" + std::to_string(getpid()) : options.run_id;
  checkRunId(plan.run_id);
  plan.key = runKey(plan.scenario, config_path, options);
  plan.prefix = prefixOf(plan.run_id);
  if (!options.lcm_url.empty()) {
    plan.url = options.lcm_url;
    plan.ttl = checkUrl(plan.url, "--lcm-url", options);
  } else if (!plan.scenario.run.lcm_url.empty()) {
    plan.url = plan.scenario.run.lcm_url;
    plan.ttl = checkUrl(plan.url, config_path + ": run.lcm_url", options);
  } else {
    // Held until the run ends (with the plan's last copy); in process nothing binds them, so they go at once.
    // With LCM 1.3.1 only the port isolates two runs (a different multicast group on the same port does not).
    auto ports = std::make_shared<const PortReservation>();
    plan.url = transport::defaultUrl(ports->port());
    if (!options.inproc) plan.ports = std::move(ports);
  }
  plan.output = options.output.empty() ? plan.scenario.run.output : options.output;
  if (plan.output.empty()) throw std::invalid_argument("--output: the output folder must not be empty");
  if (!options.output.empty()) {
    const std::string problem = io::outputFolderProblem(plan.output);
    if (!problem.empty()) {
      throw std::invalid_argument("--output " + io::quoted(plan.output, io::kQuotedPathCharacters) + " " + problem);
    }
  }
  if (options.lcmlog || plan.scenario.run.lcmlog) plan.lcmlog = (fs::path(plan.output) / "run.lcmlog").string();
  return plan;
}

std::string runConfigPath(const RunPlan& plan) { return (fs::path(plan.output) / "run.yaml").string(); }

std::vector<std::string> runFileNames() {
  std::vector<std::string> names = {"run.lcmlog", "summary.txt", "run.json", "run.env", "run.yaml", "figure.csv"};
  for (const std::string& suffix : transport::channelSuffixes(transport::RunMessages{})) {
    if (suffix != transport::ChannelOf<handarm::run_description_t>::suffix) names.push_back(*csvFileName(suffix));
  }
  for (const std::string& name : processNames()) names.push_back(name + ".log");
  return names;
}

std::vector<std::string> outputFiles(const RunPlan& plan) {
  std::vector<std::string> files;
  std::error_code error;
  for (const fs::directory_entry& entry : fs::directory_iterator(plan.output, error)) {
    if (entry.is_regular_file() && entry.path().filename().string()[0] != '.') files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace handarm::runtime
