#include "handarm/runtime/report.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "handarm/io/files.hpp"

namespace handarm::runtime {
namespace {

std::string fixed(double value, int digits) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", digits, value);
  return text;
}

// The IK's tracking error is the task's translational size (ik::Task::positionError), in mm.
std::string trackingError(const RunPlan& plan, double value) {
  const std::string what = plan.scenario.task.kind == config::TaskKind::kPose ? " (position)"
                           : plan.scenario.task.kind == config::TaskKind::kWholeHand
                               ? " (object position and distances)"
                               : "";
  return fixed(value * 1e3, 3) + " mm" + what;
}

}  // namespace

std::string authentication(const RunPlan& plan, const RunOutcome& outcome) {
  if (!plan.scenario.run.authenticate) {
    return "off (run.authenticate: false): any process that could send to the run's ports could write its tables";
  }
  if (!plan.key) return "not needed (in process)";
  std::string refused;
  for (const auto& [name, rejections] : outcome.mac_rejections) {
    refused += (refused.empty() ? "" : "; ") + name + " " + transport::describe(rejections);
  }
  return "every message signed with the run's key; refused for their MAC: " + (refused.empty() ? "none" : refused);
}

Progress::Progress(const RunPlan& plan)
    : period_(plan.scenario.controller.period),
      duration_(plan.scenario.run.duration),
      terminal_(isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

double Progress::wallSeconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Progress::update(const node::RunSummary& summary, const std::string& waiting) {
  const auto now = std::chrono::steady_clock::now();
  if (!terminal_ || now - last_draw_ < std::chrono::milliseconds(200)) return;
  last_draw_ = now;
  drawn_ = true;
  if (!waiting.empty()) {
    std::cerr << "\rhandarm-run: waiting for " << waiting << std::flush;  // shorter than the time line after it
    return;
  }
  const double simulated = static_cast<double>(std::max<int64_t>(summary.lastTickSeen(), 0)) * period_;
  const double wall = wallSeconds();
  std::cerr << "\rhandarm-run: t = " << fixed(simulated, 2) << " / " << fixed(duration_, 2) << " s, "
            << fixed(wall > 0 ? simulated / wall : 0.0, 1) << "x real time   " << std::flush;
}

void Progress::finish() {
  if (drawn_) std::cerr << '\n';
  drawn_ = false;
}

std::string summaryText(const RunPlan& plan, const node::RunSummary& summary, const RunOutcome& outcome,
                        const std::vector<std::string>& files) {
  std::ostringstream text;
  const double simulated =
      static_cast<double>(std::max<int64_t>(summary.lastTickSeen(), 0)) * plan.scenario.controller.period;
  text << "run " << plan.scenario.name << " (run id " << plan.run_id << "): "
       << (!outcome.completed     ? "FAILED: " + outcome.failure
           : outcome.gaps.empty() ? std::string("completed")
                                  : "completed with gaps")
       << '\n';
  text << "  ticks            " << summary.ticks() << " of " << plan.scenario.ticks() + 1 << " (" << fixed(simulated, 3)
       << " s simulated) in " << fixed(outcome.wall_seconds, 2) << " s wall";
  if (outcome.wall_seconds > 0) text << ", " << fixed(simulated / outcome.wall_seconds, 1) << "x real time";
  text << '\n';
  text << "  tracking error   max " << trackingError(plan, summary.maxTrackingError()) << ", RMS "
       << trackingError(plan, summary.rmsTrackingError()) << '\n';
  if (const auto force_error = summary.finalForceError()) {
    text << "  force error      " << fixed(*force_error, 3) << " N at the last tick\n";
  }
  text << "  schedule         ";
  if (summary.switches().empty()) text << "no switch";
  for (size_t i = 0; i < summary.switches().size(); ++i) {
    text << (i ? ", " : "") << "to " << summary.switches()[i].to << " at " << fixed(summary.switches()[i].time, 3)
         << " s";
  }
  text << '\n';
  text << "  dropped inputs   ik " << summary.ikDroppedMessages() << '\n';
  if (plan.scenario.run.receive_loss > 0) {
    text << "  receive loss     " << fixed(plan.scenario.run.receive_loss * 100, 1)
         << " % of the loop's received messages dropped on purpose (run.receive_loss)\n";
  }
  const node::RunSummary::LoopLatency latency = summary.loopLatency();
  text << "  loop latency     state -> command p50 " << fixed(latency.p50_us, 0) << " us, p99 "
       << fixed(latency.p99_us, 0) << " us, max " << fixed(latency.max_us, 0) << " us (" << latency.samples
       << " ticks); " << latency.unanswered << " states unanswered before the next\n";
  text << "  authentication   " << authentication(plan, outcome) << '\n';
  for (const std::string& gap : outcome.gaps) text << "  gap              " << gap << '\n';
  for (const std::string& note : outcome.notes) text << "  " << note << '\n';
  text << "  files            " << plan.output << '/';
  for (const std::string& file : files) text << ' ' << std::filesystem::path(file).filename().string();
  text << '\n';
  return text.str();
}

void reportSummary(const RunPlan& plan, const node::RunSummary& summary, const RunOutcome& outcome) {
  const std::string path = (std::filesystem::path(plan.output) / "summary.txt").string();
  std::vector<std::string> files = outputFiles(plan);
  if (std::find(files.begin(), files.end(), path) == files.end()) files.push_back(path);
  std::sort(files.begin(), files.end());
  const std::string text = summaryText(plan, summary, outcome, files);
  std::cout << text << std::flush;
  io::writeFileWhole(path, text);
}

}  // namespace handarm::runtime
