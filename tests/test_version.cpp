// Every program says its name and the project's version (CMake's project(VERSION), and the git commit
// when the source was a checkout at configure time) on --version, on stdout with exit 0.
#include <regex>
#include <string>

#include <gtest/gtest.h>

#include "run_command.hpp"

namespace handarm::test {
namespace {

TEST(Version, EveryProgramSaysItsNameAndTheProjectsVersion) {
  for (const std::string program : {"handarm-run", "handarm-kin", "handarm-plant", "handarm-ik", "handarm-supervisor",
                                    "handarm-logger", "handarm-finger-figures"}) {
    const CommandResult result = runCommand({std::string(HANDARM_BIN_DIR) + "/" + program, "--version"});
    EXPECT_EQ(result.exit_code, 0) << program << ": " << result.err;
    const std::regex expected("^" + program + " " + std::regex_replace(HANDARM_VERSION, std::regex("\\."), "\\.") +
                              "( \\(git [^)]+\\))?\n$");
    EXPECT_TRUE(std::regex_match(result.out, expected)) << program << ": '" << result.out << "'";
    EXPECT_EQ(result.err, "") << program;
  }
}

}  // namespace
}  // namespace handarm::test
