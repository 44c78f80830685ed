// `handarm-kin describe ROBOT`: what a URDF (or robot description) holds — its joints and limits, the
// chains to its leaves, the joint groups its tree suggests (as robot description YAML) and its frames;
// as text, or with --json as one JSON object.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace handarm::apps {

struct DescribeQuery {
  std::string robot_path;
  std::vector<std::string> package_paths;
  bool json = false;
};

CLI::App* addDescribeCommand(CLI::App& app, DescribeQuery& query);

// Prints the description on stdout and returns 0; throws for a robot that does not load.
int runDescribe(const DescribeQuery& query);

}  // namespace handarm::apps
