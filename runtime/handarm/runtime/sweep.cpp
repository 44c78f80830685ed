#include "handarm/runtime/sweep.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <map>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "handarm/io/csv.hpp"
#include "handarm/io/files.hpp"
#include "handarm/io/quoting.hpp"
#include "handarm/launch/exit_codes.hpp"
#include "handarm/runtime/launcher.hpp"
#include "handarm/runtime/plot_tool.hpp"
#include "handarm/runtime/run.hpp"
#include "handarm/runtime/stop_signal.hpp"
#include "handarm/transport/run_url.hpp"

namespace handarm::runtime {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct Point {
  std::string name;
  std::vector<std::string> values;  // one per grid
  RunPlan plan;
};

// "0.5,[1, 2],{a: 1}" -> 0.5 | [1, 2] | {a: 1}: a comma within brackets is the value's.
std::vector<std::string> splitValues(const std::string& text) {
  std::vector<std::string> values(1);
  int depth = 0;
  for (const char c : text) {
    if (c == '[' || c == '{') ++depth;
    if ((c == ']' || c == '}') && depth > 0) --depth;
    if (c == ',' && depth == 0) {
      values.emplace_back();
    } else {
      values.back() += c;
    }
  }
  return values;
}

// A value as part of a folder name: what a run id may not hold as '_'.
std::string nameable(const std::string& text) {
  std::string name;
  for (const unsigned char c : text) name += std::isalnum(c) || c == '.' || c == '-' ? static_cast<char>(c) : '_';
  return name;
}

std::string leafKey(const std::string& path) {
  const size_t dot = path.find_last_of('.');
  return dot == std::string::npos ? path : path.substr(dot + 1);
}

std::string number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", value);
  return text;
}

std::string csvField(const std::string& text) {
  std::string field;
  io::appendCsvText(field, text);
  return field;
}

// A point's exit code as run.json names it, "killed" for a point that ended without one of ours.
std::string statusName(int code) {
  const std::string name = exitCodeName(code);
  return name.empty() ? "killed" : name;
}

// The summary's numbers in sweepMetrics()'s order.
std::string metricsRow(double max_error, double rms_error, std::optional<double> force_error,
                       const std::vector<double>& switch_times) {
  return number(max_error) + ',' + number(rms_error) + ',' + (force_error ? number(*force_error) : "") + ',' +
         std::to_string(switch_times.size()) + ',' + (switch_times.empty() ? "" : number(switch_times.front())) + ',' +
         (switch_times.empty() ? "" : number(switch_times.back()));
}

std::string metricsRow(const node::RunSummary& summary) {
  std::vector<double> switch_times;
  for (const node::PhaseSwitch& phase_switch : summary.switches()) switch_times.push_back(phase_switch.time);
  return metricsRow(summary.maxTrackingError(), summary.rmsTrackingError(), summary.finalForceError(), switch_times);
}

// One row of sweep.csv: a point, its values and what became of it.
struct PointResult {
  PointResult(std::string point_name, std::vector<std::string> point_values)
      : name(std::move(point_name)), values(std::move(point_values)) {}

  std::string name;
  std::vector<std::string> values;  // one per grid
  bool started = false;
  int code = -1;  // its exit code, -1 until it ended
  double wall_s = 0.0;
  std::string metrics;  // metricsRow(), "" for a point without a tick
};

// sweep.csv: a row per point with its status so far ("running" for a point started and not ended, "not_started"
// for one not started yet or kept from starting by a stop).
std::string sweepTable(const std::vector<std::string>& grid_paths, const std::vector<PointResult>& results) {
  std::string table = "point_name";
  for (const std::string& path : grid_paths) table += "," + csvField(path);
  table += ",status_name,exit_code,wall_duration_s";
  for (const std::string& metric : sweepMetrics()) table += "," + metric;
  table += '\n';
  for (const PointResult& point : results) {
    table += point.name;
    for (const std::string& value : point.values) table += "," + csvField(value);
    const bool ended = point.code >= 0;
    const std::string status = ended ? statusName(point.code) : point.started ? "running" : "not_started";
    table += "," + status + "," + (ended ? std::to_string(point.code) : "") + "," +
             (ended ? number(point.wall_s) : "") + "," + (point.metrics.empty() ? ",,,,," : point.metrics) + '\n';
  }
  return table;
}

std::vector<std::string> gridPaths(const SweepOptions& options) {
  std::vector<std::string> paths;
  for (const Grid& grid : options.grids) paths.push_back(grid.path);
  return paths;
}

// OUTPUT/sweep.points.json: the grids and the points, for `sweep collect` to find the points' folders (a cluster's
// tasks write them; nothing else says which points there are).
void writePointList(const fs::path& folder, const SweepOptions& options, const std::vector<Point>& points) {
  nlohmann::json list = {{"format", "handarm-sweep-points/1"},
                         {"config", fs::absolute(options.config).string()},
                         {"grids", gridPaths(options)},
                         {"points", nlohmann::json::array()}};
  for (const Point& point : points) list["points"].push_back({{"name", point.name}, {"values", point.values}});
  io::writeFileWhole((folder / "sweep.points.json").string(), list.dump(1) + '\n');
}

// Every point of the grids' product, in odometer order (the last grid changes fastest), planned and
// checked: the overrides are the common --set and the point's values, the folder OUTPUT/sweep/<name>/.
std::vector<Point> planPoints(const SweepOptions& options) {
  size_t count = 1;
  for (const Grid& grid : options.grids) count *= grid.values.size();
  const size_t width = std::to_string(count - 1).size();
  // The run id: the config's name and the point's number, within what the channel names allow.
  const std::string number_part = "-" + std::to_string(count - 1);
  std::string stem = nameable(fs::path(options.config).stem().string());
  stem = stem.substr(0, std::min(stem.size(), transport::maxChannelPrefixLength() - 1 - number_part.size()));
  std::string output = options.run.output;
  std::vector<Point> points;
  std::vector<size_t> digits(options.grids.size(), 0);
  for (size_t index = 0; index < count; ++index) {
    std::string name = std::to_string(index);
    name.insert(0, width - name.size(), '0');
    RunOptions run = options.run;
    std::vector<std::string> values;
    for (size_t g = 0; g < options.grids.size(); ++g) {
      values.push_back(options.grids[g].values[digits[g]]);
      std::string value = nameable(values.back());  // [0.1, 0] -> 0.1__0
      value = value.substr(value.find_first_not_of('_') == std::string::npos ? 0 : value.find_first_not_of('_'));
      value.erase(value.find_last_not_of('_') + 1);
      name += "_" + nameable(leafKey(options.grids[g].path)) + "-" + value;
    }
    for (size_t g = 0; g < options.grids.size(); ++g) {
      run.overrides.push_back(config::parseOverride(options.grids[g].path + "=" + values[g],
                                                    options.grids[g].option + " (point " + name + ")"));
    }
    run.run_id = stem + "-" + std::to_string(index);
    run.inproc = !options.isolated;
    if (output.empty()) output = makeRunPlan(options.config, run).scenario.run.output;  // the config's run.output
    run.output = (fs::path(output) / "sweep" / name).string();
    points.push_back({name, values, makeRunPlan(options.config, run)});
    // An isolated point runs in a network namespace of its own, where no other run holds a port: ports held for
    // it here would only cost the sweep six descriptors per point until its end.
    if (options.isolated) points.back().plan.ports.reset();
    for (size_t g = options.grids.size(); g-- > 0;) {
      if (++digits[g] < options.grids[g].values.size()) break;
      digits[g] = 0;
    }
  }
  return points;
}

fs::path sweepFolder(const std::vector<Point>& points) {
  return fs::path(points.front().plan.output).parent_path().parent_path();
}

// handarm-run's command line for one point, as the scheduler runs it.
std::string commandLine(const SweepOptions& options, const Point& point) {
  std::string line = io::shellQuoted((programDirectory() / "handarm-run").string()) + ' ' +
                     io::shellQuoted(fs::absolute(options.config).string());
  for (const config::Override& override_ : options.run.overrides) {
    line += " --set " + io::shellQuoted(override_.path + "=" + override_.value);
  }
  for (size_t g = 0; g < options.grids.size(); ++g) {
    line += " --set " + io::shellQuoted(options.grids[g].path + "=" + point.values[g]);
  }
  line += " --run-id " + io::shellQuoted(point.plan.run_id) + " --output " +
          io::shellQuoted(fs::absolute(point.plan.output).string()) + (options.isolated ? " --isolated" : " --inproc");
  if (options.run.lcmlog) line += " --lcmlog";
  return line;
}

// --sbatch KEY=VALUE as the line #SBATCH --KEY=VALUE, checked.
std::string sbatchLine(const std::string& option) {
  const size_t equals = option.find('=');
  const std::string key = option.substr(0, equals);
  const bool key_ok = !key.empty() && std::isalpha(static_cast<unsigned char>(key[0])) &&
                      std::all_of(key.begin(), key.end(), [](unsigned char c) { return std::isalnum(c) || c == '-'; });
  if (equals == std::string::npos || !key_ok || equals + 1 == option.size() ||
      option.find_first_of("\n\r") != std::string::npos) {
    throw std::invalid_argument(
        "--sbatch " + io::quoted(option) +
        ": expected KEY=VALUE, an sbatch option without its dashes (e.g. --sbatch time=00:10:00)");
  }
  return "#SBATCH --" + option + "\n";
}

int emitJobs(const SweepOptions& options, const std::vector<Point>& points) {
  const fs::path folder = sweepFolder(points);
  std::string text;
  fs::path path;
  if (options.emit == "parallel") {
    path = folder / "sweep.parallel";
    for (const Point& point : points) text += commandLine(options, point) + '\n';
    io::writeFileWhole(path.string(), text);
    std::cout << "handarm-run: " << points.size() << " points in " << path.string() << ": run them with parallel -j "
              << options.jobs << " < " << path.string() << "; then handarm-run sweep collect " << folder.string()
              << '\n';
    return kExitCompleted;
  }
  std::string sbatch;
  bool cpus_given = false;
  for (const std::string& option : options.sbatch) {
    sbatch += sbatchLine(option);
    cpus_given = cpus_given || option.rfind("cpus-per-task=", 0) == 0;
  }
  if (!cpus_given) sbatch += "#SBATCH --cpus-per-task=1\n";  // a point in process runs on one CPU
  path = folder / "sweep.slurm";
  text =
      "#!/bin/bash\n# handarm-run sweep of " + fs::absolute(options.config).string() + ": one array task per point\n";
  text += "#SBATCH --job-name=" + nameable(fs::path(options.config).stem().string()) + "-sweep\n";
  text += "#SBATCH --array=0-" + std::to_string(points.size() - 1) + "%" + std::to_string(options.jobs) + "\n";
  text += "#SBATCH --output=" + fs::absolute(folder / "sweep").string() + "/%a.slurm.log\n";
  text += sbatch;
  text += "# Each node needs, at these paths: " + (programDirectory() / "handarm-run").string() +
          " (the handarm-run that wrote this script, with the libraries it links), the config and the robot files it "
          "names, and " +
          fs::absolute(folder).string() +
          " writable (a shared file system). When every task has ended: handarm-run sweep collect " +
          fs::absolute(folder).string() + "\n";
  text += "case \"$SLURM_ARRAY_TASK_ID\" in\n";
  for (size_t i = 0; i < points.size(); ++i)
    text += "  " + std::to_string(i) + ") exec " + commandLine(options, points[i]) + " ;;\n";
  text += "  *) echo \"no point $SLURM_ARRAY_TASK_ID\" >&2; exit 2 ;;\nesac\n";
  io::writeFileWhole(path.string(), text);
  fs::permissions(path, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add);
  std::cout << "handarm-run: " << points.size() << " points in " << path.string() << ": submit it with sbatch "
            << path.string() << "; then handarm-run sweep collect " << folder.string() << '\n';
  return kExitCompleted;
}

struct Running {
  size_t point;
  int metrics_fd;
  Clock::time_point start;
};

// The point in a child of this process (the `sweep`), its stdout and stderr in OUTPUT/sweep/<name>.log; its
// summary's numbers come back on `metrics_fd`. It dies with the sweep however the sweep dies (kill -9 too), as a
// run's processes die with their launcher (process_manager.hpp), and an isolated point's processes with it.
[[noreturn]] void runPoint(const Point& point, bool isolated, const fs::path& log, int metrics_fd, pid_t sweep) {
  prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (getppid() != sweep) raise(SIGKILL);  // the sweep died before prctl took effect
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd >= 0) {
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
  }
  int code = kExitBadInput;
  std::string row;
  try {
    node::RunSummary summary = emptySummary(point.plan);
    code = executeRun(point.plan, {!isolated, isolated}, summary);
    if (summary.ticks() > 0) row = metricsRow(summary);
  } catch (const std::exception& e) {
    std::cerr << "handarm-run: " << e.what() << '\n';
  }
  std::cout.flush();
  std::cerr.flush();
  if (!row.empty() && write(metrics_fd, row.data(), row.size()) < 0) code = kExitFailed;
  _exit(code);
}

std::string readAll(int fd) {
  std::string text;
  char buffer[4096];
  for (ssize_t n; (n = read(fd, buffer, sizeof buffer)) != 0;) {
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) break;
    text.append(buffer, static_cast<size_t>(n));
  }
  return text;
}

// The plot's column pair: METRIC[:KEY.PATH], checked before anything runs.
std::pair<std::string, std::string> plotColumns(const std::string& plot, const std::vector<std::string>& grid_paths) {
  const size_t colon = plot.find(':');
  const std::string metric = plot.substr(0, colon);
  const std::string parameter = colon == std::string::npos ? grid_paths.front() : plot.substr(colon + 1);
  const std::vector<std::string>& metrics = sweepMetrics();
  if (std::find(metrics.begin(), metrics.end(), metric) == metrics.end()) {
    std::string list;
    for (const std::string& name : metrics) list += (list.empty() ? "" : ", ") + name;
    throw std::invalid_argument("--plot " + plot + ": unknown metric '" + metric + "' (metrics: " + list + ")");
  }
  if (std::find(grid_paths.begin(), grid_paths.end(), parameter) == grid_paths.end()) {
    throw std::invalid_argument("--plot " + plot + ": '" + parameter + "' is no --grid's key path");
  }
  return {metric, parameter};
}

// What a sweep ends with, run here or collected: sweep.csv, each point that did not complete named on stderr
// (`why_not` says why, for a point that did not end), the plot. Exit 0 when every point completed, else 1.
int finishSweep(const fs::path& folder, const std::vector<std::string>& grid_paths,
                const std::vector<PointResult>& results, const std::pair<std::string, std::string>& plot,
                const std::string& why_not) {
  const fs::path csv = folder / "sweep.csv";
  io::writeFileWhole(csv.string(), sweepTable(grid_paths, results));
  bool failed = false;
  for (const PointResult& point : results) {
    if (point.code == kExitCompleted) continue;
    failed = true;
    std::cerr << "handarm-run: sweep point " << point.name << ": "
              << (point.code >= 0 ? statusName(point.code) + " (exit " + std::to_string(point.code) + "), see " +
                                        (folder / "sweep" / (point.name + ".log")).string()
                                  : why_not)
              << '\n';
  }
  std::cout << "handarm-run: " << csv.string() << std::endl;
  if (!plot.first.empty()) {
    std::vector<std::string> arguments = {"quick", csv.string(), "--x", plot.second, "--y", plot.first};
    for (const std::string& path : grid_paths) {
      if (path != plot.second) arguments.insert(arguments.end(), {"--group", path});
    }
    arguments.insert(arguments.end(), {"--output", (folder / ("sweep_" + plot.first + ".png")).string()});
    if (runPlotTool(arguments) != 0) failed = true;
  }
  return failed ? kExitFailed : kExitCompleted;
}

}  // namespace

Grid parseGrid(const std::string& text) {
  const std::string option = "--grid " + text;
  const size_t equals = text.find('=');
  if (equals == std::string::npos || equals == 0) {
    throw std::invalid_argument(option +
                                ": expected KEY.PATH=V1,V2,... (e.g. --grid controller.restoring_gain=0.5,1,2)");
  }
  Grid grid{option, text.substr(0, equals), splitValues(text.substr(equals + 1))};
  for (size_t i = 0; i < grid.values.size(); ++i) {
    if (grid.values[i].empty()) throw std::invalid_argument(option + ": value " + std::to_string(i + 1) + " is empty");
    for (size_t j = 0; j < i; ++j) {
      if (grid.values[j] == grid.values[i]) {
        throw std::invalid_argument(option + ": the value '" + grid.values[i] + "' is given twice");
      }
    }
  }
  return grid;
}

const std::vector<std::string>& sweepMetrics() {
  static const std::vector<std::string> metrics = {"max_error_m",  "rms_error_m",    "force_error_n",
                                                   "switch_count", "first_switch_s", "last_switch_s"};
  return metrics;
}

int runSweep(const SweepOptions& options) {
  if (options.grids.empty()) throw std::invalid_argument("sweep: give at least one --grid KEY.PATH=V1,V2,...");
  for (size_t i = 0; i < options.grids.size(); ++i) {
    for (size_t j = 0; j < i; ++j) {
      if (options.grids[i].path == options.grids[j].path) {
        throw std::invalid_argument(options.grids[i].option + ": " + options.grids[i].path + " has a --grid already");
      }
    }
  }
  if (options.jobs < 1) throw std::invalid_argument("--jobs " + std::to_string(options.jobs) + ": at least 1");
  const std::vector<std::string> grid_paths = gridPaths(options);
  const std::pair<std::string, std::string> plot =
      options.plot.empty() ? std::pair<std::string, std::string>() : plotColumns(options.plot, grid_paths);
  const std::vector<Point> points = planPoints(options);
  const fs::path folder = sweepFolder(points);
  fs::create_directories(folder / "sweep");
  writePointList(folder, options, points);
  if (!options.emit.empty()) return emitJobs(options, points);

  installStopHandlers();
  std::cout << "handarm-run: sweep of " << points.size() << " points, " << options.jobs << " at once, "
            << (options.isolated ? "each in its own network namespace" : "each in process") << ", into "
            << (folder / "sweep").string() << std::endl;
  std::vector<PointResult> results;
  for (const Point& point : points) results.emplace_back(point.name, point.values);
  // Rewritten whole as each point starts and ends, so that a sweep killed outright (kill -9) leaves the rows of
  // the points that ended.
  const auto write_table = [&] {
    io::writeFileWhole((folder / "sweep.csv").string(), sweepTable(grid_paths, results));
  };
  std::map<pid_t, Running> running;
  size_t next = 0, done = 0;
  bool stop_passed_on = false;
  while (true) {
    while (running.size() < static_cast<size_t>(options.jobs) && next < points.size() && !stopRequested()) {
      int channel[2];
      if (pipe2(channel, O_CLOEXEC) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
      const fs::path log = folder / "sweep" / (points[next].name + ".log");
      std::cout.flush();
      const pid_t sweep = getpid();
      const pid_t pid = fork();
      if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
      if (pid == 0) {
        close(channel[0]);
        runPoint(points[next], options.isolated, log, channel[1], sweep);
      }
      close(channel[1]);
      results[next].started = true;
      running[pid] = {next++, channel[0], Clock::now()};
      write_table();
    }
    if (running.empty()) break;
    // A stop of the sweep alone (SIGTERM to its pid, not to its group as Ctrl-C) stops its points too, each
    // with its summary and record, instead of letting them run to their end.
    if (stopRequested() && !stop_passed_on) {
      for (const auto& [point_pid, point] : running) kill(point_pid, SIGTERM);
      stop_passed_on = true;
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const Running ended = it->second;
    running.erase(it);
    PointResult& point = results[ended.point];
    point.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    point.wall_s = std::chrono::duration<double>(Clock::now() - ended.start).count();
    point.metrics = readAll(ended.metrics_fd);
    close(ended.metrics_fd);
    std::cout << "handarm-run: point " << ++done << "/" << points.size() << " " << point.name << ": "
              << statusName(point.code) << " in " << number(point.wall_s) << " s" << std::endl;
    write_table();
  }
  const int code = finishSweep(folder, grid_paths, results, plot, "not started (stopped)");
  const bool stopped = std::any_of(results.begin(), results.end(), [](const PointResult& point) {
    return point.code == kExitStopped || point.code < 0;
  });
  return stopped && stopRequested() ? kExitStopped : code;
}

int collectSweep(const std::string& output, const std::string& plot_option) {
  const fs::path folder = output;
  const std::string list_path = (folder / "sweep.points.json").string();
  if (!fs::exists(list_path)) {
    throw std::invalid_argument("sweep collect: " + list_path +
                                ": no such file (collect reads the folder that `sweep --emit` or a sweep wrote)");
  }
  nlohmann::json list;
  std::vector<std::string> grid_paths;
  std::vector<PointResult> results;
  try {
    list = nlohmann::json::parse(io::readRegularFile(list_path, "the sweep's point list", 16 << 20));
    grid_paths = list.at("grids").get<std::vector<std::string>>();
    for (const nlohmann::json& point : list.at("points")) {
      results.emplace_back(point.at("name").get<std::string>(), point.at("values").get<std::vector<std::string>>());
    }
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument("sweep collect: " + list_path + ": not a point list of handarm-run (" + e.what() + ")");
  }
  if (grid_paths.empty() || results.empty()) {
    throw std::invalid_argument("sweep collect: " + list_path + ": no grid or no point");
  }
  const std::pair<std::string, std::string> plot =
      plot_option.empty() ? std::pair<std::string, std::string>() : plotColumns(plot_option, grid_paths);
  for (PointResult& point : results) {
    const std::string point_folder = (folder / "sweep" / point.name).string();
    const std::optional<std::string> record = io::readRunFile(point_folder, "run.json", 64 << 20);
    if (!record) continue;
    point.started = true;
    try {
      const nlohmann::json run = nlohmann::json::parse(*record);
      const nlohmann::json& summary = run.at("summary");
      point.code = run.at("exit").at("code").get<int>();
      point.wall_s = run.at("end_wall_time_s").get<double>() - run.at("start_wall_time_s").get<double>();
      std::vector<double> switch_times;
      for (const nlohmann::json& phase_switch : summary.at("switches")) switch_times.push_back(phase_switch.at("t_s"));
      if (summary.at("ticks_count").get<long long>() > 0) {
        point.metrics = metricsRow(summary.at("max_tracking_error_m").get<double>(),
                                   summary.at("rms_tracking_error_m").get<double>(),
                                   summary.contains("final_force_error_n")
                                       ? std::optional<double>(summary.at("final_force_error_n").get<double>())
                                       : std::nullopt,
                                   switch_times);
      }
    } catch (const nlohmann::json::exception& e) {
      throw std::invalid_argument("sweep collect: " + point_folder + "/run.json: not a run record (" + e.what() + ")");
    }
  }
  return finishSweep(folder, grid_paths, results, plot, "missing: no run.json in its folder (not run, or killed)");
}

}  // namespace handarm::runtime
