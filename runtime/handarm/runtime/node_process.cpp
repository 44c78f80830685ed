#include "handarm/runtime/node_process.hpp"
#include "handarm/runtime/command_line.hpp"

#include <algorithm>
#include <functional>
#include <iostream>
#include <optional>
#include <stdexcept>

#include <CLI/CLI.hpp>

#include "handarm/config/robot_config.hpp"
#include "handarm/config/yaml_reader.hpp"
#include "handarm/io/files.hpp"
#include "handarm/io/sha256.hpp"
#include "handarm/runtime/robot_fingerprint.hpp"
#include "handarm/runtime/scheduling.hpp"
#include "handarm/runtime/stop_signal.hpp"
#include "handarm/sim/plant.hpp"
#include "handarm/transport/channels.hpp"

namespace handarm::runtime {
namespace {

constexpr std::chrono::milliseconds kLongestWait{100};

struct Arguments {
  std::string config;
  std::string config_directory;
  std::string robot_fingerprint;
  std::string run_id;
  std::string prefix;
  std::string lcm_url;
  std::string key_file;
};

// run.receive_loss: drops received messages of the lockstep loop (state, force, command, set-point), the
// ones the loop asks for again; the end of the run (the last IK status, RUN_CONTROL) and heartbeats are
// not re-sent and so are spared. Each process draws its own losses.
void simulateReceiveLoss(transport::Bus& bus, double fraction, const std::string& name) {
  if (fraction > 0.0) {
    bus.simulateReceiveLoss(fraction, {"STATE", "FORCE", "COMMAND", "SETPOINT"}, std::hash<std::string>{}(name));
  }
}

}  // namespace

namespace {

void reportRejections(transport::Bus& bus, const handarm::process_status_t& status, transport::Rejections& reported) {
  if (bus.rejections() == reported) return;
  reported = bus.rejections();
  handarm::mac_rejections_t message;
  message.utime = status.utime;
  message.run_id = status.run_id;
  message.tick = status.tick;
  message.name = status.name;
  message.unsigned_messages = reported.unsigned_messages;
  message.forged = reported.forged;
  message.replayed = reported.replayed;
  bus.publish(message);
}

}  // namespace

bool serviceHeartbeat(transport::Bus& bus, launch::Heartbeat& heartbeat, int64_t tick,
                      transport::Rejections& reported) {
  if (heartbeat.due(launch::Heartbeat::Clock::now())) {
    const handarm::process_status_t status = heartbeat.make(tick, "running");
    bus.publish(status);
    reportRejections(bus, status, reported);
  }
  return !stopRequested();
}

bool handleUntilHeartbeat(transport::Bus& bus, launch::Heartbeat& heartbeat, int64_t tick,
                          transport::Rejections& reported) {
  bus.handle(std::min(heartbeat.untilDue(launch::Heartbeat::Clock::now()), kLongestWait));
  return serviceHeartbeat(bus, heartbeat, tick, reported);
}

void publishExit(transport::Bus& bus, launch::Heartbeat& heartbeat, int64_t tick, int exit_code,
                 transport::Rejections& reported) {
  const handarm::process_status_t status = heartbeat.make(tick, "exited", exit_code);
  reportRejections(bus, status, reported);
  bus.publish(status);
}

std::optional<transport::RunKey> processKey(const config::Scenario& scenario, const std::string& key_file) {
  if (!scenario.run.authenticate) {
    if (!key_file.empty()) throw transport::TransportError("--key-file: the run's run.authenticate is false");
    return std::nullopt;
  }
  if (key_file.empty()) {
    throw transport::TransportError(
        "the run signs its messages (run.authenticate): give --key-file (handarm-run gives its processes the run's)");
  }
  return transport::readRunKeyFile(key_file);
}

bool NodeProcess::service() { return serviceHeartbeat(bus, heartbeat, tick, reported_rejections); }

bool NodeProcess::handleAndService() { return handleUntilHeartbeat(bus, heartbeat, tick, reported_rejections); }

int runNodeProcess(int argc, char** argv, const std::string& name, const std::string& description,
                   const std::function<int(NodeProcess&)>& body) {
  const std::string program = "handarm-" + name;
  CLI::App app(program + ": " + description);
  Arguments arguments;
  app.add_option("config", arguments.config, "The run's scenario (YAML)")->required();
  app.add_option("--config-dir", arguments.config_directory,
                 "Where the scenario's relative paths start (default: its own folder; handarm-run gives a copy)");
  app.add_option("--robot-fingerprint", arguments.robot_fingerprint, "Refuse a robot other than the one checked");
  app.add_option("--run-id", arguments.run_id, "The run id every message of this run carries")->required();
  app.add_option("--prefix", arguments.prefix, "The run's channel prefix (capitals, digits, '_')");
  app.add_option("--lcm-url", arguments.lcm_url, "LCM URL (default: $LCM_DEFAULT_URL)");
  app.add_option("--key-file", arguments.key_file,
                 "The run's key (64 hex digits, mode 0600: 'handarm-run key FILE'); needed unless run.authenticate is "
                 "false");
  if (const std::optional<int> code = parseCommandLine(app, argc, argv, program)) return *code;
  installStopHandlers();
  std::unique_ptr<NodeProcess> process;
  try {
    config::Scenario scenario = config::loadScenario(arguments.config, arguments.config_directory);
    checkRobotFingerprint(scenario.robot, arguments.robot_fingerprint);  // after loading: an edit meanwhile shows
    for (const std::string& scheduling : {applyRunCpus(scenario, name), applyRunPriority(scenario)}) {
      if (!scheduling.empty()) std::cerr << program << ": " << scheduling << '\n';
    }
    const std::string url = transport::resolveUrl(arguments.lcm_url);
    launch::Heartbeat heartbeat(name, arguments.run_id, scenario.run.heartbeatPeriod());
    // The hash of the bytes loaded: handarm-run's copy (run.yaml), which nothing writes during the run.
    const std::string config_sha256 =
        io::sha256Hex(io::readRegularFile(arguments.config, "the file", config::YamlNode::kMaxFileSize));
    const std::optional<transport::RunKey> key = processKey(scenario, arguments.key_file);
    process.reset(new NodeProcess{name,
                                  arguments.run_id,
                                  std::move(scenario),
                                  config_sha256,
                                  transport::Bus(url, arguments.prefix, transport::Listen::kOwnPorts, key),
                                  std::move(heartbeat),
                                  -1,
                                  {}});
    simulateReceiveLoss(process->bus, process->scenario.run.receive_loss, name);
  } catch (const std::exception& e) {  // the config, the robot, the priority, the URL, the prefix or the key
    std::cerr << program << ": " << e.what() << '\n';
    return kExitBadInput;
  }
  int code = kExitFailed;
  try {
    code = body(*process);
  } catch (const sim::PlantError& e) {  // a plant the scenario describes but ODE cannot build
    std::cerr << program << ": " << e.what() << '\n';
    code = kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << program << ": " << e.what() << '\n';
    code = kExitFailed;
  }
  try {
    publishExit(process->bus, process->heartbeat, process->tick, code, process->reported_rejections);
  } catch (const std::exception&) {  // the bus failed with the run: the exit code says it
  }
  return code;
}

}  // namespace handarm::runtime
