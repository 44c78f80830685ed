// The launcher's process management with real child processes (/bin/sh scripts): output prefixing
// and log files, exit statuses, readiness gates and ordered start, stalls (SIGSTOP), hung children,
// reverse-order stop, bad specs, and no child outliving a SIGKILLed launcher.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "handarm/launch/process_manager.hpp"

#include "test_files.hpp"

namespace handarm::test {
namespace {

using launch::LaunchError;
using launch::ProcessEvent;
using launch::ProcessManager;
using launch::ProcessSpec;
using launch::ProcessState;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

ProcessSpec shell(const std::string& name, const std::string& script, bool needs_heartbeat = false) {
  ProcessSpec spec;
  spec.name = name;
  spec.argv = {"/bin/sh", "-c", script};
  spec.needs_heartbeat = needs_heartbeat;
  spec.ready_timeout = 2000ms;
  spec.heartbeat_timeout = 300ms;
  spec.stop_grace = 1000ms;
  return spec;
}

// A child that sends a heartbeat (a "beat" line, which the observer below passes on) every 50 ms.
const char* const kBeating = "while :; do echo beat; sleep 0.05; done";

void beatsOnLines(ProcessManager& processes) {
  processes.setLineObserver([&processes](const std::string& name, std::string_view line) {
    if (line == "beat") processes.onHeartbeat(name);
  });
}

// Polls until an event of `kind` for `name` or `timeout`.
std::optional<ProcessEvent> waitFor(ProcessManager& processes, ProcessEvent::Kind kind, const std::string& name,
                                    std::chrono::milliseconds timeout = 3000ms) {
  const auto deadline = Clock::now() + timeout;
  while (Clock::now() < deadline) {
    for (const ProcessEvent& event : processes.poll(50ms)) {
      if (event.kind == kind && event.name == name) return event;
    }
  }
  return std::nullopt;
}

// Polls until `done()` or `timeout`.
template <class Done>
void pollUntil(ProcessManager& processes, Done done, std::chrono::milliseconds timeout = 3000ms) {
  const auto deadline = Clock::now() + timeout;
  while (!done() && Clock::now() < deadline) processes.poll(20ms);
}

// Counts the "armed" lines that the scripts below print once their trap is set.
void countArmed(ProcessManager& processes, int& armed) {
  processes.setLineObserver([&armed](const std::string&, std::string_view line) { armed += line == "armed"; });
}

TEST(ProcessManager, OutputIsPrefixedOnTheTerminalAndCopiedToTheLog) {
  std::string terminal;
  ProcessManager processes([&](std::string_view text) { terminal += text; });
  ProcessSpec spec = shell("talker", "echo hello; echo oops >&2; echo \"x=$HANDARM_X\"; printf partial");
  spec.environment = {{"HANDARM_X", "42"}};
  spec.log_path = temporaryDirectory("launch") + "/talker.log";
  processes.start(spec);
  const auto exited = waitFor(processes, ProcessEvent::Kind::kExited, "talker");
  ASSERT_TRUE(exited);
  EXPECT_EQ(exited->description, "talker exited with code 0");
  processes.stopAll();  // drains the pipes to their end
  for (const char* line : {"talker | hello\n", "talker | oops\n", "talker | x=42\n", "talker | partial\n"}) {
    EXPECT_NE(terminal.find(line), std::string::npos) << line << " missing from:\n" << terminal;
  }
  const std::string log = readFile(spec.log_path);
  for (const char* line : {"hello\n", "oops\n", "x=42\n", "partial\n"}) {
    EXPECT_NE(log.find(line), std::string::npos) << line << " missing from:\n" << log;
  }
  EXPECT_EQ(log.find("talker |"), std::string::npos);
}

TEST(ProcessManager, ADeadChildIsReportedWithItsNameAndStatus) {
  ProcessManager processes([](std::string_view) {});
  processes.start(shell("failing", "exit 3"));
  processes.start(shell("crashing", "kill -SEGV $$"));
  std::vector<std::string> exits;
  const auto deadline = Clock::now() + 3s;
  while (exits.size() < 2 && Clock::now() < deadline) {
    for (const ProcessEvent& event : processes.poll(50ms)) {
      if (event.kind == ProcessEvent::Kind::kExited) exits.push_back(event.description);
    }
  }
  std::sort(exits.begin(), exits.end());
  EXPECT_EQ(exits, (std::vector<std::string>{"crashing killed by signal 11 (Segmentation fault)",
                                             "failing exited with code 3"}));
  EXPECT_EQ(processes.status("failing").exit_code, 3);
  EXPECT_EQ(processes.status("crashing").exit_signal, SIGSEGV);
  EXPECT_FALSE(processes.anyRunning());
}

TEST(ProcessManager, OrderedStartWaitsForEachFirstHeartbeat) {
  ProcessManager processes([](std::string_view) {});
  std::vector<std::string> lines;
  processes.setLineObserver([&](const std::string& name, std::string_view line) {
    lines.push_back(name + ":" + std::string(line));
    if (line == "beat") processes.onHeartbeat(name);
  });
  // Each says "up" at once and sends its first heartbeat only after 0.3 s.
  const std::string slow_start = "echo up; sleep 0.3; " + std::string(kBeating);
  const auto start = Clock::now();
  EXPECT_FALSE(processes.startInOrder(
      {shell("a", slow_start, true), shell("b", slow_start, true), shell("c", slow_start, true)}));
  EXPECT_GE(Clock::now() - start, 900ms);
  const auto position = [&](const std::string& line) {
    return std::find(lines.begin(), lines.end(), line) - lines.begin();
  };
  EXPECT_LT(position("a:beat"), position("b:up"));
  EXPECT_LT(position("b:beat"), position("c:up"));
  for (const auto& status : processes.statuses()) EXPECT_EQ(status.state, ProcessState::kReady) << status.name;
}

TEST(ProcessManager, AChildWithoutHeartbeatFailsTheStartAndNothingAfterItStarts) {
  ProcessManager processes([](std::string_view) {});
  ProcessSpec silent = shell("silent", "sleep 30", true);
  silent.ready_timeout = 300ms;
  const auto failure = processes.startInOrder({silent, shell("never", "sleep 30")});
  ASSERT_TRUE(failure);
  EXPECT_EQ(failure->kind, ProcessEvent::Kind::kNotReady);
  EXPECT_EQ(failure->description, "silent not ready: no heartbeat within 300 ms");
  EXPECT_EQ(processes.statuses().size(), 1u);
}

TEST(ProcessManager, AChildThatDiesWhileStartingFailsTheStart) {
  ProcessManager processes([](std::string_view) {});
  const auto failure = processes.startInOrder({shell("early", "exit 4", true), shell("never", "sleep 30")});
  ASSERT_TRUE(failure);
  EXPECT_EQ(failure->kind, ProcessEvent::Kind::kExited);
  EXPECT_EQ(failure->description, "early exited with code 4");
  EXPECT_EQ(processes.statuses().size(), 1u);
}

TEST(ProcessManager, AWatchedDescriptorCanCarryTheHeartbeats) {
  ProcessManager processes([](std::string_view) {});
  int heartbeat_pipe[2];
  ASSERT_EQ(pipe(heartbeat_pipe), 0);
  processes.watch(heartbeat_pipe[0], [&] {
    char name[16] = {};
    const ssize_t got = read(heartbeat_pipe[0], name, sizeof name - 1);
    if (got > 0) processes.onHeartbeat(std::string(name, static_cast<size_t>(got)));
  });
  processes.start(shell("worker", "sleep 30", true));
  EXPECT_FALSE(waitFor(processes, ProcessEvent::Kind::kReady, "worker", 200ms));
  ASSERT_EQ(write(heartbeat_pipe[1], "worker", 6), 6);
  EXPECT_TRUE(waitFor(processes, ProcessEvent::Kind::kReady, "worker", 1000ms));
  close(heartbeat_pipe[0]);
  close(heartbeat_pipe[1]);
}

TEST(ProcessManager, ASigstoppedChildIsReportedStalledAndStillStops) {
  ProcessManager processes([](std::string_view) {});
  beatsOnLines(processes);
  ProcessSpec frozen = shell("frozen", kBeating, true);
  frozen.heartbeat_timeout = 500ms;  // ten beats: a loaded machine may delay a few
  ASSERT_FALSE(processes.startInOrder({frozen}));
  EXPECT_FALSE(waitFor(processes, ProcessEvent::Kind::kStalled, "frozen", 1000ms));  // beating: not stalled
  ASSERT_EQ(kill(processes.status("frozen").pid, SIGSTOP), 0);
  const auto stalled = waitFor(processes, ProcessEvent::Kind::kStalled, "frozen", 2000ms);
  ASSERT_TRUE(stalled);
  EXPECT_EQ(stalled->description, "frozen stalled: no heartbeat for 500 ms");
  const auto stop_start = Clock::now();
  processes.stopAll();
  EXPECT_LT(Clock::now() - stop_start, 900ms);  // SIGCONT let it act on SIGTERM within the grace
  EXPECT_EQ(processes.status("frozen").exit_signal, SIGTERM);
}

// The manager itself away longer than the heartbeat timeout (a paused launcher), and what the child
// sent meanwhile lost (a full socket buffer): its own pause is no stall of the child, which beats on.
TEST(ProcessManager, ThePausedManagersOwnSilenceIsNoStall) {
  ProcessManager processes([](std::string_view) {});
  Clock::time_point lost_until{};
  processes.setLineObserver([&](const std::string& name, std::string_view line) {
    if (line == "beat" && Clock::now() >= lost_until) processes.onHeartbeat(name);
  });
  ProcessSpec beating = shell("beating", kBeating, true);
  beating.heartbeat_timeout = 500ms;
  ASSERT_FALSE(processes.startInOrder({beating}));
  EXPECT_FALSE(waitFor(processes, ProcessEvent::Kind::kStalled, "beating", 300ms));
  std::this_thread::sleep_for(1000ms);  // no poll: the manager hears nothing
  lost_until = Clock::now() + 20ms;     // the beats of the pause are lost
  EXPECT_FALSE(waitFor(processes, ProcessEvent::Kind::kStalled, "beating", 1000ms));
  ASSERT_EQ(kill(processes.status("beating").pid, SIGSTOP), 0);  // and a real stall is still seen
  EXPECT_TRUE(waitFor(processes, ProcessEvent::Kind::kStalled, "beating", 2000ms));
  processes.stopAll();
}

TEST(ProcessManager, AChildThatIgnoresSigtermIsKilledAfterTheGrace) {
  ProcessManager processes([](std::string_view) {});
  int armed = 0;
  countArmed(processes, armed);
  ProcessSpec stubborn = shell("stubborn", "trap '' TERM; echo armed; while :; do sleep 0.05; done");
  stubborn.stop_grace = 400ms;
  processes.start(stubborn);
  pollUntil(processes, [&] { return armed == 1; });
  const auto stop_start = Clock::now();
  processes.stopAll();
  const auto took = Clock::now() - stop_start;
  EXPECT_GE(took, 400ms);
  EXPECT_LT(took, 1500ms);
  EXPECT_EQ(processes.status("stubborn").exit_signal, SIGKILL);
}

TEST(ProcessManager, StopGoesInReverseStartOrder) {
  ProcessManager processes([](std::string_view) {});
  std::vector<std::string> stopped;
  int armed = 0;
  processes.setLineObserver([&](const std::string& name, std::string_view line) {
    if (line == "stopping") stopped.push_back(name);
    armed += line == "armed";
  });
  const std::string polite = "trap 'echo stopping; exit 0' TERM; echo armed; while :; do sleep 0.05; done";
  for (const char* name : {"first", "second", "third"}) processes.start(shell(name, polite));
  pollUntil(processes, [&] { return armed == 3; });
  processes.stopAll();
  EXPECT_EQ(stopped, (std::vector<std::string>{"third", "second", "first"}));
  for (const auto& status : processes.statuses()) {
    EXPECT_EQ(status.state, ProcessState::kExited);
    EXPECT_EQ(status.exit_code, 0) << status.name;
  }
}

void expectLaunchError(const ProcessSpec& spec, const std::string& expected) {
  ProcessManager processes([](std::string_view) {});
  processes.start(shell("taken", "sleep 30"));
  try {
    processes.start(spec);
    ADD_FAILURE() << "no LaunchError for " << spec.name;
  } catch (const LaunchError& e) {
    EXPECT_EQ(std::string(e.what()), expected);
  }
}

TEST(ProcessManager, BadSpecsAreReportedByName) {
  expectLaunchError(shell("two words", "true"), "process name 'two words' must be letters, digits, '_' or '-'");
  expectLaunchError(shell("", "true"), "process name '' must be letters, digits, '_' or '-'");
  expectLaunchError(shell("taken", "true"), "process name 'taken' is used twice");
  ProcessSpec empty;
  empty.name = "empty";
  expectLaunchError(empty, "empty: no program to run (empty argv)");
  ProcessSpec missing = shell("missing", "");
  missing.argv = {"handarm-no-such-program"};
  expectLaunchError(missing, "missing: program 'handarm-no-such-program' not found on PATH");
  const std::string directory = temporaryDirectory("launch");
  const std::string text = directory + "/text";
  std::ofstream(text) << "just text\n";
  chmod(text.c_str(), 0644);
  ProcessSpec not_executable = shell("text", "");
  not_executable.argv = {text};
  expectLaunchError(not_executable, "text: cannot execute '" + text + "': Permission denied");
  const std::string bogus = directory + "/bogus";
  {
    std::ofstream(bogus) << "\x7f"
                         << "ELF not really";
  }
  chmod(bogus.c_str(), 0755);
  ProcessSpec bad_format = shell("bogus", "");
  bad_format.argv = {bogus};
  expectLaunchError(bad_format, "bogus: cannot execute '" + bogus + "': Exec format error");
  ProcessSpec bad_log = shell("logless", "true");
  bad_log.log_path = "/nonexistent-dir/logless.log";
  expectLaunchError(bad_log, "logless: cannot create '/nonexistent-dir/logless.log': No such file or directory");
}

TEST(ProcessManager, NoChildOutlivesAKilledLauncher) {
  // The test process adopts the orphans (subreaper), so that it can see them die and reap them.
  ASSERT_EQ(prctl(PR_SET_CHILD_SUBREAPER, 1), 0);
  int pid_pipe[2];
  ASSERT_EQ(pipe(pid_pipe), 0);
  const pid_t launcher = fork();
  ASSERT_GE(launcher, 0);
  if (launcher == 0) {
    ProcessManager processes([](std::string_view) {});
    for (const char* name : {"plant", "ik", "logger"}) {
      ProcessSpec spec;
      spec.name = name;
      spec.argv = {"/bin/sleep", "1000"};
      spec.needs_heartbeat = false;
      processes.start(spec);
    }
    for (const auto& status : processes.statuses()) {
      if (write(pid_pipe[1], &status.pid, sizeof status.pid) != sizeof status.pid) _exit(1);
    }
    pause();
    _exit(0);
  }
  std::vector<pid_t> children(3);
  for (pid_t& child : children) ASSERT_EQ(read(pid_pipe[0], &child, sizeof child), static_cast<ssize_t>(sizeof child));
  for (pid_t child : children) EXPECT_EQ(kill(child, 0), 0);
  ASSERT_EQ(kill(launcher, SIGKILL), 0);
  ASSERT_EQ(waitpid(launcher, nullptr, 0), launcher);
  const auto deadline = Clock::now() + 1s;
  for (pid_t child : children) {
    int status = 0;
    pid_t reaped = 0;
    while ((reaped = waitpid(child, &status, WNOHANG)) == 0 && Clock::now() < deadline) usleep(5000);
    ASSERT_EQ(reaped, child) << "child " << child << " outlived its launcher by 1 s";
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
  }
  prctl(PR_SET_CHILD_SUBREAPER, 0);
  close(pid_pipe[0]);
  close(pid_pipe[1]);
}

}  // namespace
}  // namespace handarm::test
