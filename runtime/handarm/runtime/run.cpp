#include "handarm/runtime/run.hpp"

#include <unistd.h>

#include <chrono>
#include <functional>
#include <iostream>
#include <optional>
#include <thread>

#include "handarm/io/files.hpp"
#include "handarm/launch/exit_codes.hpp"
#include "handarm/runtime/isolation.hpp"
#include "handarm/runtime/launcher.hpp"
#include "handarm/runtime/output_folder.hpp"
#include "handarm/runtime/report.hpp"
#include "handarm/runtime/run_record.hpp"
#include "handarm/runtime/scheduling.hpp"
#include "handarm/runtime/stop_signal.hpp"
#include "handarm/runtime/view.hpp"

namespace handarm::runtime {
namespace {

// Writes run.json, the summary (also printed) and with --view view.html, each whole or not at all, and returns
// the run's exit code. The first file that cannot be written fails a run that had not failed (its record is not
// all there) and leads its failure, the headline: on a full disk "the disk is full (...)", put first since the
// logger lost what it could not write too. The files after it are said as they fail.
int recordRun(const RunPlan& plan, const RunMode& mode, const node::RunSummary& summary, RunOutcome& outcome,
              const RunTimes& times, int exit_code) {
  bool unwritten = false;
  const auto attempt = [&](const std::function<void()>& write) {
    try {
      write();
    } catch (const io::FileWriteError& e) {
      if (unwritten) {
        std::cerr << "handarm-run: " << e.what() << '\n';
        return;
      }
      unwritten = true;
      const std::string what = e.diskFull() ? "the disk is full (" + std::string(e.what()) + ")" : e.what();
      outcome.failure = outcome.failure.empty() ? what : what + "; " + outcome.failure;
      outcome.completed = false;
      if (exit_code == kExitCompleted || exit_code == kExitCompletedWithGaps) exit_code = kExitFailed;
    }
  };
  attempt([&] { writeRunRecord(plan, summary, outcome, mode.inproc ? "inproc" : "processes", times, exit_code); });
  attempt([&] { reportSummary(plan, summary, outcome); });
  if (mode.view) {
    attempt([&] {
      const std::string page = writeRunView(plan.output, plan.scenario);
      std::cout << "handarm-run: view " << page << std::endl;
    });
  }
  return exit_code;
}

// A user at a terminal who asked for the view looks at it after the run too, a lockstep run being over before
// the browser opens: the finished run stays served until Ctrl-C. A script (stdout not a terminal) is not held.
void serveFinishedRun(const ViewServer& view) {
  if (stopRequested() || isatty(STDOUT_FILENO) != 1) return;
  std::cout << "handarm-run: the run is over; its view stays on http://127.0.0.1:" << view.port() << "/ until Ctrl-C"
            << std::endl;
  while (!stopRequested()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
}

}  // namespace

node::RunSummary emptySummary(const RunPlan& plan) {
  return node::RunSummary(plan.run_id, node::messageShape(plan.scenario),
                          plan.scenario.force.enabled ? plan.scenario.force.sensor : "");
}

int executeRun(const RunPlan& plan, const RunMode& mode, node::RunSummary& summary) {
  // run.priority: in process the roles run in this thread; across processes the plant, the IK and the
  // supervisor set it themselves, and it is tried here first so that a refusal comes before anything starts.
  // run.cpus: in process the plant's CPUs (its loop is this thread's); across processes each sets its own.
  std::string scheduling;
  if (mode.inproc) {
    const std::string cpus = applyRunCpus(plan.scenario, "plant");
    scheduling = applyRunPriority(plan.scenario);
    if (!cpus.empty()) scheduling = cpus + (scheduling.empty() ? "" : "; " + scheduling);
  } else {
    checkRunPriority(plan.scenario);
  }
  if (mode.isolated && !mode.inproc) enterPrivateNetwork();
  OutputFolder output(plan);
  installStopHandlers();
  std::cout << "handarm-run: " << plan.scenario.name << " (" << plan.scenario.ticks() << " ticks of "
            << plan.scenario.controller.period << " s) " << (mode.inproc ? "in process" : "on " + plan.url)
            << ", output " << plan.output << std::endl;
  if (!scheduling.empty()) std::cout << "handarm-run: " << scheduling << std::endl;
  std::optional<ViewServer> view;
  if (mode.view) {
    view.emplace(plan.output, plan.scenario, mode.view_port);
    std::cout << "handarm-run: view on http://127.0.0.1:" << view->port() << "/" << std::endl;
  }
  Progress progress(plan);
  RunOutcome outcome;
  RunTimes times;
  times.start_wall_s = wallTimeNow();
  try {
    outcome = mode.inproc ? runInProcess(plan, summary, progress, stopRequested())
                          : runProcesses(plan, summary, progress, stopRequested());
  } catch (const std::exception&) {
    output.finish(output.ticked(summary));
    throw;
  }
  times.end_wall_s = wallTimeNow();
  int exit_code = outcome.completed ? (outcome.gaps.empty() ? kExitCompleted : kExitCompletedWithGaps)
                  : stopRequested() ? kExitStopped
                                    : kExitFailed;
  // A run that failed before its first tick leaves the folder to the previous run.
  const bool ticked = output.ticked(summary);
  output.finish(ticked);
  if (ticked) exit_code = recordRun(plan, mode, summary, outcome, times, exit_code);
  if (!outcome.completed) std::cerr << "handarm-run: " << outcome.failure << '\n';
  if (!ticked) std::cerr << "handarm-run: no tick was run: " << plan.output << " keeps the previous run's files\n";
  if (view) serveFinishedRun(*view);
  return exit_code;
}

}  // namespace handarm::runtime
