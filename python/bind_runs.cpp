// handarm.run and handarm.check: `handarm-run CONFIG --inproc` and `handarm-run check CONFIG` in this process, on
// the same plan and run (runtime::makeRunPlan, runtime::executeRun), and ConfigError's parts as attributes.
#include <csignal>
#include <iostream>
#include <mutex>
#include <optional>
#include <regex>
#include <sstream>
#include <streambuf>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "handarm/launch/exit_codes.hpp"
#include "handarm/runtime/run.hpp"
#include "handarm/runtime/stop_signal.hpp"

namespace py = pybind11;

namespace handarm::python {
namespace {

// "FILE:LINE:COL: KEY: what" (config::ConfigError's form; a file-level error has no LINE:COL, some no KEY).
struct ConfigErrorParts {
  std::optional<std::string> file, key;
  std::optional<int> line, column;
  std::string message;
};

ConfigErrorParts configErrorParts(const std::string& text) {
  static const std::regex located(R"(^([\s\S]*?):(\d+):(\d+): ([\s\S]*)$)");
  static const std::regex filed(R"(^([^:]*?): ([\s\S]*)$)");
  static const std::regex keyed(R"(^([^\s:]+): ([\s\S]*)$)");
  ConfigErrorParts parts;
  std::smatch match;
  std::string rest = text;
  if (std::regex_match(text, match, located)) {
    parts.file = match[1];
    parts.line = std::stoi(match[2]);
    parts.column = std::stoi(match[3]);
    rest = match[4];
  } else if (std::regex_match(text, match, filed)) {
    parts.file = match[1];
    rest = match[2];
  }
  if (std::regex_match(rest, match, keyed)) {
    parts.key = match[1];
    rest = match[2];
  }
  parts.message = rest;
  return parts;
}

// A stream buffer that keeps a copy of everything and passes it on to `target` (null: nowhere): what a run printed.
class TeeBuffer : public std::streambuf {
 public:
  explicit TeeBuffer(std::streambuf* target) : target_(target) {}
  std::string text() const { return copy_.str(); }

 protected:
  int overflow(int c) override {
    if (c == traits_type::eof()) return traits_type::not_eof(c);
    copy_.put(static_cast<char>(c));
    return target_ ? target_->sputc(static_cast<char>(c)) : c;
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    copy_.write(s, n);
    return target_ ? target_->sputn(s, n) : n;
  }
  int sync() override { return target_ ? target_->pubsync() : 0; }

 private:
  std::streambuf* target_;
  std::ostringstream copy_;
};

// std::cerr through a TeeBuffer while it lives (its copy says why a run failed); quiet: std::cerr and std::cout
// passed on nowhere (the run's lines, progress and summary not printed).
class RunOutputKept {
 public:
  explicit RunOutputKept(bool quiet)
      : errors_(quiet ? nullptr : std::cerr.rdbuf()),
        output_(nullptr),
        cerr_(std::cerr.rdbuf(&errors_)),
        cout_(quiet ? std::cout.rdbuf(&output_) : nullptr) {}
  ~RunOutputKept() {
    std::cerr.rdbuf(cerr_);
    if (cout_) std::cout.rdbuf(cout_);
  }
  RunOutputKept(const RunOutputKept&) = delete;
  RunOutputKept& operator=(const RunOutputKept&) = delete;
  std::string errors() const { return errors_.text(); }

 private:
  TeeBuffer errors_, output_;
  std::streambuf* cerr_;
  std::streambuf* cout_;  // null: std::cout untouched
};

// The lines handarm-run printed on stderr to say why a run failed (not its progress line).
std::string failureLines(const std::string& printed) {
  std::string lines, line;
  std::istringstream in(printed);
  while (std::getline(in, line)) {
    const size_t last = line.rfind('\r');  // the progress line is redrawn after a '\r'
    if (last != std::string::npos) line = line.substr(last + 1);
    const std::string prefix = "handarm-run: ";
    if (line.rfind(prefix, 0) != 0 || line.rfind(prefix + "t = ", 0) == 0 || line.rfind(prefix + "waiting", 0) == 0)
      continue;
    lines += (lines.empty() ? "" : "\n") + line.substr(prefix.size());
  }
  return lines;
}

// SIGINT and SIGTERM stop a run (runtime::installStopHandlers) and are Python's again afterwards.
class SignalHandlersKept {
 public:
  SignalHandlersKept() {
    sigaction(SIGINT, nullptr, &interrupt_);
    sigaction(SIGTERM, nullptr, &terminate_);
  }
  ~SignalHandlersKept() {
    sigaction(SIGINT, &interrupt_, nullptr);
    sigaction(SIGTERM, &terminate_, nullptr);
  }
  SignalHandlersKept(const SignalHandlersKept&) = delete;
  SignalHandlersKept& operator=(const SignalHandlersKept&) = delete;

 private:
  struct sigaction interrupt_ {};
  struct sigaction terminate_ {};
};

struct RunResult {
  int exit_code = 0;
  std::string output;
  std::string failure;
};

// One run at a time per process: the stop request, the signal handlers and std::cerr are the process's.
std::mutex run_mutex;

RunResult runInProcess(const std::string& config, const runtime::RunOptions& options, bool quiet) {
  const std::lock_guard<std::mutex> lock(run_mutex);
  const runtime::RunPlan plan = runtime::makeRunPlan(config, options);
  runtime::clearStopRequest();  // a signal that stopped an earlier run in this process stops no other
  node::RunSummary summary = runtime::emptySummary(plan);
  const SignalHandlersKept handlers;
  const RunOutputKept printed(quiet);
  RunResult result;
  result.exit_code = runtime::executeRun(plan, {true, false}, summary);
  result.output = plan.output;
  result.failure = failureLines(printed.errors());
  return result;
}

[[noreturn]] void raiseRunError(const RunResult& result) {
  const py::object error_type = py::module_::import("handarm.runs").attr("RunError");
  const std::string text =
      result.failure.empty() ? "the run exited " + std::to_string(result.exit_code) : result.failure;
  py::object error = error_type(text);
  error.attr("exit_code") = result.exit_code;
  error.attr("folder") = result.output;
  PyErr_SetObject(error_type.ptr(), error.ptr());
  throw py::error_already_set();
}

}  // namespace

std::vector<config::Override> overridesOf(const py::object& overrides) {
  std::vector<config::Override> result;
  if (overrides.is_none()) return result;
  if (py::isinstance<py::dict>(overrides)) {
    const py::object json = py::module_::import("json").attr("dumps");
    for (const auto& [key, value] : overrides.cast<py::dict>()) {
      result.push_back(config::parseOverride(py::str(key).cast<std::string>() + "=" + json(value).cast<std::string>()));
    }
    return result;
  }
  if (py::isinstance<py::str>(overrides)) throw py::type_error("overrides: a dict or a list of 'key.path=value'");
  for (const py::handle setting : overrides) result.push_back(config::parseOverride(py::str(setting)));
  return result;
}

void bindRuns(py::module_& module) {
  // After the ConfigError registered with the module, so that this translator is tried first.
  static py::handle config_error = module.attr("ConfigError");
  py::register_exception_translator([](std::exception_ptr thrown) {
    try {
      if (thrown) std::rethrow_exception(thrown);
    } catch (const config::ConfigError& e) {
      const ConfigErrorParts parts = configErrorParts(e.what());
      py::object error = config_error(e.what());
      error.attr("file") = parts.file ? py::cast(*parts.file) : py::none();
      error.attr("line") = parts.line ? py::cast(*parts.line) : py::none();
      error.attr("column") = parts.column ? py::cast(*parts.column) : py::none();
      error.attr("key") = parts.key ? py::cast(*parts.key) : py::none();
      error.attr("message") = parts.message;
      PyErr_SetObject(config_error.ptr(), error.ptr());
    }
  });

  module.def(
      "check",
      [](const std::string& config, const py::object& overrides, bool allow_network) {
        pathOf(config, "config");
        runtime::RunOptions options;
        options.overrides = overridesOf(overrides);
        options.allow_network = allow_network;
        const runtime::RunPlan plan = [&] {
          py::gil_scoped_release release;
          return runtime::makeRunPlan(config, options);
        }();
        std::ostringstream ok;
        ok << config << ": ok (scenario " << plan.scenario.name << ", robot " << plan.scenario.robot << ", "
           << plan.scenario.model->nq() << " joints, " << plan.scenario.ticks() << " ticks of "
           << plan.scenario.controller.period << " s)";
        return ok.str();
      },
      py::arg("config"), py::arg("overrides") = py::none(), py::arg("allow_network") = false,
      "Validates a run config and its robot as `handarm-run check` does and returns its 'ok' line. Raises\n"
      "ConfigError (attributes file, line, column, key, message; str() is the CLI's message without the\n"
      "'handarm-run: ' in front) or InvalidArgument for an option (e.g. the LCM URL).\n"
      "overrides: {'key.path': value} or ['key.path=value', ...], as --set.");

  module.def(
      "run",
      [](const std::string& config, const py::object& overrides, const std::string& output, const std::string& run_id,
         bool lcmlog, bool quiet) {
        pathOf(config, "config");
        runtime::RunOptions options;
        options.overrides = overridesOf(overrides);
        options.output = pathOf(output, "output");
        options.run_id = run_id;
        options.lcmlog = lcmlog;
        options.inproc = true;
        RunResult result;
        {
          py::gil_scoped_release release;
          result = runInProcess(config, options, quiet);
        }
        if (result.exit_code == kExitStopped) {
          PyErr_SetNone(PyExc_KeyboardInterrupt);
          throw py::error_already_set();
        }
        if (result.exit_code != kExitCompleted) raiseRunError(result);
        return py::module_::import("handarm.runs").attr("read_run")(result.output);
      },
      py::arg("config"), py::arg("overrides") = py::none(), py::arg("output") = "", py::arg("run_id") = "",
      py::arg("lcmlog") = false, py::arg("quiet") = false,
      "Runs a config in this process as `handarm-run CONFIG --inproc` does (same files, same tables) and returns\n"
      "the Run of its folder (output: default the config's run.output; quiet: nothing printed, the progress and\n"
      "the summary that handarm-run prints left out). The GIL is released during the run;\n"
      "one run at a time per process. Raises ConfigError / InvalidArgument for a bad config or option (nothing\n"
      "started), RunError (attributes exit_code: 1 failed or 3 completed with gaps, folder) with the CLI's\n"
      "message for a run that did not complete, KeyboardInterrupt when SIGINT or SIGTERM stopped it.");
}

}  // namespace handarm::python
