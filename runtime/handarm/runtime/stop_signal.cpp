#include "handarm/runtime/stop_signal.hpp"

#include <signal.h>

namespace handarm::runtime {
namespace {

std::atomic<bool> stop_requested{false};

void requestStop(int) { stop_requested = true; }

}  // namespace

void installStopHandlers() {
  struct sigaction action {};
  action.sa_handler = requestStop;
  sigemptyset(&action.sa_mask);
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGINT, &action, nullptr);
}

const std::atomic<bool>& stopRequested() { return stop_requested; }

void clearStopRequest() { stop_requested = false; }

}  // namespace handarm::runtime
