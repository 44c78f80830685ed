// handarm-run replay: an .lcmlog back into the CSV files of the run it recorded.
#pragma once

#include <optional>
#include <string>

#include "handarm/runtime/run_plan.hpp"

namespace handarm::runtime {

// Writes the CSV files of the run in `log` into `output` ("": <log folder>/replay) and prints what it
// wrote. `prefix`: the run's channel prefix ("": from the first message). With the run's plan also its
// figure.csv. Throws std::invalid_argument for a log holding no handarm run or an unusable folder.
void replayLog(const std::string& log, const std::string& output, std::string prefix,
               const std::optional<RunPlan>& replayed);

}  // namespace handarm::runtime
