#include "handarm/runtime/spy.hpp"

#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "handarm/io/files.hpp"
#include "handarm/io/quoting.hpp"
#include "handarm/io/wall_clock.hpp"
#include "handarm/runtime/launcher.hpp"
#include "handarm/runtime/stop_signal.hpp"
#include "handarm/runtime/text_monitor.hpp"
#include "handarm/transport/bus.hpp"

namespace handarm::runtime {
namespace {

namespace fs = std::filesystem;

constexpr std::size_t kMaxRunEnvBytes = 64 << 10;  // three lines

// KEY=value lines of the run folder's run.env.
std::map<std::string, std::string> readRunEnv(const std::string& folder) {
  const std::optional<std::string> text = io::readRunFile(folder, "run.env", kMaxRunEnvBytes);
  if (!text) {
    throw std::invalid_argument((fs::path(folder) / "run.env").string() +
                                ": no run found (start the run first, or give --lcm-url)");
  }
  std::map<std::string, std::string> values;
  std::istringstream file(*text);
  for (std::string line; std::getline(file, line);) {
    const size_t equals = line.find('=');
    if (equals != std::string::npos) values[line.substr(0, equals)] = line.substr(equals + 1);
  }
  return values;
}

}  // namespace

void spyOnRun(const RunPlan& plan, const std::string& lcm_url, bool print_only) {
  const std::string url = !lcm_url.empty() ? lcm_url : readRunEnv(plan.output).at("LCM_DEFAULT_URL");
  const fs::path jar = programDirectory().parent_path() / "share/java/handarm_lcmtypes.jar";
  if (!fs::exists(jar))
    throw std::invalid_argument("cannot find the LCM types jar " + jar.string() + " (build with a JDK)");
  const char* classpath = std::getenv("CLASSPATH");
  const std::string full_classpath = jar.string() + (classpath && *classpath ? ":" + std::string(classpath) : "");
  // Debian's lcm-spy passes JVM options Java 17 no longer knows.
  const std::map<std::string, std::string> environment = {{"CLASSPATH", full_classpath},
                                                          {"LCM_DEFAULT_URL", url},
                                                          {"JAVA_TOOL_OPTIONS", "-XX:+IgnoreUnrecognizedVMOptions"}};
  if (print_only) {
    // One command that works as pasted: env sets the variables for lcm-spy alone, the values quoted for the shell.
    std::cout << "env";
    for (const auto& [key, value] : environment) std::cout << ' ' << key << '=' << io::shellQuoted(value);
    std::cout << " lcm-spy\n";
    return;
  }
  for (const auto& [key, value] : environment) setenv(key.c_str(), value.c_str(), 1);
  execlp("lcm-spy", "lcm-spy", static_cast<char*>(nullptr));
  throw std::runtime_error(std::string("cannot start lcm-spy (apt-get install liblcm-bin): ") + std::strerror(errno));
}

void monitorRun(const RunPlan& plan, const std::string& lcm_url, const std::optional<transport::RunKey>& key) {
  // A given URL may carry the next run as well as this one: any run's channels then.
  std::string url = lcm_url, prefix;
  if (url.empty()) {
    const std::map<std::string, std::string> run = readRunEnv(plan.output);
    url = run.at("LCM_DEFAULT_URL");
    prefix = run.count("HANDARM_PREFIX") ? run.at("HANDARM_PREFIX") : "";
  }
  installStopHandlers();
  transport::Bus bus(transport::withReceiveBuffer(url, transport::kObserverReceiveBufferBytes), prefix,
                     transport::Listen::kRunPort, key);
  TextMonitor monitor(prefix, key.has_value(), io::wallMicroseconds());
  const transport::Subscription all = bus.subscribeRegex(
      prefix.empty() ? ".*" : transport::escapeRegex(prefix) + ".*",
      [&](const transport::RawMessage& message) { monitor.take(message.channel, message.data, message.size); },
      transport::kUnboundedQueue);
  const bool terminal = isatty(STDOUT_FILENO) == 1;
  std::cout << "handarm-run: watching " << url << (prefix.empty() ? "" : " (channels " + prefix + "*)")
            << "; Ctrl-C to stop" << std::endl;
  constexpr int64_t kRefreshUs = 1'000'000;
  int64_t next_utime = io::wallMicroseconds() + kRefreshUs;
  size_t lines_drawn = 0;
  while (!stopRequested()) {
    bus.handle(std::chrono::milliseconds(100));
    const int64_t now = io::wallMicroseconds();
    if (now < next_utime) continue;
    next_utime = now + kRefreshUs;
    monitor.setRejections(transport::describe(bus.rejections()));
    if (!terminal) {
      std::cout << monitor.line(now) << std::endl;
      continue;
    }
    // In place: back to the first line of the previous screen, cleared to the end.
    if (lines_drawn > 0) std::cout << "\x1b[" << lines_drawn << "F\x1b[J";
    const std::vector<std::string> lines = monitor.screen(now);
    for (const std::string& line : lines) std::cout << line << '\n';
    std::cout << std::flush;
    lines_drawn = lines.size();
  }
}

}  // namespace handarm::runtime
