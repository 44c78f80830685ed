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

bool serviceHeartbeat(transport::Bus& bus, launch::Heartbeat& heartbeat, int64_t tick) {
  if (heartbeat.due(launch::Heartbeat::Clock::now())) bus.publish(heartbeat.make(tick, "running"));
  return !stopRequested();
}

bool handleUntilHeartbeat(transport::Bus& bus, launch::Heartbeat& heartbeat, int64_t tick) {
  bus.handle(std::min(heartbeat.untilDue(launch::Heartbeat::Clock::now()), kLongestWait));
  return serviceHeartbeat(bus, heartbeat, tick);
}

bool NodeProcess::service() { return serviceHeartbeat(bus, heartbeat, tick); }

bool NodeProcess::handleAndService() { return handleUntilHeartbeat(bus, heartbeat, tick); }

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
    process.reset(new NodeProcess{name, arguments.run_id, std::move(scenario), config_sha256,
                                  transport::Bus(url, arguments.prefix), std::move(heartbeat), -1});
    simulateReceiveLoss(process->bus, process->scenario.run.receive_loss, name);
  } catch (const std::exception& e) {  // the config, the robot, the priority, the URL or the prefix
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
    process->bus.publish(process->heartbeat.make(process->tick, "exited", code));
  } catch (const std::exception&) {  // the bus failed with the run: the exit code says it
  }
  return code;
}

}  // namespace handarm::runtime
