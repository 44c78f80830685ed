#include "handarm/runtime/plant_role.hpp"

#include <poll.h>

#include <algorithm>
#include <string>

namespace handarm::runtime {
namespace {

// How often a waiting plant gives `keep_going` a turn (heartbeats, stop requests).
constexpr std::chrono::milliseconds kServicePeriod{100};

}  // namespace

PlantRole::PlantRole(transport::Bus& bus, node::PlantNode& node, std::chrono::milliseconds reply_timeout, int attempts)
    : bus_(bus),
      node_(node),
      commands_(bus.subscribe<handarm::joint_command_t>(
          [this](const handarm::joint_command_t& command) { node_.accept(command); }, transport::kUnboundedQueue)),
      reply_timeout_(reply_timeout),
      attempts_(attempts) {}

void PlantRole::publishTick() {
  bus_.publish(node_.force());  // before the state: the IK answers the state with this tick's force
  bus_.publish(node_.state());
}

bool PlantRole::awaitCommand(const std::function<bool()>& keep_going) {
  for (int attempt = 0; attempt < attempts_; ++attempt) {
    if (attempt > 0) {
      ++resent_states_;
      publishTick();
    }
    const auto deadline = std::chrono::steady_clock::now() + reply_timeout_;
    while (!node_.commandReady()) {
      const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) {
        // Late only if nothing is waiting: a process that was not scheduled first reads what came meanwhile.
        if (bus_.handlePending() == 0) break;
        continue;
      }
      bus_.handle(std::min(left, kServicePeriod));
      if (!keep_going()) return false;
    }
    if (node_.commandReady()) return true;
  }
  throw transport::TransportError("no " + bus_.channel("COMMAND") + " for tick " + std::to_string(node_.tick()) +
                                  " after " + std::to_string(attempts_) + " x " +
                                  std::to_string(reply_timeout_.count()) + " ms");
}

bool PlantRole::run(const std::function<bool()>& keep_going) {
  if (node_.realTime()) return runRealTime(keep_going);
  while (node_.tick() < node_.lastTick()) {
    publishTick();
    if (!awaitCommand(keep_going)) return false;
    node_.advance();
    if (!keep_going()) return false;
  }
  // The last state is answered too (its command is not applied): a lost one is asked for again, or the run's
  // end (the IK's status of the last tick) would never come.
  publishTick();
  return awaitCommand(keep_going);
}

bool PlantRole::runRealTime(const std::function<bool()>& keep_going) {
  using Clock = std::chrono::steady_clock;
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(node_.period()));
  const Clock::time_point start = Clock::now();
  while (node_.tick() < node_.lastTick()) {
    publishTick();
    const Clock::time_point deadline = start + period * (node_.tick() + 1);
    // Drains everything that comes until the deadline (the newest command wins), waiting with ppoll:
    // LCM's millisecond timeouts would overrun a 1 ms period. A long period still gives `keep_going`
    // its turns.
    pollfd readable{bus_.fileDescriptor(), POLLIN, 0};
    for (Clock::time_point now = Clock::now(); now < deadline; now = Clock::now()) {
      const auto left = std::chrono::duration_cast<std::chrono::nanoseconds>(
          std::min(deadline - now, Clock::duration(kServicePeriod)));
      const timespec timeout{static_cast<time_t>(left.count() / 1000000000),
                             static_cast<long>(left.count() % 1000000000)};
      if (ppoll(&readable, 1, &timeout, nullptr) > 0) bus_.handlePending();
      if (!keep_going()) return false;
    }
    node_.advanceOnTime();
    if (!keep_going()) return false;
  }
  publishTick();
  return true;
}

}  // namespace handarm::runtime
