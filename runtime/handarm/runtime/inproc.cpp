// handarm-run --inproc: the plant, IK, supervisor and logger roles on one memq:// bus in one thread.
// The plant's wait for a command handles the bus, which runs the other roles' handlers, so the ticks
// go exactly as across processes, message by message.
#include <chrono>
#include <cmath>

#include "handarm/io/sha256.hpp"
#include "handarm/node/run_description.hpp"
#include "handarm/runtime/channel_recorder.hpp"
#include "handarm/runtime/ik_role.hpp"
#include "handarm/runtime/launcher.hpp"
#include "handarm/runtime/plant_role.hpp"
#include "handarm/runtime/run_monitor.hpp"
#include "handarm/runtime/supervisor_role.hpp"

namespace handarm::runtime {

RunOutcome runInProcess(const RunPlan& plan, node::RunSummary& summary, Progress& progress,
                        const std::atomic<bool>& stop) {
  transport::Bus bus("memq://", plan.prefix);
  // Subscribed first: it sees every message before a role answers it, as the logger process does.
  ChannelRecorder recorder(plan.output, plan.prefix, plan.run_id, plan.lcmlog);
  recorder.followRun(plan.scenario, plan.run_id);
  const transport::Subscription recording = recorder.attach(bus);
  const RunMonitor monitor(bus, summary);
  node::SupervisorNode supervisor_node(node::supervisorPart(plan.scenario), plan.run_id);
  const SupervisorRole supervisor(bus, supervisor_node,
                                  node::describeRun(plan.scenario, plan.run_id, io::sha256Hex(plan.config_text)));
  node::IkNode ik_node(node::ikPart(plan.scenario), plan.run_id);
  const IkRole ik(bus, ik_node);
  node::PlantNode plant_node(node::plantPart(plan.scenario), plan.run_id);
  const std::chrono::milliseconds reply_timeout = plan.scenario.run.replyTimeout();
  PlantRole plant(bus, plant_node, reply_timeout, 1);  // nothing is lost in memory: one attempt

  RunOutcome outcome;
  const auto keep_going = [&] {
    progress.update(summary);
    return !stop;
  };
  try {
    if (plant.run(keep_going)) {
      // The answers to the last state: the IK's status of the last tick completes the run.
      while (!supervisor.complete() && bus.handle(reply_timeout)) {
      }
      bus.handlePending();
    }
  } catch (const std::exception& e) {
    outcome.failure = e.what();
  }
  progress.finish();
  outcome.completed = supervisor.complete() && outcome.failure.empty();
  if (outcome.completed) outcome.gaps = recorder.gaps();
  if (!outcome.completed && outcome.failure.empty())
    outcome.failure = stop ? "stopped by a signal" : "the run ended early";
  outcome.wall_seconds = progress.wallSeconds();
  outcome.notes.push_back("plant commands   " + node::describe(plant_node.rejected()));
  outcome.notes.push_back("supervisor       " + node::describe(supervisor_node.rejected()));
  outcome.notes.push_back("ik inputs        " + node::describe(ik_node.rejected()));
  outcome.notes.push_back("logged tables    " + node::describe(recorder.filtered()));
  if (plant_node.realTime()) {
    outcome.real_time = plant_node.realTimeCounts();
    const node::MissedSteps missed =
        node::judgeMissedSteps(plant_node.realTimeCounts(), plan.scenario.run.max_missed_share);
    outcome.notes.push_back("real time        " + missed.text + ": " + node::describe(plant_node.realTimeCounts()) +
                            "; ik skipped " + std::to_string(ik_node.skippedTicks()) + " ticks");
    if (outcome.completed && missed.failed) {
      outcome.completed = false;
      outcome.failure = "real time: " + missed.text;
      outcome.gaps.clear();
    }
  }
  return outcome;
}

}  // namespace handarm::runtime
