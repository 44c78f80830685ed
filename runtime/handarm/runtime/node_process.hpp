// What handarm-plant, handarm-ik and handarm-supervisor share: the command line (the scenario file,
// --run-id, --prefix, --lcm-url, --key-file; the URL defaults to $LCM_DEFAULT_URL), the scenario and robot, the
// bus (signing and checking with the run's key unless run.authenticate is false), the heartbeat (4 per
// run.heartbeat_timeout; the first one at once: the launcher's readiness gate), SIGTERM / SIGINT as a stop request,
// run.priority for the processes on the loop's path, and the exit codes: 0 at the end of the run (or when stopped), 2
// on bad input (the config, a refused priority, the URL, the prefix), 1 when the run fails.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "handarm/config/scenario.hpp"
#include "handarm/launch/exit_codes.hpp"
#include "handarm/launch/heartbeat.hpp"
#include "handarm/model/model.hpp"
#include "handarm/transport/bus.hpp"

namespace handarm::runtime {

// The heartbeat loop of every process of a run (the node processes and the logger): sends `heartbeat` with
// `tick` if it is due, and after it the bus's MAC rejections (mac_rejections_t) if they are not those
// `reported` holds (which it updates); false once a stop was requested.
bool serviceHeartbeat(transport::Bus& bus, launch::Heartbeat& heartbeat, int64_t tick, transport::Rejections& reported);
// Handles the bus for up to the next heartbeat (at most 100 ms), then serviceHeartbeat.
bool handleUntilHeartbeat(transport::Bus& bus, launch::Heartbeat& heartbeat, int64_t tick,
                          transport::Rejections& reported);
// A process's last words: its MAC rejections if they changed, then the heartbeat "exited" with `exit_code`.
void publishExit(transport::Bus& bus, launch::Heartbeat& heartbeat, int64_t tick, int exit_code,
                 transport::Rejections& reported);

// The key of a process of a run: none with run.authenticate: false, else `key_file`'s (handarm-run gives its
// children /dev/fd/N). Throws TransportError naming the file, or saying that --key-file is missing.
std::optional<transport::RunKey> processKey(const config::Scenario& scenario, const std::string& key_file);

struct NodeProcess {
  std::string name;  // "plant", "ik", "supervisor": the heartbeat's and the messages' process name
  std::string run_id;
  config::Scenario scenario;  // with its robot model
  std::string config_sha256;  // of the scenario file's bytes (io::sha256Hex)
  transport::Bus bus;
  launch::Heartbeat heartbeat;
  int64_t tick = -1;                          // the last tick handled, for the heartbeat
  transport::Rejections reported_rejections;  // the MAC rejections last sent

  // Sends the heartbeat if it is due; false once a stop was requested.
  bool service();
  // Handles the bus for up to the next heartbeat (at most 100 ms), then service().
  bool handleAndService();
};

// Parses the command line, loads the scenario (exit 2 with the message on bad input), opens the bus
// and runs `body`, whose exceptions become exit 1 with their message on stderr; the last heartbeat
// says "exited". The process takes run.cpus and run.priority (scheduling.hpp) before its bus opens.
int runNodeProcess(int argc, char** argv, const std::string& name, const std::string& description,
                   const std::function<int(NodeProcess&)>& body);

}  // namespace handarm::runtime
