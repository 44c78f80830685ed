// SIGTERM and SIGINT (and for handarm-run SIGHUP) as a stop request, for every program of a run: the handler
// only sets a flag, and without SA_RESTART a blocking wait (poll, LCM's handle) returns at once so that the
// loop sees it.
#pragma once

#include <atomic>

namespace handarm::runtime {

void installStopHandlers();

// SIGHUP (the terminal closed) as a stop request too, unless it is ignored already (nohup: the run is to outlive
// the terminal). For handarm-run's runs, which SIGHUP otherwise ended without their summary and run.json; not in
// installStopHandlers, since the Python module's host keeps its own SIGHUP.
void installHangupHandler();

// Set once SIGTERM, SIGINT or (after installHangupHandler) SIGHUP came.
const std::atomic<bool>& stopRequested();

// Forgets a stop request: for a process that runs again after a stopped run (the Python module's handarm.run).
void clearStopRequest();

}  // namespace handarm::runtime
