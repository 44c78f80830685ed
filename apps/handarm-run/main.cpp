// handarm-run: one YAML file describes a run; this starts the memo's processor split (logger,
// supervisor, IK, plant) as separate processes talking LCM, runs the scenario to its end and leaves
// CSV files (one per channel) and a summary in the output folder.
//
//   handarm-run CONFIG [--set KEY.PATH=VALUE ...] [--inproc] [--only NAMES] [--lcm-url URL] [--allow-network]
//                      [--run-id ID] [--output DIR] [--lcmlog] [--isolated] [--view [--view-port PORT]]
//                      [--key-file FILE] [--allow-unauthenticated]
//   handarm-run key FILE              a new run key (0600) for a run across hosts (--only ... --key-file FILE)
//   handarm-run check CONFIG [--set ...]   validate only
//   handarm-run sweep CONFIG --grid KEY.PATH=V1,V2,... [--grid ...] [--set ...] [--jobs N] [--output DIR]
//                    [--isolated] [--plot METRIC[:KEY.PATH]] [--emit slurm|parallel [--sbatch KEY=VALUE ...]]
//   handarm-run sweep collect OUTPUT [--plot ...]   sweep.csv from the points a scheduler ran
//   handarm-run plot RUN_DIR [--table NAME] [--y PATTERN ...] [--output PNG]   a table against t_s
//   handarm-run spy CONFIG [--text [--key-file FILE]]   lcm-spy (or a text monitor) on CONFIG's (running) run
//   handarm-run replay LOG.lcmlog     an .lcmlog back into CSV files
//   handarm-run view RUN_DIR [--config CONFIG]   RUN_DIR/view.html: the run in 3-D in the browser
//
// Exit codes: 0 the run completed, 1 it failed (the failing process and its exit status are printed),
// 2 bad input or the output folder in use by another run (nothing started), 3 it completed with gaps
// (every process finished, but a table misses ticks: the summary names them), 130 stopped by SIGINT,
// SIGTERM or SIGHUP.
#include <iostream>
#include <optional>
#include <stdexcept>

#include <CLI/CLI.hpp>

#include "handarm/config/robot_config.hpp"
#include "handarm/launch/exit_codes.hpp"
#include "handarm/runtime/command_line.hpp"
#include "handarm/runtime/plot_tool.hpp"
#include "handarm/runtime/replay.hpp"
#include "handarm/runtime/run.hpp"
#include "handarm/runtime/spy.hpp"
#include "handarm/runtime/stop_signal.hpp"
#include "handarm/runtime/sweep.hpp"
#include "handarm/runtime/view.hpp"
#include "handarm/transport/message_authentication.hpp"

namespace handarm::apps {
namespace {

struct Arguments {
  std::string config;
  std::vector<std::string> settings;  // --set
  runtime::RunOptions options;
  bool inproc = false;
  bool isolated = false;
  bool view = false;
  int view_port = 0;
  bool print_only = false;         // spy: print the command instead of starting it
  bool text = false;               // spy: a text monitor instead of lcm-spy
  std::string log;                 // replay
  std::string prefix;              // replay
  std::vector<std::string> grids;  // sweep
  runtime::SweepOptions sweep;
  std::string run_folder;  // plot
  std::string table = "state";
  std::vector<std::string> columns;
  std::string png;
  std::string key_file;  // key
};

// Allowed, but said: the run's packets leave this host; the run takes messages from anyone.
void warnOfNetwork(const runtime::RunPlan& plan) {
  if (plan.ttl > 0) {
    std::cerr << "handarm-run: warning: " << plan.url << " has ttl=" << plan.ttl
              << ": the run's multicast packets leave this host (up to " << plan.ttl << " router hops)\n";
  }
  if (!plan.scenario.run.authenticate) {
    std::cerr << "handarm-run: warning: run.authenticate is false: the run's messages are not signed, and any "
                 "process that can send to its ports can write its tables\n";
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
  runtime::installHangupHandler();  // a closed terminal stops the run as SIGTERM does, with its summary and record
  node::RunSummary summary = runtime::emptySummary(plan);
  if (arguments.view && arguments.isolated) {
    throw std::invalid_argument("--view serves on this host's loopback: no --isolated (its namespace has its own)");
  }
  return runtime::executeRun(plan, {arguments.inproc, arguments.isolated, arguments.view, arguments.view_port},
                             summary);
}

int check(const Arguments& arguments) {
  const runtime::RunPlan plan = runtime::makeRunPlan(arguments.config, arguments.options);
  warnOfNetwork(plan);
  std::cout << arguments.config << ": ok (scenario " << plan.scenario.name << ", robot " << plan.scenario.robot << ", "
            << plan.scenario.model->nq() << " joints, " << plan.scenario.ticks() << " ticks of "
            << plan.scenario.controller.period << " s)\n";
  return kExitCompleted;
}

int spy(const Arguments& arguments) {
  const runtime::RunPlan plan = runtime::makeRunPlan(arguments.config, arguments.options);
  if (arguments.text) {
    if (arguments.print_only) throw std::invalid_argument("spy: --print is for lcm-spy, not with --text");
    runtime::monitorRun(plan, arguments.options.lcm_url, arguments.options.key_file.empty() ? std::nullopt : plan.key);
  } else {
    if (!arguments.options.key_file.empty()) {
      throw std::invalid_argument("spy: --key-file is for --text (lcm-spy checks no MAC)");
    }
    runtime::spyOnRun(plan, arguments.options.lcm_url, arguments.print_only);
  }
  return kExitCompleted;
}

int sweep(Arguments& arguments) {
  if (arguments.config.empty()) {
    throw std::invalid_argument("sweep: give CONFIG and --grid KEY.PATH=V1,V2,... (or: sweep collect OUTPUT)");
  }
  runtime::SweepOptions& sweep = arguments.sweep;
  sweep.config = arguments.config;
  sweep.run = arguments.options;
  for (const std::string& grid : arguments.grids) sweep.grids.push_back(runtime::parseGrid(grid));
  runtime::installHangupHandler();
  return runtime::runSweep(sweep);
}

int key(const Arguments& arguments) {
  transport::writeNewRunKeyFile(arguments.key_file);
  std::cout << arguments.key_file << ": a new run key (mode 0600); copy it to every host of the run and give "
            << "--key-file " << arguments.key_file << " on each\n";
  return kExitCompleted;
}

int plot(const Arguments& arguments) {
  std::vector<std::string> tool = {"run", arguments.run_folder, "--table", arguments.table};
  for (const std::string& pattern : arguments.columns) tool.insert(tool.end(), {"--y", pattern});
  if (!arguments.png.empty()) tool.insert(tool.end(), {"--output", arguments.png});
  return runtime::runPlotTool(tool);
}

int view(const Arguments& arguments) {
  std::cout << runtime::writeRunView(arguments.run_folder, arguments.config) << '\n';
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
  std::vector<std::string> package_paths;
  const std::string package_path_help =
      "A folder where the robot's package:// URIs are found (a package, or one holding packages; repeatable, "
      "before ROS_PACKAGE_PATH); the run's processes get it as HANDARM_PACKAGE_PATH";
  app.add_option("--package-path", package_paths, package_path_help);
  const std::string set_help =
      "KEY.PATH=VALUE: a config value (YAML) in place of the file's, checked as the file's (repeatable)";
  app.add_option("--set", arguments.settings, set_help)->take_all();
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
  app.add_option("--key-file", options.key_file,
                 "The run's key (from 'handarm-run key FILE'; mode 0600): every host of a run gives the same "
                 "(default: a new key for the run)");
  const std::string unauthenticated_help =
      "Allow run.authenticate: false: messages unsigned, and taken from any process on the run's ports";
  app.add_flag("--allow-unauthenticated", options.allow_unauthenticated, unauthenticated_help);
  app.add_option("--output", options.output, "Output folder (default: the config's run.output)");
  app.add_flag("--lcmlog", options.lcmlog, "Also write every message to <output>/run.lcmlog");
  app.add_flag("--isolated", arguments.isolated, "Run in a private network namespace (needs root or user namespaces)");
  app.add_flag("--view", arguments.view,
               "Serve the run's 3-D view on http://127.0.0.1:PORT/ (loopback only) while it goes, then write "
               "<output>/view.html; at a terminal the finished run stays served until Ctrl-C");
  app.add_option("--view-port", arguments.view_port, "The view's port (default: a free one, printed)")
      ->check(CLI::Range(0, 65535));

  CLI::App* check_command = app.add_subcommand("check", "Validate a config (and its robot) and exit");
  check_command->add_option("config", arguments.config, "The run's scenario (YAML)")->required();
  check_command->add_flag("--allow-network", options.allow_network, "Allow a URL with ttl > 0 (as for a run)");
  check_command->add_flag("--allow-unauthenticated", options.allow_unauthenticated, unauthenticated_help);
  check_command->add_option("--set", arguments.settings, set_help)->take_all();
  check_command->add_option("--package-path", package_paths, package_path_help);
  CLI::App* spy_command = app.add_subcommand("spy", "Start lcm-spy on the URL of the config's run");
  spy_command->add_option("config", arguments.config, "The run's scenario (YAML)")->required();
  spy_command->add_option("--lcm-url", options.lcm_url, "LCM URL (default: the run's, from <output>/run.env)");
  spy_command->add_option("--output", options.output, "The run's output folder (default: the config's)");
  spy_command->add_flag("--allow-network", options.allow_network, "Allow a URL with ttl > 0 (as for a run)");
  spy_command->add_flag("--print", arguments.print_only, "Print the environment and command instead of starting them");
  spy_command->add_flag("--text", arguments.text,
                        "A text monitor instead of lcm-spy (no display needed): each channel's rate, the tick, the "
                        "tracking error, the phase; until Ctrl-C");
  spy_command->add_option("--key-file", options.key_file,
                          "With --text: the run's key (the run's --key-file), to take only the run's signed messages");
  CLI::App* replay_command = app.add_subcommand("replay", "Write the CSV files of a run from its .lcmlog");
  replay_command->add_option("log", arguments.log, "The .lcmlog")->required();
  replay_command->add_option("--output", options.output, "Folder for the CSV files (default: <log folder>/replay)");
  replay_command->add_option("--prefix", arguments.prefix,
                             "The run's channel prefix (default: from the first message)");
  replay_command->add_option("--config", arguments.config, "The run's scenario: also write its figure.csv");
  CLI::App* sweep_command =
      app.add_subcommand("sweep", "Run every point of a grid of config values (one run and folder each)");
  sweep_command->add_option("config", arguments.config, "The runs' scenario (YAML)");
  sweep_command->add_option("--grid", arguments.grids, "KEY.PATH=V1,V2,...: the values of one key (repeatable)")
      ->take_all();
  sweep_command->add_option("--set", arguments.settings, set_help)->take_all();
  sweep_command->add_option("--package-path", package_paths, package_path_help);
  sweep_command->add_option("--jobs", arguments.sweep.jobs, "Points run at once (default 1)");
  sweep_command->add_option("--output", options.output,
                            "The sweep's folder: OUTPUT/sweep/<point>/, OUTPUT/sweep.csv (default: the config's "
                            "run.output)");
  sweep_command->add_flag("--isolated", arguments.sweep.isolated,
                          "Each point as the four processes in its own network namespace (default: in process)");
  sweep_command->add_flag("--lcmlog", options.lcmlog, "Also write every point's run.lcmlog");
  sweep_command->add_option("--plot", arguments.sweep.plot,
                            "METRIC[:KEY.PATH]: OUTPUT/sweep_METRIC.png of a sweep.csv metric against a grid's "
                            "values (default: the first grid's)");
  sweep_command
      ->add_option("--emit", arguments.sweep.emit,
                   "Write the points as a job list instead of running them: OUTPUT/sweep.slurm (a Slurm "
                   "array script) or OUTPUT/sweep.parallel (GNU parallel's input)")
      ->check(CLI::IsMember({"slurm", "parallel"}));
  sweep_command->add_option(
      "--sbatch", arguments.sweep.sbatch,
      "KEY=VALUE: a #SBATCH --KEY=VALUE line of the Slurm script (repeatable; e.g. time=00:10:00, "
      "partition=short; default cpus-per-task=1)");
  CLI::App* collect_command = sweep_command->add_subcommand(
      "collect", "OUTPUT/sweep.csv (and --plot) from the points' folders, after a scheduler ran --emit's jobs");
  collect_command->add_option("output", arguments.run_folder, "The sweep's folder (its --output)")->required();
  collect_command->add_option("--plot", arguments.sweep.plot, "METRIC[:KEY.PATH], as for sweep");
  CLI::App* key_command =
      app.add_subcommand("key", "Write a new run key into FILE (mode 0600; never over an existing file)");
  key_command->add_option("file", arguments.key_file, "The key file to create")->required();
  CLI::App* plot_command = app.add_subcommand("plot", "Draw a run table's columns against t_s into a PNG");
  plot_command->add_option("run", arguments.run_folder, "The run's output folder")->required();
  plot_command->add_option("--table", arguments.table, "The table (state, command, force, ...; default state)");
  plot_command
      ->add_option("--y", arguments.columns,
                   "Columns to draw, by name or shell pattern ('q_*'; repeatable; default: every number "
                   "column)")
      ->take_all();
  plot_command->add_option("--output", arguments.png, "The PNG (default: RUN_DIR/<table>.png)");
  CLI::App* view_command =
      app.add_subcommand("view", "Write RUN_DIR/view.html: the run's robot in 3-D in the browser (no network)");
  view_command->add_option("run", arguments.run_folder, "The run's output folder")->required();
  view_command->add_option("--package-path", package_paths, package_path_help);
  view_command->add_option("--config", arguments.config,
                           "The run's config (default: RUN_DIR/run.yaml, its robot found from run.json's config.path)");
  if (const std::optional<int> code = runtime::parseCommandLine(app, argc, argv, "handarm-run")) return *code;
  try {
    config::exportPackagePaths(package_paths);
    for (const std::string& setting : arguments.settings) options.overrides.push_back(config::parseOverride(setting));
    if (check_command->parsed()) return check(arguments);
    if (collect_command->parsed()) return runtime::collectSweep(arguments.run_folder, arguments.sweep.plot);
    if (sweep_command->parsed()) return sweep(arguments);
    if (plot_command->parsed()) return plot(arguments);
    if (key_command->parsed()) return key(arguments);
    if (spy_command->parsed()) return spy(arguments);
    if (replay_command->parsed()) return replay(arguments);
    if (view_command->parsed()) return view(arguments);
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
