#include "handarm/runtime/stop_signal.hpp"

#include <signal.h>

namespace handarm::runtime {
namespace {

std::atomic<bool> stop_requested{false};

void requestStop(int) { stop_requested = true; }

void requestStopOn(int signal_number) {
  struct sigaction action {};
  action.sa_handler = requestStop;
  sigemptyset(&action.sa_mask);
  sigaction(signal_number, &action, nullptr);
}

}  // namespace

void installStopHandlers() {
  requestStopOn(SIGTERM);
  requestStopOn(SIGINT);
}

void installHangupHandler() {
  struct sigaction current {};
  if (sigaction(SIGHUP, nullptr, &current) == 0 && current.sa_handler == SIG_IGN) return;
  requestStopOn(SIGHUP);
}

const std::atomic<bool>& stopRequested() { return stop_requested; }

void clearStopRequest() { stop_requested = false; }

}  // namespace handarm::runtime
