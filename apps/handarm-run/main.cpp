// handarm-run: one YAML file describes a run; this starts the memo's processor split (logger,
// supervisor, IK, plant) as separate processes talking LCM, runs the scenario to its end and leaves
// CSV files (one per channel) and a summary in the output folder.
//
//   handarm-run CONFIG [--inproc] [--only NAMES] [--lcm-url URL] [--allow-network] [--run-id ID]
//                      [--output DIR] [--lcmlog] [--isolated]
//   handarm-run check CONFIG          validate only
//   handarm-run spy CONFIG            lcm-spy on the URL of CONFIG's (running) run
//   handarm-run replay LOG.lcmlog     an .lcmlog back into CSV files
//
// Exit codes: 0 the run completed, 1 it failed (the failing process and its exit status are printed),
// 2 bad input or the output folder in use by another run (nothing started), 3 it completed with gaps
// (every process finished, but a table misses ticks: the summary names them), 130 stopped by SIGINT or
// SIGTERM.
#include <iostream>
#include <optional>

#include <CLI/CLI.hpp>

#include "handarm/launch/exit_codes.hpp"
#include "handarm/runtime/command_line.hpp"
#include "handarm/runtime/isolation.hpp"
#include "handarm/runtime/launcher.hpp"
#include "handarm/runtime/output_folder.hpp"
#include "handarm/runtime/replay.hpp"
#include "handarm/runtime/scheduling.hpp"
#include "handarm/runtime/spy.hpp"
#include "handarm/runtime/stop_signal.hpp"

namespace handarm::apps {
namespace {

struct Arguments {
  std::string config;
  runtime::RunOptions options;
  bool inproc = false;
  bool isolated = false;
  bool print_only = false;  // spy: print the command instead of starting it
  std::string log;          // replay
  std::string prefix;       // replay
};

// Allowed, but said: the run's packets leave this host.
void warnOfNetwork(const runtime::RunPlan& plan) {
  if (plan.ttl > 0) {
    std::cerr << "handarm-run: warning: " << plan.url << " has ttl=" << plan.ttl
              << ": the run's multicast packets leave this host (up to " << plan.ttl << " router hops)\n";
  }
}

int runScenario(const Arguments& arguments) {
  if (arguments.config.empty()) throw std::invalid_argument("give a config file (run 'handarm-run --help')");
  if (arguments.inproc && !arguments.options.only.empty())
    throw std::invalid_argument("--inproc runs every process: no --only");
  if (arguments.isolated && !arguments.options.only.empty()) {
    throw std::invalid_argument("--isolated keeps the run on this host: no --only");
  }
  const runtime::RunPlan plan = runtime::makeRunPlan(arguments.config, arguments.options);
  warnOfNetwork(plan);
  // run.priority: in process the roles run in this thread; across processes the plant and the IK set it
  // themselves, and it is tried here first so that a refusal comes before anything starts.
  // run.cpus: in process the plant's CPUs (its loop is this thread's); across processes each sets its own.
  std::string scheduling;
  if (arguments.inproc) {
    const std::string cpus = runtime::applyRunCpus(plan.scenario, "plant");
    scheduling = runtime::applyRunPriority(plan.scenario);
    if (!cpus.empty()) scheduling = cpus + (scheduling.empty() ? "" : "; " + scheduling);
  } else {
    runtime::checkRunPriority(plan.scenario);
  }
  if (arguments.isolated && !arguments.inproc) runtime::enterPrivateNetwork();
  runtime::OutputFolder output(plan);
  runtime::installStopHandlers();
  std::cout << "handarm-run: " << plan.scenario.name << " (" << plan.scenario.ticks() << " ticks of "
            << plan.scenario.controller.period << " s) " << (arguments.inproc ? "in process" : "on " + plan.url)
            << ", output " << plan.output << std::endl;
  if (!scheduling.empty()) std::cout << "handarm-run: " << scheduling << std::endl;
  node::RunSummary summary(plan.run_id, node::messageShape(plan.scenario, plan.model),
                           plan.scenario.force.enabled ? plan.scenario.force.sensor : "");
  runtime::Progress progress(plan);
  runtime::RunOutcome outcome;
  try {
    outcome = arguments.inproc ? runtime::runInProcess(plan, summary, progress, runtime::stopRequested())
                               : runtime::runProcesses(plan, summary, progress, runtime::stopRequested());
  } catch (const std::exception&) {
    output.finish(output.ticked(summary));
    throw;
  }
  // A run that failed before its first tick leaves the folder to the previous run.
  const bool ticked = output.ticked(summary);
  output.finish(ticked);
  if (ticked) runtime::reportSummary(plan, summary, outcome);
  if (outcome.completed) return outcome.gaps.empty() ? kExitCompleted : kExitCompletedWithGaps;
  std::cerr << "handarm-run: " << outcome.failure << '\n';
  if (!ticked) std::cerr << "handarm-run: no tick was run: " << plan.output << " keeps the previous run's files\n";
  return runtime::stopRequested() ? kExitStopped : kExitFailed;
}

int check(const Arguments& arguments) {
  const runtime::RunPlan plan = runtime::makeRunPlan(arguments.config, arguments.options);
  warnOfNetwork(plan);
  std::cout << arguments.config << ": ok (scenario " << plan.scenario.name << ", robot " << plan.scenario.robot << ", "
            << plan.model.nq() << " joints, " << plan.scenario.ticks() << " ticks of "
            << plan.scenario.controller.period << " s)\n";
  return kExitCompleted;
}

int spy(const Arguments& arguments) {
  runtime::spyOnRun(runtime::makeRunPlan(arguments.config, arguments.options), arguments.options.lcm_url,
                    arguments.print_only);
  return kExitCompleted;
}

int replay(const Arguments& arguments) {
  // With the run's config, also its figure.csv.
  const std::optional<runtime::RunPlan> replayed =
      arguments.config.empty()
          ? std::nullopt
          : std::optional<runtime::RunPlan>(runtime::makeRunPlan(arguments.config, runtime::RunOptions{}));
  runtime::replayLog(arguments.log, arguments.options.output, arguments.prefix, replayed);
  return kExitCompleted;
}

int run(int argc, char** argv) {
  CLI::App app("handarm-run: a hand-arm scenario as the memo's processes (logger, supervisor, IK, plant) over LCM");
  Arguments arguments;
  runtime::RunOptions& options = arguments.options;
  app.require_subcommand(0, 1);
  app.add_option("config", arguments.config, "The run's scenario (YAML)");
  app.add_flag("--inproc", arguments.inproc,
               "Run the same node classes in this process over memq:// (deterministic, no network)");
  app.add_option("--only", options.only,
                 "Start only these processes (logger,supervisor,ik,plant); the others run on other hosts")
      ->delimiter(',');
  app.add_option("--lcm-url", options.lcm_url,
                 "LCM URL: udpm://, or memq:// with --inproc (default: the config's, else udpm on this host only, "
                 "ttl=0, a free port)");
  app.add_flag("--allow-network", options.allow_network,
               "Allow an LCM URL with ttl > 0, whose packets leave this host");
  app.add_option("--run-id", options.run_id,
                 "The run id (default: <scenario name>-<pid>); every host of a run gives the same");
  app.add_option("--output", options.output, "Output folder (default: the config's run.output)");
  app.add_flag("--lcmlog", options.lcmlog, "Also write every message to <output>/run.lcmlog");
  app.add_flag("--isolated", arguments.isolated, "Run in a private network namespace (needs root or user namespaces)");

  CLI::App* check_command = app.add_subcommand("check", "Validate a config (and its robot) and exit");
  check_command->add_option("config", arguments.config, "The run's scenario (YAML)")->required();
  check_command->add_flag("--allow-network", options.allow_network, "Allow a URL with ttl > 0 (as for a run)");
  CLI::App* spy_command = app.add_subcommand("spy", "Start lcm-spy on the URL of the config's run");
  spy_command->add_option("config", arguments.config, "The run's scenario (YAML)")->required();
  spy_command->add_option("--lcm-url", options.lcm_url, "LCM URL (default: the run's, from <output>/run.env)");
  spy_command->add_option("--output", options.output, "The run's output folder (default: the config's)");
  spy_command->add_flag("--allow-network", options.allow_network, "Allow a URL with ttl > 0 (as for a run)");
  spy_command->add_flag("--print", arguments.print_only, "Print the environment and command instead of starting them");
  CLI::App* replay_command = app.add_subcommand("replay", "Write the CSV files of a run from its .lcmlog");
  replay_command->add_option("log", arguments.log, "The .lcmlog")->required();
  replay_command->add_option("--output", options.output, "Folder for the CSV files (default: <log folder>/replay)");
  replay_command->add_option("--prefix", arguments.prefix,
                             "The run's channel prefix (default: from the first message)");
  replay_command->add_option("--config", arguments.config, "The run's scenario: also write its figure.csv");
  if (const std::optional<int> code = runtime::parseCommandLine(app, argc, argv, "handarm-run")) return *code;
  try {
    if (check_command->parsed()) return check(arguments);
    if (spy_command->parsed()) return spy(arguments);
    if (replay_command->parsed()) return replay(arguments);
  } catch (const std::exception& e) {
    std::cerr << "handarm-run: " << e.what() << '\n';
    return kExitBadInput;
  }
  options.inproc = arguments.inproc;
  try {
    return runScenario(arguments);
  } catch (const std::exception& e) {  // before anything started: the config, the options, the folder
    std::cerr << "handarm-run: " << e.what() << '\n';
    return kExitBadInput;
  }
}

}  // namespace
}  // namespace handarm::apps

int main(int argc, char** argv) { return handarm::apps::run(argc, argv); }
