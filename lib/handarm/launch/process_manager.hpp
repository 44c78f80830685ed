// The launcher's process management, as libbot's procman and Drake's lcm tools do it:
// - each child is fork/exec'd into its own process group with PR_SET_PDEATHSIG(SIGKILL), so no child
//   outlives the launcher, however the launcher dies;
// - its stdout and stderr go to the terminal line by line prefixed with its name ("ik | ...") and to
//   its own log file;
// - ordered start with readiness gates: a child is ready when its first heartbeat arrives (the app
//   calls onHeartbeat() for every status message it receives), not after a sleep;
// - detection of a child's death (name and exit status) and of a stalled child (no heartbeat for
//   heartbeat_timeout: hung, or SIGSTOPped), counted only while the manager watches (a pause of
//   the launcher itself is no child's silence);
// - stop in reverse start order: SIGTERM (and SIGCONT) to the group, a grace period, then SIGKILL.
//
//   ProcessManager processes;
//   processes.watch(bus.fileDescriptor(), [&] { bus.handlePending(); });  // heartbeats -> onHeartbeat
//   if (auto failure = processes.startInOrder(specs)) { ...failure->description... }
//   while (!done) for (const ProcessEvent& event : processes.poll(100ms)) { ... }
//   processes.stopAll();
//
// Single-threaded: call everything from one thread.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace handarm::launch {

// A process that cannot be started (bad name, program not found, exec failure).
class LaunchError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ProcessSpec {
  std::string name;                                              // the terminal prefix; letters, digits, '_' and '-'
  std::vector<std::string> argv;                                 // argv[0]: a path, or a program looked up on PATH
  std::vector<std::pair<std::string, std::string>> environment;  // set on top of the launcher's
  std::string log_path;                                          // a copy of its stdout and stderr; "" for none
  bool needs_heartbeat = true;                                   // false: ready as soon as it runs, never stalled
  std::chrono::milliseconds ready_timeout{5000};                 // the first heartbeat must come this soon
  std::chrono::milliseconds heartbeat_timeout{3000};             // a ready child silent this long has stalled
  std::chrono::milliseconds stop_grace{2000};                    // between SIGTERM and SIGKILL
  // A descriptor of the launcher that the child gets open at the same number (its others are closed):
  // a secret handed over without a command line or a file (the child opens /dev/fd/N). -1: none.
  int inherited_descriptor = -1;
};

enum class ProcessState { kStarting, kReady, kStalled, kStopping, kExited };

struct ProcessEvent {
  enum class Kind { kReady, kExited, kStalled, kNotReady };
  Kind kind;
  std::string name;
  std::string description;  // e.g. "ik exited with code 3", "plant stalled: no heartbeat for 3000 ms"
};

struct ProcessStatus {
  std::string name;
  pid_t pid = -1;
  ProcessState state = ProcessState::kStarting;
  int exit_code = -1;   // when exited normally
  int exit_signal = 0;  // when killed by a signal
};

class ProcessManager {
 public:
  // Where the children's prefixed lines go; by default the launcher's stdout.
  using TerminalSink = std::function<void(std::string_view text)>;
  // Sees every complete line of every child (e.g. to take a line as a heartbeat in a test).
  using LineObserver = std::function<void(const std::string& name, std::string_view line)>;

  explicit ProcessManager(TerminalSink terminal = {});
  ~ProcessManager();  // stops whatever still runs
  ProcessManager(const ProcessManager&) = delete;
  ProcessManager& operator=(const ProcessManager&) = delete;

  // Starts one child. Throws LaunchError naming the process and the reason if the name is bad or
  // taken, argv is empty, the program is not found, or exec fails.
  void start(const ProcessSpec& spec);

  // Starts each in turn, waiting for each to be ready before the next. Returns the first failure
  // (a child exited or was not ready in time); nothing more is started after it.
  std::optional<ProcessEvent> startInOrder(const std::vector<ProcessSpec>& specs);

  // The readiness and liveness hook: `name` just sent a heartbeat. Unknown names are ignored (the
  // heartbeats of processes another launcher runs).
  void onHeartbeat(const std::string& name);

  void setLineObserver(LineObserver observer) { line_observer_ = std::move(observer); }

  // Also waits on `fd` in poll(); `on_readable` runs when it is readable (the LCM bus).
  void watch(int fd, std::function<void()> on_readable);

  // Waits up to `timeout` for output, exits, heartbeats and stalls, and returns what happened.
  std::vector<ProcessEvent> poll(std::chrono::milliseconds timeout);

  // Stops every child still running, last started first. Returns once all have exited; their exits
  // are no events (statuses() has them).
  void stopAll();

  std::vector<ProcessStatus> statuses() const;
  const ProcessStatus& status(const std::string& name) const;  // throws LaunchError for an unknown name
  bool anyRunning() const;

 private:
  struct Child;
  Child& child(const std::string& name) const;
  void serviceOnce(std::chrono::milliseconds timeout);  // one poll(2) over every descriptor
  void checkHeartbeats();
  void reap(Child& child);
  void readOutput(Child& child, int stream);
  void stop(Child& child);

  TerminalSink terminal_;
  LineObserver line_observer_;
  std::vector<std::unique_ptr<Child>> children_;  // in start order
  std::vector<std::pair<int, std::function<void()>>> watched_;
  std::vector<ProcessEvent> pending_;                                // what happened since the last poll()
  std::optional<std::chrono::steady_clock::time_point> last_check_;  // of the heartbeat deadlines
};

// "exited with code 3", "killed by signal 9 (Killed)".
std::string describeExit(int exit_code, int exit_signal);

}  // namespace handarm::launch
