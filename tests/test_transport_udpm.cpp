// The LCM adapter over real UDP multicast (ttl=0), run by ctest inside a private network namespace
// (tools/in-netns.sh): queue capacities, and the per-run port that keeps two runs apart.
#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <thread>

#include "handarm/transport/bus.hpp"
#include "handarm/transport/channels.hpp"
#include "lcm_samples.hpp"

namespace handarm::test {
namespace {

using transport::Bus;
using transport::Subscription;
using namespace std::chrono_literals;

// Handles until `done` or 2 s without a message.
template <class Done>
void handleUntil(Bus& bus, Done done) {
  while (!done() && bus.handle(2000ms)) {
  }
}

TEST(TransportUdpm, UnboundedQueueKeepsEveryMessageTheDefaultBoundDrops) {
  Bus publisher(transport::defaultUrl(7811), "RUN1_");
  Bus subscriber(transport::defaultUrl(7811), "RUN1_");
  int unbounded = 0, bounded = 0;
  Subscription all = subscriber.subscribe<handarm::joint_state_t>([&](const handarm::joint_state_t&) { ++unbounded; },
                                                                  transport::kUnboundedQueue);
  Subscription few =
      subscriber.subscribe<handarm::joint_state_t>([&](const handarm::joint_state_t&) { ++bounded; }, 30);
  // LCM's receive thread queues what arrives while nobody calls handle(): up to the capacity for the
  // bounded subscription, every message for the unbounded one.
  for (int tick = 0; tick < 200; ++tick) publisher.publish(sampleJointState(tick));
  std::this_thread::sleep_for(300ms);  // let the receive thread queue them all before the first handle
  handleUntil(subscriber, [&] { return unbounded == 200; });
  EXPECT_EQ(unbounded, 200);
  // Measured with LCM 1.3.1: a queue of capacity N passes N + 1 of a burst (one is already taken out
  // of the queue for dispatch when the check runs).
  EXPECT_GE(bounded, 30);
  EXPECT_LE(bounded, 31);
}

TEST(TransportUdpm, TwoRunsOnTwoPortsNeverMix) {
  Bus run_a(transport::defaultUrl(7812), "RUN_");
  Bus run_b(transport::defaultUrl(7813), "RUN_");
  int a_states = 0, b_states = 0;
  Subscription sa = run_a.subscribe<handarm::joint_state_t>(
      [&](const handarm::joint_state_t& m) {
        EXPECT_EQ(m.run_id, "a");
        ++a_states;
      },
      0);
  Subscription sb = run_b.subscribe<handarm::joint_state_t>(
      [&](const handarm::joint_state_t& m) {
        EXPECT_EQ(m.run_id, "b");
        ++b_states;
      },
      0);
  handarm::joint_state_t state = sampleJointState(0);
  for (int i = 0; i < 10; ++i) {
    state.run_id = "a";
    run_a.publish(state);
    state.run_id = "b";
    run_b.publish(state);
  }
  handleUntil(run_a, [&] { return a_states == 10; });
  handleUntil(run_b, [&] { return b_states == 10; });
  EXPECT_FALSE(run_a.handle(100ms));
  EXPECT_FALSE(run_b.handle(100ms));
  EXPECT_EQ(a_states, 10);
  EXPECT_EQ(b_states, 10);
}

}  // namespace
}  // namespace handarm::test
