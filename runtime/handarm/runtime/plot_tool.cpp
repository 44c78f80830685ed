#include "handarm/runtime/plot_tool.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <iostream>
#include <stdexcept>

#include "handarm/runtime/launcher.hpp"

namespace handarm::runtime {
namespace {

constexpr const char* kPython = "/usr/bin/python3";

}  // namespace

std::filesystem::path plotScript() { return programDirectory().parent_path() / "share/handarm/plot.py"; }

int runPlotTool(const std::vector<std::string>& arguments) {
  const std::string script = plotScript().string();
  if (access(kPython, X_OK) != 0 || access(script.c_str(), R_OK) != 0) {
    std::cerr << "handarm-run: plotting needs " << kPython << " (with python3-matplotlib: tools/setup.sh) and "
              << script << '\n';
    return 2;
  }
  std::vector<std::string> command = {kPython, script};
  command.insert(command.end(), arguments.begin(), arguments.end());
  std::cout.flush();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    std::vector<char*> argv;
    for (std::string& argument : command) argv.push_back(argument.data());
    argv.push_back(nullptr);
    execv(kPython, argv.data());
    std::cerr << "handarm-run: cannot start " << kPython << ": " << std::strerror(errno) << '\n';
    _exit(127);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace handarm::runtime
