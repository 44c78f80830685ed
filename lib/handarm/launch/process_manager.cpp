#include "handarm/launch/process_manager.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <map>
#include <utility>

#include "handarm/io/csv.hpp"

extern char** environ;

namespace handarm::launch {

namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

// The longest wait of one poll(2): heartbeat deadlines are checked at least this often.
constexpr milliseconds kSlice{50};

std::string errnoText(int error) { return std::strerror(error); }

// argv[0] as the path to exec: as given if it holds a '/', else the first executable match on PATH.
std::string resolveProgram(const std::string& name, const std::string& program) {
  if (program.find('/') != std::string::npos) {
    if (access(program.c_str(), X_OK) != 0) {
      throw LaunchError(name + ": cannot execute '" + program + "': " + errnoText(errno));
    }
    return program;
  }
  const char* path = std::getenv("PATH");
  std::string_view directories = path != nullptr ? path : "/usr/local/bin:/usr/bin:/bin";
  while (true) {
    const size_t colon = directories.find(':');
    const std::string directory(directories.substr(0, colon));
    const std::string candidate = (directory.empty() ? "." : directory) + "/" + program;
    struct stat info {};
    if (stat(candidate.c_str(), &info) == 0 && S_ISREG(info.st_mode) && access(candidate.c_str(), X_OK) == 0) {
      return candidate;
    }
    if (colon == std::string_view::npos) break;
    directories.remove_prefix(colon + 1);
  }
  throw LaunchError(name + ": program '" + program + "' not found on PATH");
}

std::vector<std::string> childEnvironment(const std::vector<std::pair<std::string, std::string>>& overrides) {
  std::map<std::string, std::string> variables;
  for (char** entry = environ; *entry != nullptr; ++entry) {
    const std::string_view text(*entry);
    const size_t equals = text.find('=');
    if (equals == std::string_view::npos) continue;
    variables[std::string(text.substr(0, equals))] = std::string(text.substr(equals + 1));
  }
  for (const auto& [key, value] : overrides) variables[key] = value;
  std::vector<std::string> environment;
  for (const auto& [key, value] : variables) environment.push_back(key + "=" + value);
  return environment;
}

std::vector<char*> pointers(std::vector<std::string>& strings) {
  std::vector<char*> result;
  for (std::string& text : strings) result.push_back(text.data());
  result.push_back(nullptr);
  return result;
}

bool validName(const std::string& name) {
  return !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
}

void closeFd(int& fd) {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

// Closes its descriptor when it goes out of scope (the error paths of start()).
class UniqueFd {
 public:
  explicit UniqueFd(int fd = -1) : fd_(fd) {}
  UniqueFd(UniqueFd&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
  UniqueFd& operator=(UniqueFd&&) = delete;
  ~UniqueFd() { reset(); }
  int get() const { return fd_; }
  int release() { return std::exchange(fd_, -1); }
  void reset() { closeFd(fd_); }

 private:
  int fd_;
};

struct Pipe {
  UniqueFd read;
  UniqueFd write;
};

Pipe makePipe(const std::string& name) {
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) throw LaunchError(name + ": pipe: " + errnoText(errno));
  return {UniqueFd(fds[0]), UniqueFd(fds[1])};
}

// In the child between fork and exec: only async-signal-safe calls (the launcher has LCM's threads).
[[noreturn]] void execChild(const char* program, char* const* argv, char* const* envp, int null_fd, int out_fd,
                            int err_fd, int error_pipe, int inherited_fd, pid_t launcher) {
  setpgid(0, 0);
  prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (getppid() != launcher) _exit(127);  // the launcher died before prctl took effect
  struct sigaction default_action {};
  default_action.sa_handler = SIG_DFL;
  for (int signal_number = 1; signal_number < NSIG; ++signal_number) {
    sigaction(signal_number, &default_action, nullptr);  // ignored signals would stay ignored across exec
  }
  sigset_t none;
  sigemptyset(&none);
  sigprocmask(SIG_SETMASK, &none, nullptr);
  dup2(null_fd, STDIN_FILENO);
  dup2(out_fd, STDOUT_FILENO);
  dup2(err_fd, STDERR_FILENO);
  close_range(3, ~0U, CLOSE_RANGE_CLOEXEC);  // no launcher descriptor (LCM sockets, other pipes) leaks
  if (inherited_fd >= 0) fcntl(inherited_fd, F_SETFD, 0);
  execve(program, argv, envp);
  const int error = errno;
  ssize_t ignored = write(error_pipe, &error, sizeof error);
  (void)ignored;
  _exit(127);
}

}  // namespace

std::string describeExit(int exit_code, int exit_signal) {
  if (exit_signal != 0) {
    return "killed by signal " + std::to_string(exit_signal) + " (" + strsignal(exit_signal) + ")";
  }
  return "exited with code " + std::to_string(exit_code);
}

struct ProcessManager::Child {
  ProcessSpec spec;
  ProcessStatus status;
  int pidfd = -1;
  int streams[2] = {-1, -1};  // read ends of the child's stdout and stderr
  std::string partial_line[2];
  std::unique_ptr<io::FileLineSink> log;
  Clock::time_point started;
  Clock::time_point last_heartbeat;
  bool not_ready_reported = false;

  bool exited() const { return status.state == ProcessState::kExited; }

  ~Child() {
    closeFd(pidfd);
    closeFd(streams[0]);
    closeFd(streams[1]);
  }
};

ProcessManager::ProcessManager(TerminalSink terminal) : terminal_(std::move(terminal)) {
  if (!terminal_) {
    terminal_ = [](std::string_view text) {
      while (!text.empty()) {
        const ssize_t written = ::write(STDOUT_FILENO, text.data(), text.size());
        if (written <= 0 && errno != EINTR) return;  // a closed terminal must not stop the run
        if (written > 0) text.remove_prefix(static_cast<size_t>(written));
      }
    };
  }
}

ProcessManager::~ProcessManager() { stopAll(); }

void ProcessManager::start(const ProcessSpec& spec) {
  if (!validName(spec.name)) {
    throw LaunchError("process name '" + spec.name + "' must be letters, digits, '_' or '-'");
  }
  for (const auto& existing : children_) {
    if (existing->spec.name == spec.name) throw LaunchError("process name '" + spec.name + "' is used twice");
  }
  if (spec.argv.empty()) throw LaunchError(spec.name + ": no program to run (empty argv)");

  auto child = std::make_unique<Child>();
  child->spec = spec;
  child->status.name = spec.name;
  std::string program = resolveProgram(spec.name, spec.argv[0]);
  if (!spec.log_path.empty()) {
    try {
      child->log = std::make_unique<io::FileLineSink>(spec.log_path);
    } catch (const io::IoError& error) {
      throw LaunchError(spec.name + ": " + error.what());
    }
  }
  std::vector<std::string> arguments = spec.argv;
  std::vector<std::string> environment = childEnvironment(spec.environment);
  const std::vector<char*> argv = pointers(arguments);
  const std::vector<char*> envp = pointers(environment);

  Pipe out = makePipe(spec.name);
  Pipe err = makePipe(spec.name);
  Pipe exec_errors = makePipe(spec.name);
  UniqueFd null_input(::open("/dev/null", O_RDONLY | O_CLOEXEC));
  if (null_input.get() < 0) throw LaunchError(spec.name + ": /dev/null: " + errnoText(errno));
  const pid_t launcher = getpid();
  const pid_t pid = fork();
  if (pid == 0) {
    execChild(program.c_str(), argv.data(), envp.data(), null_input.get(), out.write.get(), err.write.get(),
              exec_errors.write.get(), spec.inherited_descriptor, launcher);
  }
  if (pid < 0) throw LaunchError(spec.name + ": fork: " + errnoText(errno));
  setpgid(pid, pid);  // also here, so that a stop right after start already finds the group
  out.write.reset();
  err.write.reset();
  exec_errors.write.reset();

  // exec closes the error pipe on success; otherwise the child writes errno into it.
  int exec_error = 0;
  ssize_t got;
  do {
    got = ::read(exec_errors.read.get(), &exec_error, sizeof exec_error);
  } while (got < 0 && errno == EINTR);
  if (got == sizeof exec_error) {
    waitpid(pid, nullptr, 0);
    throw LaunchError(spec.name + ": cannot execute '" + program + "': " + errnoText(exec_error));
  }

  child->status.pid = pid;
  // Readable when the child exits: no SIGCHLD handler needed. (The syscall itself: glibc 2.36's
  // <sys/pidfd.h> lacks extern "C".)
  child->pidfd = static_cast<int>(syscall(SYS_pidfd_open, pid, 0));
  if (child->pidfd < 0) {
    const int error = errno;
    killpg(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
    throw LaunchError(spec.name + ": pidfd_open: " + errnoText(error));
  }
  child->streams[0] = out.read.release();
  child->streams[1] = err.read.release();
  for (int fd : child->streams) fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
  child->started = Clock::now();
  child->last_heartbeat = child->started;
  if (!spec.needs_heartbeat) {
    child->status.state = ProcessState::kReady;
    pending_.push_back({ProcessEvent::Kind::kReady, spec.name, spec.name + " is running"});
  }
  children_.push_back(std::move(child));
}

std::optional<ProcessEvent> ProcessManager::startInOrder(const std::vector<ProcessSpec>& specs) {
  for (const ProcessSpec& spec : specs) {
    start(spec);
    const Child& started = child(spec.name);
    // Leaves kStarting only by a heartbeat (kReady) or an exit, whose event ends the start; a child
    // that stays silent ends it with kNotReady.
    while (started.status.state == ProcessState::kStarting) {
      for (ProcessEvent& event : poll(milliseconds(50))) {
        if (event.kind != ProcessEvent::Kind::kReady) return std::move(event);
      }
    }
  }
  return std::nullopt;
}

void ProcessManager::onHeartbeat(const std::string& name) {
  for (auto& c : children_) {
    if (c->spec.name != name || c->exited() || c->status.state == ProcessState::kStopping) continue;
    c->last_heartbeat = Clock::now();
    if (c->status.state == ProcessState::kStarting) {
      pending_.push_back({ProcessEvent::Kind::kReady, name, name + " is ready"});
    }
    c->status.state = ProcessState::kReady;
  }
}

void ProcessManager::watch(int fd, std::function<void()> on_readable) {
  watched_.emplace_back(fd, std::move(on_readable));
}

std::vector<ProcessEvent> ProcessManager::poll(milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  do {
    // Short slices, so that heartbeat deadlines are checked even while nothing arrives.
    const auto left = std::chrono::ceil<milliseconds>(deadline - Clock::now());
    serviceOnce(std::clamp(left, milliseconds(0), kSlice));
    checkHeartbeats();
  } while (pending_.empty() && Clock::now() < deadline);
  std::vector<ProcessEvent> events;
  events.swap(pending_);
  return events;
}

void ProcessManager::serviceOnce(milliseconds timeout) {
  struct Target {
    Child* child;
    int stream;  // 0, 1: output streams; 2: the pidfd; -1: a watched descriptor
    size_t watched;
  };
  std::vector<pollfd> fds;
  std::vector<Target> targets;
  for (auto& c : children_) {
    for (int stream = 0; stream < 2; ++stream) {
      if (c->streams[stream] < 0) continue;
      fds.push_back({c->streams[stream], POLLIN, 0});
      targets.push_back({c.get(), stream, 0});
    }
    if (!c->exited() && c->pidfd >= 0) {
      fds.push_back({c->pidfd, POLLIN, 0});
      targets.push_back({c.get(), 2, 0});
    }
  }
  for (size_t i = 0; i < watched_.size(); ++i) {
    fds.push_back({watched_[i].first, POLLIN, 0});
    targets.push_back({nullptr, -1, i});
  }
  const int ready = ::poll(fds.data(), fds.size(), static_cast<int>(timeout.count()));
  if (ready <= 0) return;  // timeout, or EINTR: the caller's loop comes back
  // The watched descriptors first, and all of them when a child exited: what a child sent before its exit
  // (the supervisor's end of the run) is read before its exit is reported.
  bool exited = false;
  for (size_t i = 0; i < fds.size(); ++i) exited = exited || (fds[i].revents != 0 && targets[i].stream == 2);
  for (size_t i = 0; i < fds.size(); ++i) {
    if (targets[i].child == nullptr && (fds[i].revents != 0 || exited)) watched_[targets[i].watched].second();
  }
  for (size_t i = 0; i < fds.size(); ++i) {
    if (fds[i].revents == 0) continue;
    const Target& target = targets[i];
    if (target.child == nullptr) continue;
    if (target.stream < 2) {
      readOutput(*target.child, target.stream);
    } else {
      reap(*target.child);
    }
  }
}

void ProcessManager::readOutput(Child& c, int stream) {
  char buffer[65536];
  const ssize_t got = ::read(c.streams[stream], buffer, sizeof buffer);
  if (got < 0 && (errno == EAGAIN || errno == EINTR)) return;
  std::string& partial = c.partial_line[stream];
  if (got <= 0) {  // end of file: the last line may lack its '\n'
    if (!partial.empty()) partial += '\n';
    closeFd(c.streams[stream]);
  } else {
    partial.append(buffer, static_cast<size_t>(got));
  }
  size_t begin = 0;
  for (size_t end; (end = partial.find('\n', begin)) != std::string::npos; begin = end + 1) {
    const std::string_view line(partial.data() + begin, end - begin);
    terminal_(c.spec.name + " | " + std::string(line) + "\n");
    if (c.log) {
      try {
        c.log->writeLine(std::string_view(partial.data() + begin, end - begin + 1));
      } catch (const io::IoError& e) {
        // A full disk must not stop the management: the terminal still gets every line.
        terminal_(c.spec.name + " | (" + e.what() + "; its log file ends here)\n");
        c.log.reset();
      }
    }
    if (line_observer_) line_observer_(c.spec.name, line);
  }
  partial.erase(0, begin);
}

void ProcessManager::reap(Child& c) {
  int status = 0;
  const pid_t result = waitpid(c.status.pid, &status, WNOHANG);
  if (result != c.status.pid) return;
  const bool was_stopping = c.status.state == ProcessState::kStopping;
  c.status.state = ProcessState::kExited;
  if (WIFSIGNALED(status)) {
    c.status.exit_signal = WTERMSIG(status);
  } else {
    c.status.exit_code = WEXITSTATUS(status);
  }
  closeFd(c.pidfd);
  if (!was_stopping) {  // an exit during stopAll() is what was asked for, not news
    pending_.push_back({ProcessEvent::Kind::kExited, c.spec.name,
                        c.spec.name + " " + describeExit(c.status.exit_code, c.status.exit_signal)});
  }
}

void ProcessManager::checkHeartbeats() {
  const auto now = Clock::now();
  // While this process did not run (SIGSTOPped, starved by a busy machine, or the caller away from
  // poll()) it heard nothing, and what came meanwhile may be lost (a full socket buffer): its own pause
  // is no child's silence, so the deadlines skip the time beyond one slice.
  if (last_check_) {
    const auto pause = now - *last_check_ - kSlice;
    if (pause > Clock::duration::zero()) {
      for (auto& c : children_) {
        c->started += pause;
        c->last_heartbeat += pause;
      }
    }
  }
  last_check_ = now;
  for (auto& c : children_) {
    if (!c->spec.needs_heartbeat) continue;
    if (c->status.state == ProcessState::kStarting && !c->not_ready_reported &&
        now - c->started > c->spec.ready_timeout) {
      c->not_ready_reported = true;
      pending_.push_back(
          {ProcessEvent::Kind::kNotReady, c->spec.name,
           c->spec.name + " not ready: no heartbeat within " + std::to_string(c->spec.ready_timeout.count()) + " ms"});
    } else if (c->status.state == ProcessState::kReady && now - c->last_heartbeat > c->spec.heartbeat_timeout) {
      c->status.state = ProcessState::kStalled;
      pending_.push_back(
          {ProcessEvent::Kind::kStalled, c->spec.name,
           c->spec.name + " stalled: no heartbeat for " + std::to_string(c->spec.heartbeat_timeout.count()) + " ms"});
    }
  }
}

void ProcessManager::stop(Child& c) {
  const pid_t group = c.status.pid;
  if (!c.exited()) {
    c.status.state = ProcessState::kStopping;
    killpg(group, SIGTERM);
    killpg(group, SIGCONT);  // a SIGSTOPped child can only act on SIGTERM once it runs again
    const auto grace_end = Clock::now() + c.spec.stop_grace;
    while (!c.exited() && Clock::now() < grace_end) {
      const auto left = std::chrono::ceil<milliseconds>(grace_end - Clock::now());
      serviceOnce(std::clamp(left, milliseconds(0), milliseconds(50)));
    }
    while (!c.exited()) {
      killpg(group, SIGKILL);
      serviceOnce(milliseconds(50));
    }
  }
  killpg(group, SIGKILL);  // whatever the child left behind in its group
}

void ProcessManager::stopAll() {
  for (auto it = children_.rbegin(); it != children_.rend(); ++it) stop(**it);
  // Drain what the children wrote before they exited (their pipes are at end of file now, unless a
  // grandchild outside the group still holds them).
  for (int round = 0; round < 20; ++round) {
    const bool open = std::any_of(children_.begin(), children_.end(),
                                  [](const auto& c) { return c->streams[0] >= 0 || c->streams[1] >= 0; });
    if (!open) break;
    serviceOnce(milliseconds(10));
  }
  pending_.clear();
}

std::vector<ProcessStatus> ProcessManager::statuses() const {
  std::vector<ProcessStatus> result;
  for (const auto& c : children_) result.push_back(c->status);
  return result;
}

ProcessManager::Child& ProcessManager::child(const std::string& name) const {
  for (const auto& c : children_) {
    if (c->spec.name == name) return *c;
  }
  throw LaunchError("no process named '" + name + "'");
}

const ProcessStatus& ProcessManager::status(const std::string& name) const { return child(name).status; }

bool ProcessManager::anyRunning() const {
  return std::any_of(children_.begin(), children_.end(), [](const auto& c) { return !c->exited(); });
}

}  // namespace handarm::launch
