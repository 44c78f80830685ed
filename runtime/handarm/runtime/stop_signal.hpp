// SIGTERM and SIGINT as a stop request, for every program of a run: the handler only sets a flag, and
// without SA_RESTART a blocking wait (poll, LCM's handle) returns at once so that the loop sees it.
#pragma once

#include <atomic>

namespace handarm::runtime {

void installStopHandlers();

// Set once SIGTERM or SIGINT came.
const std::atomic<bool>& stopRequested();

// Forgets a stop request: for a process that runs again after a stopped run (the Python module's handarm.run).
void clearStopRequest();

}  // namespace handarm::runtime
