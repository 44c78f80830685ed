// The LCM adapter over real UDP multicast (ttl=0), run by ctest inside a private network namespace
// (tools/in-netns.sh): what waits in a socket, messages longer than a datagram, an observer that falls behind, the
// per-run port that keeps two runs apart, and the delivery
// ports that keep a process from waking for the others' messages.
#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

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

TEST(TransportUdpm, EveryMessageWaitingInTheSocketIsHandledWhateverTheQueueCapacity) {
  Bus publisher(transport::defaultUrl(7811), "RUN1_");
  Bus subscriber(transport::defaultUrl(7811), "RUN1_");
  int unbounded = 0, bounded = 0;
  Subscription all = subscriber.subscribe<handarm::joint_state_t>([&](const handarm::joint_state_t&) { ++unbounded; },
                                                                  transport::kUnboundedQueue);
  Subscription few =
      subscriber.subscribe<handarm::joint_state_t>([&](const handarm::joint_state_t&) { ++bounded; }, 30);
  // The Bus reads its socket itself (no LCM reader thread with a queue of capacity 30 that passed 31 of a
  // burst): what waits in the kernel's buffer when handle() comes is every subscription's.
  for (int tick = 0; tick < 200; ++tick) publisher.publish(sampleJointState(tick));
  std::this_thread::sleep_for(100ms);
  handleUntil(subscriber, [&] { return unbounded == 200 && bounded == 200; });
  EXPECT_EQ(unbounded, 200);
  EXPECT_EQ(bounded, 200);
}

// LCM sends a message longer than a datagram in fragments; the Bus puts them together again.
TEST(TransportUdpm, AMessageLongerThanADatagramArrivesWhole) {
  const std::string url = transport::defaultUrl(7815);
  Bus publisher(url, "RUN_");
  Bus process(url, "RUN_");
  Bus observer(url, "RUN_", transport::Listen::kRunPort);
  std::vector<uint8_t> big(200000);
  for (size_t i = 0; i < big.size(); ++i) big[i] = static_cast<uint8_t>(i * 7 + i / 251);
  std::vector<std::vector<uint8_t>> at_process, at_observer;
  const auto keep = [](std::vector<std::vector<uint8_t>>& into) {
    return [&into](const transport::RawMessage& raw) {
      const auto* bytes = static_cast<const uint8_t*>(raw.data);
      into.emplace_back(bytes, bytes + raw.size);
    };
  };
  const Subscription a = process.subscribeRegex("RUN_BIG", keep(at_process), 0);
  const Subscription b = observer.subscribeRegex("RUN_BIG", keep(at_observer), 0);
  publisher.publishRaw("RUN_BIG", big.data(), static_cast<int>(big.size()));
  publisher.publishRaw("RUN_BIG", big.data(), 10);
  handleUntil(process, [&] { return at_process.size() == 2; });
  handleUntil(observer, [&] { return at_observer.size() == 2; });
  for (const auto* received : {&at_process, &at_observer}) {
    ASSERT_EQ(received->size(), 2u);
    EXPECT_TRUE(received->front() == big);
    EXPECT_EQ(received->back(), std::vector<uint8_t>(big.begin(), big.begin() + 10));
  }
}

// An observer (the logger) that is busy or starved meanwhile: a thread of its Bus has moved what came into
// memory, more than the socket's buffer holds (~6,500 small datagrams in 4 MiB), so nothing is lost.
TEST(TransportUdpm, AnObserverThatDoesNotHandleForAWhileLosesNothing) {
  const std::string url = transport::defaultUrl(7817);
  Bus publisher(url, "RUN_");
  Bus observer(transport::withReceiveBuffer(url, transport::kObserverReceiveBufferBytes), "RUN_",
               transport::Listen::kRunPort);
  constexpr int kMessages = 20000;
  int seen = 0;
  const Subscription states = observer.subscribe<handarm::joint_state_t>([&](const auto&) { ++seen; }, 0);
  for (int tick = 0; tick < kMessages; ++tick) {
    publisher.publish(sampleJointState(tick));
    if (tick % 200 == 199) std::this_thread::sleep_for(1ms);  // a fast run's pace, not a flood
  }
  handleUntil(observer, [&] { return seen == kMessages; });
  EXPECT_EQ(seen, kMessages);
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

// The run's port carries every message (the logger's, lcm-spy's view); each delivery port only the channels
// of the processes that listen there (docs/plant-contract.md).
TEST(TransportUdpm, TheRunPortCarriesEveryMessageEachDeliveryPortOnlyItsOwn) {
  const std::string url = transport::defaultUrl(7820);
  std::vector<std::unique_ptr<Bus>> ports;
  std::vector<std::set<std::string>> heard(transport::kDeliveryPorts + 1);
  std::vector<Subscription> listening;
  for (int offset = 0; offset <= transport::kDeliveryPorts; ++offset) {
    ports.push_back(std::make_unique<Bus>(transport::withPortOffset(url, offset), "RUN_"));
    listening.push_back(ports.back()->subscribeRun(
        [&heard, offset](const transport::RawMessage& raw) { heard[static_cast<size_t>(offset)].insert(raw.channel); },
        transport::kUnboundedQueue));
  }
  Bus publisher(url, "RUN_");
  publisher.publish(sampleJointState(0));
  publisher.publish(sampleJointCommand(0));
  publisher.publish(sampleForce(0));
  publisher.publish(sampleSetpoint(0));
  publisher.publish(sampleGains(0));
  publisher.publish(sampleIkStatus(0));
  publisher.publish(sampleProcessStatus(0));
  publisher.publish(sampleRunControl(0));
  publisher.publish(sampleRunDescription(0));
  const std::vector<std::set<std::string>> expected = {
      {"RUN_STATE", "RUN_COMMAND", "RUN_FORCE", "RUN_SETPOINT", "RUN_GAINS", "RUN_IK_STATUS", "RUN_HEARTBEAT",
       "RUN_RUN_CONTROL", "RUN_DESCRIPTION"},
      {"RUN_HEARTBEAT", "RUN_RUN_CONTROL", "RUN_DESCRIPTION"},
      {"RUN_STATE"},
      {"RUN_FORCE", "RUN_SETPOINT"},
      {"RUN_COMMAND"},
      {"RUN_IK_STATUS"}};
  for (size_t offset = 0; offset < ports.size(); ++offset) {
    handleUntil(*ports[offset], [&] { return heard[offset].size() >= expected[offset].size(); });
    EXPECT_FALSE(ports[offset]->handle(100ms)) << "port +" << offset;
    EXPECT_EQ(heard[offset], expected[offset]) << "port +" << offset;
  }
}

// A process's typed subscriptions listen on the delivery ports, an observer's (Listen::kRunPort) on the run's
// port: both get the message once.
TEST(TransportUdpm, ProcessesAndObserversBothGetEveryMessageOnce) {
  const std::string url = transport::defaultUrl(7830);
  Bus plant(url, "RUN_");
  Bus ik(url, "RUN_");
  Bus observer(url, "RUN_", transport::Listen::kRunPort);
  int commands_at_plant = 0, states_at_ik = 0, states_seen = 0, commands_seen = 0;
  const Subscription a = plant.subscribe<handarm::joint_command_t>([&](const auto&) { ++commands_at_plant; }, 0);
  const Subscription b = ik.subscribe<handarm::joint_state_t>([&](const auto&) { ++states_at_ik; }, 0);
  const Subscription c = observer.subscribe<handarm::joint_state_t>([&](const auto&) { ++states_seen; }, 0);
  const Subscription d = observer.subscribe<handarm::joint_command_t>([&](const auto&) { ++commands_seen; }, 0);
  for (int tick = 0; tick < 5; ++tick) {
    plant.publish(sampleJointState(tick));
    ik.publish(sampleJointCommand(tick));
  }
  handleUntil(plant, [&] { return commands_at_plant == 5; });
  handleUntil(ik, [&] { return states_at_ik == 5; });
  handleUntil(observer, [&] { return states_seen == 5 && commands_seen == 5; });
  for (Bus* bus : {&plant, &ik, &observer}) EXPECT_FALSE(bus->handle(100ms));
  EXPECT_EQ(commands_at_plant, 5);
  EXPECT_EQ(states_at_ik, 5);
  EXPECT_EQ(states_seen, 5);
  EXPECT_EQ(commands_seen, 5);
}

}  // namespace
}  // namespace handarm::test
