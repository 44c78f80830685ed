// handarm-logger: every channel of a run to CSV, one file per channel (<output>/<suffix>.csv in lower
// case, e.g. state.csv), each row written as it arrives; optionally an .lcmlog for lcm-logplayer.
// With --config (and then --run-id) also the run's figure-shaped figure.csv. Sends its heartbeat (4 per the config's
// run.heartbeat_timeout, else 1 Hz; the first one at once: the launcher's readiness gate). Stops on
// SIGTERM or SIGINT with exit 0, or 3 when (with --config) its tables miss ticks of the run, each
// table's gap named on stderr; exit 2 on bad input, 1 if writing fails during the run.

#include <chrono>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "handarm/config/robot_config.hpp"
#include "handarm/launch/exit_codes.hpp"
#include "handarm/launch/heartbeat.hpp"
#include "handarm/runtime/channel_recorder.hpp"
#include "handarm/runtime/command_line.hpp"
#include "handarm/runtime/node_process.hpp"
#include "handarm/runtime/robot_fingerprint.hpp"
#include "handarm/runtime/scheduling.hpp"
#include "handarm/runtime/stop_signal.hpp"
#include "handarm/transport/bus.hpp"
#include "handarm/transport/channels.hpp"

namespace handarm::apps {
namespace {

constexpr int kMaxRejectionsShown = 20;  // a misbehaving publisher must not flood the terminal
constexpr std::chrono::milliseconds kDrainQuiet{250}, kDrainLimit{2000};  // after the stop: see runLogger

struct Options {
  std::string output;
  std::string lcm_url;
  std::string prefix;
  std::string run_id;
  std::string lcmlog;
  std::string config;  // the run's scenario: also write figure.csv
  std::string config_directory;
  std::string robot_fingerprint;
  std::string name = "logger";
  std::string key_file;
};

int runLogger(const Options& options) {
  std::error_code error;
  std::filesystem::create_directories(options.output, error);
  if (error) {
    std::cerr << "handarm-logger: --output '" << options.output << "': " << error.message() << '\n';
    return kExitBadInput;
  }
  std::optional<config::Scenario> scenario;
  std::optional<transport::RunKey> key;
  if (!options.config.empty()) {
    scenario = config::loadScenario(options.config, options.config_directory);
    runtime::checkRobotFingerprint(scenario->robot, options.robot_fingerprint);
    key = runtime::processKey(*scenario, options.key_file);
  } else if (!options.key_file.empty()) {
    key = transport::readRunKeyFile(options.key_file);
  }
  transport::Bus bus(
      transport::withReceiveBuffer(transport::resolveUrl(options.lcm_url), transport::kObserverReceiveBufferBytes),
      options.prefix, transport::Listen::kRunPort, key);
  runtime::ChannelRecorder recorder(options.output, bus.prefix(), options.run_id, options.lcmlog);
  if (scenario) {
    recorder.followRun(*scenario, options.run_id);
    const std::string scheduling = runtime::applyRunCpus(*scenario, "logger");
    if (!scheduling.empty()) std::cerr << "handarm-logger: " << scheduling << '\n';
  }
  const node::Logger& logger = recorder.logger();
  int64_t rejections_shown = 0;
  transport::Subscription everything = bus.subscribeRun(
      [&](const transport::RawMessage& raw) {
        recorder.record(raw);
        for (; rejections_shown < logger.rejectedCount() && rejections_shown < kMaxRejectionsShown;
             ++rejections_shown) {
          std::cerr << "handarm-logger: rejected " << logger.lastRejection() << '\n';
        }
      },
      transport::kUnboundedQueue);

  launch::Heartbeat heartbeat(options.name, options.run_id,
                              scenario ? scenario->run.heartbeatPeriod() : std::chrono::milliseconds(1000));
  transport::Rejections reported;
  runtime::installStopHandlers();
  try {
    // The first heartbeat at once: the launcher's readiness gate.
    for (bool running = runtime::serviceHeartbeat(bus, heartbeat, recorder.lastTick(), reported); running;) {
      running = runtime::handleUntilHeartbeat(bus, heartbeat, recorder.lastTick(), reported);
    }
    // The run's last messages may still be on their way when the stop comes (LCM reads its socket in a
    // thread of its own): read on until the tables are complete, or nothing comes for a while.
    const auto give_up = std::chrono::steady_clock::now() + kDrainLimit;
    while (!recorder.gaps().empty() && std::chrono::steady_clock::now() < give_up && bus.handle(kDrainQuiet)) {
    }
    bus.handlePending();
    runtime::publishExit(bus, heartbeat, recorder.lastTick(), 0, reported);
  } catch (const std::exception& e) {  // a full disk, a failing bus: the rows so far are on disk
    std::cerr << "handarm-logger: " << e.what() << '\n';
    return kExitFailed;
  }
  std::cerr << "handarm-logger: " << logger.rowsWritten() << " rows written to " << options.output << ", "
            << logger.rejectedCount()
            << " messages rejected; kept out of the tables: " << node::describe(recorder.filtered())
            << "; refused for their MAC: " << transport::describe(bus.rejections()) << '\n';
  const std::vector<std::string> gaps = recorder.gaps();
  for (const std::string& gap : gaps) std::cerr << "handarm-logger: gap: " << gap << '\n';
  return gaps.empty() ? kExitCompleted : kExitCompletedWithGaps;
}

int run(int argc, char** argv) {
  CLI::App app("handarm-logger: every channel of a run to CSV files, flushed row by row");
  Options options;
  app.add_option("--output", options.output, "Folder for the CSV files (created if missing)")->required();
  app.add_option("--lcm-url", options.lcm_url, "LCM URL (default: $LCM_DEFAULT_URL)");
  app.add_option("--prefix", options.prefix, "The run's channel prefix (capitals, digits, '_')");
  app.add_option("--run-id", options.run_id, "The run id put in this process's heartbeats");
  app.add_option("--lcmlog", options.lcmlog, "Also write every message to this .lcmlog (for lcm-logplayer)");
  app.add_option("--config", options.config,
                 "The run's scenario (YAML): also write the figure-shaped figure.csv (needs --run-id)");
  app.add_option("--config-dir", options.config_directory,
                 "Where the scenario's relative paths start (default: its own folder)");
  app.add_option("--robot-fingerprint", options.robot_fingerprint, "Refuse a robot other than the one checked");
  app.add_option("--name", options.name, "The process name in heartbeats")->capture_default_str();
  app.add_option("--key-file", options.key_file,
                 "The run's key (64 hex digits, mode 0600): take only messages signed with it (with --config: "
                 "needed unless the run's run.authenticate is false)");
  if (const std::optional<int> code = runtime::parseCommandLine(app, argc, argv, "handarm-logger")) return *code;
  // Refused before the run rather than found out after it: without the id no message is the run's, and
  // figure.csv would stay a header.
  if (!options.config.empty() && options.run_id.empty()) {
    std::cerr << "handarm-logger: --config needs --run-id: figure.csv and the check for missing ticks take the "
                 "messages of one run, the one with that id\n";
    return kExitBadInput;
  }
  try {
    return runLogger(options);
  } catch (const std::exception& e) {  // before the run: a bad URL, prefix or log path
    std::cerr << "handarm-logger: " << e.what() << '\n';
    return kExitBadInput;
  }
}

}  // namespace
}  // namespace handarm::apps

int main(int argc, char** argv) { return handarm::apps::run(argc, argv); }
