// The plots of handarm-run (plot, sweep --plot): tools/plot.py, found as share/handarm/plot.py beside the
// program's bin/ folder (the build tree and the install have it), run by /usr/bin/python3, the Python
// that tools/setup.sh gives matplotlib (python3-matplotlib), whatever python3 is first on the PATH.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace handarm::runtime {

std::filesystem::path plotScript();

// Runs plot.py with `arguments` (its output is this program's) and returns its exit code.
int runPlotTool(const std::vector<std::string>& arguments);

}  // namespace handarm::runtime
