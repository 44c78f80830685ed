// Runs a program of ours as a child process and captures its exit code, stdout and stderr.
#pragma once

#include <string>
#include <vector>

namespace handarm::test {

struct CommandResult {
  int exit_code = -1;  // the exit status, or 128 + signal number if it was killed
  std::string out;
  std::string err;
};

CommandResult runCommand(const std::vector<std::string>& argv, const std::string& stdin_text = "");

// handarm-kin (of this build) with these arguments.
inline CommandResult kin(std::vector<std::string> args) {
  args.insert(args.begin(), std::string(HANDARM_BIN_DIR) + "/handarm-kin");
  return runCommand(args);
}

}  // namespace handarm::test
