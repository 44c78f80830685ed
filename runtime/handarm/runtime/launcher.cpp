// handarm-run's processes: the launcher starts them (ProcessManager: own process groups,
// PR_SET_PDEATHSIG, prefixed output and a log file each, readiness by heartbeat), watches the run on
// its own bus (heartbeats, the summary's messages, the supervisor's STOP) and stops them in reverse.
#include <fcntl.h>
#include <limits.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <set>

#include "handarm/io/wall_clock.hpp"
#include "handarm/launch/exit_codes.hpp"
#include "handarm/launch/process_manager.hpp"
#include "handarm/mac_rejections_t.hpp"
#include "handarm/process_status_t.hpp"
#include "handarm/run_control_t.hpp"
#include "handarm/runtime/launcher.hpp"
#include "handarm/runtime/run_monitor.hpp"
#include "handarm/transport/bus.hpp"
#include "handarm/transport/channels.hpp"

namespace handarm::runtime {
namespace {

namespace fs = std::filesystem;
using std::chrono::milliseconds;

// What a process said at its end: the lines of its log that start with `prefix`, without it.
std::vector<std::string> linesAfter(const std::string& log_path, const std::string& prefix) {
  std::vector<std::string> found;
  std::ifstream log(log_path);
  for (std::string line; std::getline(log, line);) {
    if (line.rfind(prefix, 0) == 0) found.push_back(line.substr(prefix.size()));
  }
  return found;
}

// The run's key for the processes: an in-memory file of mode 0600, sealed, that each child gets open at the same
// descriptor number and reads as /dev/fd/N: never on a command line nor on a disk, and gone with the run.
class KeyDescriptor {
 public:
  explicit KeyDescriptor(const std::optional<transport::RunKey>& key) {
    if (!key) return;
    fd_ = memfd_create("handarm-run-key", MFD_CLOEXEC | MFD_ALLOW_SEALING);
    const std::string text = transport::runKeyHex(*key) + "\n";
    if (fd_ < 0 || fchmod(fd_, 0600) != 0 ||
        write(fd_, text.data(), text.size()) != static_cast<ssize_t>(text.size()) ||
        fcntl(fd_, F_ADD_SEALS, F_SEAL_SHRINK | F_SEAL_GROW | F_SEAL_WRITE | F_SEAL_SEAL) != 0) {
      if (fd_ >= 0) close(fd_);
      throw launch::LaunchError("cannot hand the run's key to its processes (memfd_create)");
    }
  }
  ~KeyDescriptor() {
    if (fd_ >= 0) close(fd_);
  }
  KeyDescriptor(const KeyDescriptor&) = delete;
  KeyDescriptor& operator=(const KeyDescriptor&) = delete;

  int fd() const { return fd_; }
  std::string path() const { return "/dev/fd/" + std::to_string(fd_); }

 private:
  int fd_ = -1;
};

launch::ProcessSpec specFor(const RunPlan& plan, const std::string& name, const fs::path& programs,
                            const KeyDescriptor& key) {
  launch::ProcessSpec spec;
  spec.name = name;
  spec.argv = {(programs / ("handarm-" + name)).string()};
  // Every process loads the validated copy of the config, not the file that may have changed since,
  // and refuses a robot other than the one checked.
  if (name == "logger") {
    spec.argv.insert(spec.argv.end(), {"--output", plan.output, "--run-id", plan.run_id, "--prefix", plan.prefix,
                                       "--config", runConfigPath(plan), "--config-dir", plan.config_directory,
                                       "--robot-fingerprint", plan.robot_fingerprint});
    if (!plan.lcmlog.empty()) spec.argv.insert(spec.argv.end(), {"--lcmlog", plan.lcmlog});
  } else {
    spec.argv.insert(spec.argv.end(),
                     {runConfigPath(plan), "--config-dir", plan.config_directory, "--robot-fingerprint",
                      plan.robot_fingerprint, "--run-id", plan.run_id, "--prefix", plan.prefix});
  }
  if (key.fd() >= 0) {
    spec.argv.insert(spec.argv.end(), {"--key-file", key.path()});
    spec.inherited_descriptor = key.fd();
  }
  spec.environment = {{"LCM_DEFAULT_URL", plan.url}};
  spec.log_path = (fs::path(plan.output) / (name + ".log")).string();
  spec.heartbeat_timeout = plan.scenario.run.heartbeatTimeout();
  return spec;
}

handarm::run_control_t startMessage(const RunPlan& plan) {
  handarm::run_control_t start;
  start.utime = io::wallMicroseconds();
  start.run_id = plan.run_id;
  start.tick = 0;
  start.command = handarm::run_control_t::START;
  start.reason = "every process is ready";
  return start;
}

}  // namespace

// The programs are the ones installed next to handarm-run, never looked up on PATH nor named by the
// config: a config can choose what runs only among our own four programs.
fs::path programDirectory() {
  char path[PATH_MAX];
  const ssize_t length = readlink("/proc/self/exe", path, sizeof path - 1);
  if (length <= 0) throw launch::LaunchError("cannot find handarm-run's own directory (/proc/self/exe)");
  return fs::path(std::string(path, static_cast<size_t>(length))).parent_path();
}

RunOutcome runProcesses(const RunPlan& plan, node::RunSummary& summary, Progress& progress,
                        const std::atomic<bool>& stop) {
  const fs::path programs = programDirectory();
  const KeyDescriptor key(plan.key);
  transport::Bus bus(transport::withReceiveBuffer(plan.url, transport::kObserverReceiveBufferBytes), plan.prefix,
                     transport::Listen::kRunPort, plan.key);
  launch::ProcessManager processes;
  const auto here = [&](const std::string& name) {
    return std::find(plan.processes.begin(), plan.processes.end(), name) != plan.processes.end();
  };
  // With --only, what each process elsewhere said last and when: one heard once and then silent for the
  // heartbeat timeout has stalled or died, and one that exited with an error before the end will not finish
  // the run; nothing else here would notice, and the run would wait for it forever.
  struct Remote {
    std::chrono::steady_clock::time_point heard;
    std::string state;
    int exit_code = 0;
  };
  std::map<std::string, Remote> remotes;
  const transport::Subscription heartbeats = bus.subscribe<handarm::process_status_t>(
      [&](const handarm::process_status_t& status) {
        if (status.run_id != plan.run_id) return;
        processes.onHeartbeat(status.name);
        if (!here(status.name))
          remotes[status.name] = {std::chrono::steady_clock::now(), status.state, status.exit_code};
      },
      transport::kUnboundedQueue);
  // With --only, the processes elsewhere not heard yet; the plant first (its first state starts the ticks).
  const auto waiting = [&] {
    std::string names;
    for (auto name = processNames().rbegin(); name != processNames().rend(); ++name) {
      if (!here(*name) && remotes.count(*name) == 0) names += (names.empty() ? "" : ", ") + *name;
    }
    return names;
  };
  bool stop_announced = false;
  const transport::Subscription control = bus.subscribe<handarm::run_control_t>(
      [&](const handarm::run_control_t& message) {
        stop_announced =
            stop_announced || (message.run_id == plan.run_id && message.command == handarm::run_control_t::STOP);
      },
      transport::kUnboundedQueue);
  // What each process refused for its MAC, as it last said (the counts only grow).
  std::map<std::string, transport::Rejections> rejections;
  const transport::Subscription refused = bus.subscribe<handarm::mac_rejections_t>(
      [&](const handarm::mac_rejections_t& message) {
        if (message.run_id == plan.run_id) {
          rejections[message.name] = {message.unsigned_messages, message.forged, message.replayed};
        }
      },
      transport::kUnboundedQueue);
  const RunMonitor monitor(bus, summary);
  processes.watch(bus.fileDescriptor(), [&] { bus.handlePending(); });

  RunOutcome outcome;
  const auto note_rejections = [&] {
    bus.handlePending();
    outcome.mac_rejections = rejections;
    if (bus.rejections().total() > 0) outcome.mac_rejections["launcher"] = bus.rejections();
  };
  // In real time the plant's verdict on its loop (run.max_missed_share) and its counts of late and
  // missing steps, from its log.
  const auto note_real_time = [&] {
    if (plan.scenario.run.clock != config::ClockMode::kRealTime) return;
    const std::string log = specFor(plan, "plant", programs, key).log_path;
    for (const std::string& line : linesAfter(log, "handarm-plant: real time: ")) {
      outcome.notes.push_back("real time        " + line);
      outcome.real_time = node::findRealTimeCounts(line);
    }
  };
  const auto fail = [&](const std::string& failure) {
    progress.finish();
    outcome.failure = failure;
    processes.stopAll();
    note_real_time();
    // The plant exits 1 when its loop missed more steps than run.max_missed_share: the headline says that, not
    // only the exit code (as in process).
    if (outcome.real_time && here("plant") && processes.status("plant").exit_code == kExitFailed) {
      const node::MissedSteps missed = node::judgeMissedSteps(*outcome.real_time, plan.scenario.run.max_missed_share);
      if (missed.failed) outcome.failure = "real time: " + missed.text;
    }
    note_rejections();
    outcome.wall_seconds = progress.wallSeconds();
    return outcome;
  };
  std::vector<launch::ProcessSpec> specs;
  for (const std::string& name : plan.processes) specs.push_back(specFor(plan, name, programs, key));
  if (const auto failure = processes.startInOrder(specs)) return fail(failure->description);
  // With every process here, the plant need not wait for the others' next heartbeats. With --only the
  // others run elsewhere: the plant waits for their heartbeats instead.
  if (plan.processes.size() == processNames().size()) bus.publish(startMessage(plan));
  bus.handlePending();
  if (const std::string names = waiting(); !names.empty()) {
    std::cerr << "handarm-run: waiting for " << names << " (started elsewhere on " << plan.url << " with --run-id "
              << plan.run_id << ")" << std::endl;
  }

  // The run is over when the supervisor announced its end and every process but the logger has exited
  // with 0; the logger is stopped then (it writes what it has on SIGTERM). The supervisor exits 0 only
  // after announcing the end, so its exit is the announcement too (its STOP may still be on its way).
  // Every process ends with the run: one that exits before the end was announced (whatever its code)
  // fails the run unless the end follows within the heartbeat timeout (the plant exits after its last
  // tick, before the STOP), and so does one still running that long after the end. A failure that comes
  // while another's clean exit waits for the end is judged when the end comes or the wait is over: after
  // the end, the failure is the cause (the STOP came late); without it, the process that left early is.
  std::set<std::string> finished;
  const size_t workers = plan.processes.size() - (plan.processes.front() == "logger" ? 1 : 0);
  const auto patience = plan.scenario.run.heartbeatTimeout();
  std::string first_exit;     // the first process that exited before the end was announced
  std::string early_exit;     // the same but the plant, whose last tick comes before the end
  std::string pending_fault;  // a failure that came while early_exit waited for the end
  std::optional<std::chrono::steady_clock::time_point> first_exit_at, end_at;
  while (!(stop_announced && finished.size() == workers)) {
    if (stop) return fail("stopped by a signal");
    for (const launch::ProcessEvent& event : processes.poll(milliseconds(100))) {
      if (event.kind == launch::ProcessEvent::Kind::kReady) continue;
      const launch::ProcessStatus& status = processes.status(event.name);
      const bool clean_exit = event.kind == launch::ProcessEvent::Kind::kExited && status.exit_signal == 0 &&
                              status.exit_code == 0 && event.name != "logger";
      if (!clean_exit) {
        if (stop_announced || early_exit.empty()) return fail(event.description);
        if (pending_fault.empty()) pending_fault = event.description;
        continue;
      }
      finished.insert(event.name);
      stop_announced = stop_announced || event.name == "supervisor";
      if (stop_announced) continue;
      if (first_exit.empty()) first_exit = event.description + " before the end of the run";
      if (early_exit.empty() && event.name != "plant") early_exit = event.description + " before the end of the run";
    }
    if (stop_announced && !pending_fault.empty()) return fail(pending_fault);
    const auto now = std::chrono::steady_clock::now();
    // After the end, what the processes elsewhere do is their own launcher's to judge.
    for (auto remote = remotes.begin(); !stop_announced && remote != remotes.end(); ++remote) {
      const std::string& name = remote->first;
      if (remote->second.state != "exited" && now - remote->second.heard > patience) {
        return fail(name + " (elsewhere) stalled: no heartbeat for " + std::to_string(patience.count()) + " ms");
      }
      if (remote->second.state == "exited" && remote->second.exit_code != 0) {
        return fail(name + " (elsewhere) exited with code " + std::to_string(remote->second.exit_code) +
                    " before the end of the run");
      }
    }
    if (!first_exit.empty() && !first_exit_at) first_exit_at = now;
    if (stop_announced && !end_at) end_at = now;
    if (!stop_announced && first_exit_at && now - *first_exit_at > patience) {
      return fail(early_exit.empty() ? first_exit : early_exit);
    }
    if (end_at && now - *end_at > patience) {
      std::string running;
      for (const std::string& name : plan.processes) {
        if (name != "logger" && !finished.count(name)) running += (running.empty() ? "" : ", ") + name;
      }
      return fail(running + " still running " + std::to_string(patience.count()) + " ms after the end of the run");
    }
    progress.update(summary, waiting());
  }
  bus.handlePending();
  progress.finish();
  processes.stopAll();
  for (const launch::ProcessStatus& status : processes.statuses()) {
    if (status.name == "logger" && status.exit_signal == 0 && status.exit_code == kExitCompletedWithGaps) {
      const std::string log = specFor(plan, status.name, programs, key).log_path;
      outcome.gaps = linesAfter(log, "handarm-logger: gap: ");
      if (outcome.gaps.empty()) outcome.gaps.push_back("the logger's tables miss ticks (" + log + ")");
    } else if (status.exit_signal != 0 || status.exit_code != 0) {
      outcome.failure = status.name + " " + launch::describeExit(status.exit_code, status.exit_signal);
    }
  }
  note_real_time();
  note_rejections();
  outcome.completed = outcome.failure.empty();
  outcome.wall_seconds = progress.wallSeconds();
  return outcome;
}

}  // namespace handarm::runtime
