// The command line of every handarm program: CLI11's parse, --help and --version ("handarm-run 0.1.0 (git
// 46f1a4d)", exit 0), and for bad arguments the reason and a pointer to --help on stderr (exit 2, the
// programs' code for bad input).
#pragma once

#include <iostream>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "handarm/launch/exit_codes.hpp"
#include "handarm/runtime/version.hpp"

namespace handarm::runtime {

// The exit code to leave with, or nullopt when the program goes on.
inline std::optional<int> parseCommandLine(CLI::App& app, int argc, char** argv, const std::string& program) {
  app.set_version_flag("--version", program + " " + kVersion);
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help or --version, said on stdout
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << program << ": " << e.what() << "\n(run '" << program << " --help')\n";
    return kExitBadInput;
  }
  return std::nullopt;
}

}  // namespace handarm::runtime
