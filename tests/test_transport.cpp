// The LCM adapter over memq:// (real LCM, one process): typed round trips of every message type,
// channel prefixes, regex escaping, decode failures, bad input. (memq ignores queue capacities:
// test_transport_udpm checks them.) The lockstep loop on the bus: tests/test_roles.cpp.
#include <gtest/gtest.h>
#include <poll.h>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "handarm/transport/bus.hpp"
#include "handarm/transport/channels.hpp"
#include "handarm/transport/run_url.hpp"
#include "lcm_samples.hpp"
#include "run_command.hpp"

namespace handarm::test {
namespace {

using transport::Bus;
using transport::kUnboundedQueue;
using transport::RawMessage;
using transport::Subscription;
using transport::TransportError;
using namespace std::chrono_literals;

template <class Message>
void expectRoundTrip(const Message& sent, const std::string& expected_channel) {
  Bus bus("memq://", "RUN1_");
  std::vector<Message> received;
  std::vector<std::string> channels;
  Subscription typed = bus.subscribe<Message>([&](const Message& m) { received.push_back(m); }, kUnboundedQueue);
  Subscription raw = bus.subscribeRun([&](const RawMessage& m) { channels.push_back(m.channel); }, kUnboundedQueue);
  bus.publish(sent);
  bus.handlePending();
  ASSERT_EQ(received.size(), 1u) << Message::getTypeName();
  EXPECT_EQ(encoded(received[0]), encoded(sent)) << Message::getTypeName();
  EXPECT_EQ(received[0].tick, sent.tick);
  EXPECT_EQ(received[0].run_id, sent.run_id);
  EXPECT_EQ(channels, std::vector<std::string>{expected_channel});
}

TEST(Transport, EveryMessageTypeRoundTripsOnItsOwnChannel) {
  expectRoundTrip(sampleJointState(3), "RUN1_STATE");
  expectRoundTrip(sampleJointCommand(3), "RUN1_COMMAND");
  expectRoundTrip(sampleForce(3), "RUN1_FORCE");
  expectRoundTrip(sampleSetpoint(3), "RUN1_SETPOINT");
  expectRoundTrip(sampleGains(3), "RUN1_GAINS");
  expectRoundTrip(sampleIkStatus(3), "RUN1_IK_STATUS");
  expectRoundTrip(sampleProcessStatus(3), "RUN1_HEARTBEAT");
  expectRoundTrip(sampleRunControl(3), "RUN1_RUN_CONTROL");
  expectRoundTrip(sampleRunDescription(3), "RUN1_DESCRIPTION");
}

// lcm-gen resizes an array only for a count other than 0: a subscription's reused message must not
// keep the previous message's elements (a hostile set-point with a force made every later one look
// wrongly sized to the IK).
TEST(Transport, AnEmptyArrayAfterAFullOneArrivesEmpty) {
  Bus bus("memq://", "RUN1_");
  std::vector<size_t> force_sizes, joint_counts;
  Subscription setpoints = bus.subscribe<handarm::setpoint_t>(
      [&](const handarm::setpoint_t& m) { force_sizes.push_back(m.f_d.size()); }, kUnboundedQueue);
  Subscription states = bus.subscribe<handarm::joint_state_t>(
      [&](const handarm::joint_state_t& m) {
        joint_counts.push_back(m.position.size() + m.velocity.size() + m.effort.size());
      },
      kUnboundedQueue);
  handarm::setpoint_t with_force = sampleSetpoint(1);
  handarm::setpoint_t without_force = with_force;
  without_force.force_dim = 0;
  without_force.f_d.clear();
  handarm::joint_state_t state = sampleJointState(1);
  handarm::joint_state_t no_joints = state;
  no_joints.num_joints = 0;
  no_joints.position.clear();
  no_joints.velocity.clear();
  no_joints.effort.clear();
  for (const auto* setpoint : {&with_force, &without_force}) bus.publish(*setpoint);
  for (const auto* message : {&state, &no_joints}) bus.publish(*message);
  while (bus.handle(std::chrono::milliseconds(0))) {
  }
  EXPECT_EQ(force_sizes, (std::vector<size_t>{with_force.f_d.size(), 0}));
  EXPECT_EQ(joint_counts, (std::vector<size_t>{9, 0}));
}

// memq:// keeps LCM's semantics without LCM: publishing order across channels, a message published by a
// handler after the ones already waiting, queue capacities, and a descriptor readable while a message waits.
TEST(Transport, MemqKeepsLcmsOrderCapacitiesAndDescriptor) {
  Bus bus("memq://", "RUN_");
  std::vector<std::string> order;
  int bounded = 0;
  Subscription all = bus.subscribeRun(
      [&](const RawMessage& m) {
        order.push_back(m.channel);
        if (m.channel == "RUN_STATE") bus.publish(sampleJointCommand(0));  // an answer, queued behind the rest
      },
      kUnboundedQueue);
  Subscription few = bus.subscribe<handarm::gains_t>([&](const handarm::gains_t&) { ++bounded; }, 2);
  pollfd readable{bus.fileDescriptor(), POLLIN, 0};
  EXPECT_EQ(poll(&readable, 1, 0), 0);
  bus.publish(sampleJointState(0));
  EXPECT_EQ(poll(&readable, 1, 0), 1);
  for (int tick = 0; tick < 5; ++tick) bus.publish(sampleGains(tick));
  EXPECT_EQ(bus.handlePending(), 7);
  EXPECT_EQ(poll(&readable, 1, 0), 0);
  EXPECT_EQ(order, (std::vector<std::string>{"RUN_STATE", "RUN_GAINS", "RUN_GAINS", "RUN_GAINS", "RUN_GAINS",
                                             "RUN_GAINS", "RUN_COMMAND"}));
  EXPECT_EQ(bounded, 2);  // a burst of 5 into a queue of 2
  EXPECT_FALSE(bus.handle(10ms));
}

TEST(Transport, FieldsSurviveTheWire) {
  Bus bus("memq://", "");
  handarm::force_t received;
  Subscription s = bus.subscribe<handarm::force_t>([&](const handarm::force_t& m) { received = m; }, 1);
  bus.publish(sampleForce(9));
  ASSERT_TRUE(bus.handle(100ms));
  ASSERT_EQ(received.sensors.size(), 2u);
  EXPECT_EQ(received.sensors[1].name, "thumb_tip");
  EXPECT_DOUBLE_EQ(received.sensors[1].torque_base[2], -1.03);
  EXPECT_TRUE(received.sensors[0].contact);
  EXPECT_FALSE(received.sensors[1].contact);
  EXPECT_EQ(received.utime, 9000);
}

TEST(Transport, DecodeRunMessageFindsTheTypeByFingerprint) {
  const std::vector<uint8_t> bytes = encoded(sampleIkStatus(5));
  std::string type_name;
  const bool decoded = transport::decodeRunMessage(bytes.data(), static_cast<int>(bytes.size()), [&](const auto& m) {
    type_name = std::decay_t<decltype(m)>::getTypeName();
  });
  EXPECT_TRUE(decoded);
  EXPECT_EQ(type_name, "ik_status_t");
  const uint8_t garbage[12] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  EXPECT_FALSE(transport::decodeRunMessage(garbage, sizeof garbage, [&](const auto&) { FAIL(); }));
  EXPECT_FALSE(
      transport::decodeRunMessage(bytes.data(), static_cast<int>(bytes.size()) - 1, [&](const auto&) { FAIL(); }));
}

TEST(Transport, APrefixSeesOnlyItsOwnRun) {
  Bus bus("memq://", "RUN1_");
  int states = 0;
  std::vector<std::string> run_channels;
  Subscription typed = bus.subscribe<handarm::joint_state_t>([&](const handarm::joint_state_t&) { ++states; }, 0);
  Subscription raw = bus.subscribeRun([&](const RawMessage& m) { run_channels.push_back(m.channel); }, 0);
  const std::vector<uint8_t> bytes = encoded(sampleJointState(1));
  for (const char* channel : {"RUN2_STATE", "RUN1_STATEX", "XRUN1_STATE", "RUN1_STATE"}) {
    bus.publishRaw(channel, bytes.data(), static_cast<int>(bytes.size()));
  }
  bus.handlePending();
  EXPECT_EQ(states, 1);
  EXPECT_EQ(run_channels, (std::vector<std::string>{"RUN1_STATEX", "RUN1_STATE"}));
}

TEST(Transport, RegexMetacharactersAreEscaped) {
  EXPECT_EQ(transport::escapeRegex("A.B*C"), "A\\.B\\*C");
  Bus bus("memq://", "");
  std::vector<std::string> seen;
  Subscription s = bus.subscribeRegex(
      transport::escapeRegex("A.B"), [&](const RawMessage& m) { seen.push_back(m.channel); }, 0);
  const uint8_t byte = 0;
  bus.publishRaw("AXB", &byte, 1);
  bus.publishRaw("A.B", &byte, 1);
  bus.handlePending();
  EXPECT_EQ(seen, std::vector<std::string>{"A.B"});
}

TEST(Transport, UndecodableBytesAreCountedNotDelivered) {
  Bus bus("memq://", "P_");
  int delivered = 0;
  Subscription s = bus.subscribe<handarm::gains_t>([&](const handarm::gains_t&) { ++delivered; }, 0);
  const std::vector<uint8_t> wrong_type = encoded(sampleJointState(0));
  bus.publishRaw("P_GAINS", wrong_type.data(), static_cast<int>(wrong_type.size()));
  bus.publish(sampleGains(1));
  bus.handlePending();
  EXPECT_EQ(delivered, 1);
  EXPECT_EQ(bus.decodeFailures(), 1);
}

// The bytes of `message` with the big-endian int32 at `offset` replaced by `value`.
template <class Message>
std::vector<uint8_t> withInt32(const Message& message, size_t offset, int32_t value) {
  std::vector<uint8_t> bytes = encoded(message);
  const auto u = static_cast<uint32_t>(value);
  for (size_t i = 0; i < 4; ++i) bytes.at(offset + i) = static_cast<uint8_t>(u >> (24 - 8 * i));
  return bytes;
}

bool decodesAsRunMessage(const std::vector<uint8_t>& bytes) {
  return transport::decodeRunMessage(bytes.data(), static_cast<int>(bytes.size()), [](const auto&) {});
}

// Where the samples' first size field sits: after fingerprint, utime, run_id ("run-a": length and 6
// bytes) and tick.
constexpr size_t kFirstCountOffset = 8 + 8 + 4 + sizeof("run-a") + 8;

// lcm-gen's decode would resize each array to the count first, and its bounds check (8 * count in an
// int) overflows from 2^28 on, so that it read past the buffer: a 42-byte message did so under ASan.
TEST(Transport, SizeFieldsTheBytesCannotHoldAreRefused) {
  ASSERT_TRUE(decodesAsRunMessage(encoded(sampleJointState(1))));
  for (const int32_t count : {4, -1, 1 << 28, 1 << 30, INT32_MAX}) {
    EXPECT_FALSE(decodesAsRunMessage(withInt32(sampleJointState(1), kFirstCountOffset, count))) << count;
    EXPECT_FALSE(decodesAsRunMessage(withInt32(sampleJointCommand(1), kFirstCountOffset, count))) << count;
    EXPECT_FALSE(decodesAsRunMessage(withInt32(sampleForce(1), kFirstCountOffset, count))) << count;
    EXPECT_FALSE(decodesAsRunMessage(withInt32(sampleSetpoint(1), kFirstCountOffset, count))) << count;
    // force_dim, after task_dim's two arrays of 3
    EXPECT_FALSE(decodesAsRunMessage(withInt32(sampleSetpoint(1), kFirstCountOffset + 4 + 6 * 8, count))) << count;
  }
  Bus bus("memq://", "P_");
  int delivered = 0;
  Subscription s = bus.subscribe<handarm::joint_state_t>([&](const handarm::joint_state_t&) { ++delivered; }, 0);
  const std::vector<uint8_t> huge = withInt32(sampleJointState(1), kFirstCountOffset, 1 << 28);
  bus.publishRaw("P_STATE", huge.data(), static_cast<int>(huge.size()));
  bus.handlePending();
  EXPECT_EQ(delivered, 0);
  EXPECT_EQ(bus.decodeFailures(), 1);
}

// A string's length counts its NUL; on one below 1 lcm-gen's decode throws std::length_error, and on
// INT32_MIN (length - 1 overflows) it copies 2 GB from the buffer (found by fuzz_lcm_messages).
TEST(Transport, AStringLengthBelowOneIsRefused) {
  EXPECT_FALSE(decodesAsRunMessage(withInt32(sampleIkStatus(1), 16, INT32_MIN)));
  for (const int32_t length : {0, -1, INT32_MIN}) {
    EXPECT_FALSE(decodesAsRunMessage(withInt32(sampleGains(1), 16, length))) << length;
    const std::vector<uint8_t> name_length = withInt32(sampleForce(1), kFirstCountOffset + 4, length);
    EXPECT_FALSE(decodesAsRunMessage(name_length)) << length;
    Bus bus("memq://", "P_");
    Subscription s = bus.subscribe<handarm::force_t>([](const handarm::force_t&) { FAIL(); }, 0);
    bus.publishRaw("P_FORCE", name_length.data(), static_cast<int>(name_length.size()));
    bus.handlePending();
    EXPECT_EQ(bus.decodeFailures(), 1);
  }
}

// The run description's string arrays: every cut of it, and counts its bytes cannot hold, are refused.
TEST(Transport, ARunDescriptionDecodesOnlyWhole) {
  const std::vector<uint8_t> bytes = encoded(sampleRunDescription(1));
  ASSERT_TRUE(decodesAsRunMessage(bytes));
  for (size_t size = 0; size < bytes.size(); ++size) {
    EXPECT_FALSE(decodesAsRunMessage(std::vector<uint8_t>(bytes.begin(), bytes.begin() + static_cast<long>(size))))
        << size;
  }
  // num_joints: after the header, scenario ("planar"), config_sha256 (64 digits), tick_period, last_tick
  const size_t num_joints = kFirstCountOffset + 4 + sizeof("planar") + 4 + 65 + 8 + 8;
  ASSERT_EQ(withInt32(sampleRunDescription(1), num_joints, 2), bytes);
  for (const int32_t count : {3, -1, 1 << 28, INT32_MAX}) {
    EXPECT_FALSE(decodesAsRunMessage(withInt32(sampleRunDescription(1), num_joints, count))) << count;
  }
}

TEST(Transport, AnEndedSubscriptionDeliversNothing) {
  Bus bus("memq://", "");
  int delivered = 0;
  {
    Subscription s = bus.subscribe<handarm::gains_t>([&](const handarm::gains_t&) { ++delivered; }, 0);
    bus.publish(sampleGains(1));
    bus.handlePending();
  }
  bus.publish(sampleGains(2));
  bus.handlePending();
  EXPECT_EQ(delivered, 1);
}

TEST(Transport, AHandlersExceptionComesOutOfHandleNotThroughLcm) {
  Bus bus("memq://", "");
  Subscription s = bus.subscribe<handarm::gains_t>(
      [](const handarm::gains_t& m) { throw std::runtime_error("bad gains at tick " + std::to_string(m.tick)); }, 0);
  bus.publish(sampleGains(6));
  try {
    bus.handle(100ms);
    ADD_FAILURE() << "the handler's exception was lost";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "bad gains at tick 6");
  }
  EXPECT_FALSE(bus.handle(10ms));  // reported once
}

TEST(Transport, HandleTimesOutWhenNothingArrives) {
  Bus bus("memq://", "");
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(bus.handle(50ms));
  EXPECT_GE(std::chrono::steady_clock::now() - start, 45ms);
  EXPECT_GE(bus.fileDescriptor(), 0);
}

TEST(Transport, DefaultUrlIsHostOnlyOnTheRunsPort) {
  EXPECT_EQ(transport::defaultUrl(7701), "udpm://239.255.76.67:7701?ttl=0");
}

TEST(Transport, AReceiveBufferIsAddedOnlyWhereItMeansSomething) {
  EXPECT_EQ(transport::withReceiveBuffer("udpm://239.255.76.67:7701?ttl=0", 4096),
            "udpm://239.255.76.67:7701?ttl=0&recv_buf_size=4096");
  EXPECT_EQ(transport::withReceiveBuffer("udpm://239.255.76.67:7701", 4096),
            "udpm://239.255.76.67:7701?recv_buf_size=4096");
  EXPECT_EQ(transport::withReceiveBuffer("udpm://239.255.76.67:7701?recv_buf_size=1", 4096),
            "udpm://239.255.76.67:7701?recv_buf_size=1");
  EXPECT_EQ(transport::withReceiveBuffer("memq://", 4096), "memq://");
}

void expectError(const std::function<void()>& action, const std::string& expected_text) {
  try {
    action();
    ADD_FAILURE() << "no TransportError; expected one containing: " << expected_text;
  } catch (const TransportError& e) {
    EXPECT_NE(std::string(e.what()).find(expected_text), std::string::npos) << e.what();
  }
}

// The delivery ports of a run (channels.hpp): the same group and options, the port moved up.
TEST(Transport, DeliveryPortsAreTheRunsPortPlusTheirOffset) {
  EXPECT_EQ(transport::udpmPort("udpm://239.255.76.67:7667?ttl=0"), 7667);
  EXPECT_EQ(transport::udpmPort("udpm://239.255.76.67"), 7667);  // LCM's default port
  EXPECT_EQ(transport::udpmPort("memq://"), -1);
  EXPECT_EQ(transport::withPortOffset("udpm://239.255.76.67:7667?ttl=1&recv_buf_size=4096", 4),
            "udpm://239.255.76.67:7671?ttl=1&recv_buf_size=4096");
  EXPECT_EQ(transport::withPortOffset("udpm://239.255.76.68?ttl=0", 2), "udpm://239.255.76.68:7669?ttl=0");
  EXPECT_EQ(transport::withPortOffset("udpm://", 1), "udpm://239.255.76.67:7668");
  EXPECT_EQ(transport::deliveryPortOffset("COMMAND"), 4);
  EXPECT_EQ(transport::deliveryPortOffset("GAINS"), 0);
  EXPECT_EQ(transport::deliveryPortOffset("CAMERA"), 0);
}

TEST(Transport, BadInputIsReportedByName) {
  expectError([] { transport::defaultUrl(0); },
              "LCM port 0 is outside 1..65530 (a run also uses the 5 ports after its own)");
  expectError([] { transport::defaultUrl(65531); }, "LCM port 65531 is outside 1..65530");
  expectError([] { transport::parseRunUrl("udpm://239.255.76.67:65533?ttl=0"); },
              "the port must be a number in 1..65530 (a run also uses the 5 ports after its own)");
  expectError([] { transport::parseRunUrl("udpm://239.255.76.67:x?ttl=0"); }, "the port must be a number");
  expectError([] { Bus("memq://", "run-1"); }, "channel prefix 'run-1'");
  expectError([] { Bus("bogus://nowhere", ""); }, "cannot open LCM URL 'bogus://nowhere'");
  expectError([] { Bus("", ""); }, "empty LCM URL");
  expectError(
      [] {
        Bus bus("memq://", "");
        Subscription s = bus.subscribeRegex(
            "X", [](const RawMessage&) {}, -1);
      },
      "queue capacity -1 for 'X' is negative");
  expectError(
      [] {
        Bus bus("memq://", "");
        handarm::joint_state_t inconsistent = sampleJointState(0);
        inconsistent.num_joints = 5;  // the arrays hold 3
        bus.publish(inconsistent);
      },
      "cannot publish a joint_state_t: num_joints 5 but position holds 3");
  expectError(
      [] {
        Bus bus("memq://", "");
        handarm::setpoint_t inconsistent = sampleSetpoint(0);
        inconsistent.f_d.clear();
        bus.publish(inconsistent);
      },
      "cannot publish a setpoint_t: force_dim 1 but f_d holds 0");
}

TEST(Transport, ResolveUrlFallsBackToTheEnvironmentAndNeverToLcmsDefault) {
  EXPECT_EQ(transport::resolveUrl("memq://"), "memq://");
  setenv("LCM_DEFAULT_URL", "udpm://239.255.76.67:7702?ttl=0", 1);
  EXPECT_EQ(transport::resolveUrl(""), "udpm://239.255.76.67:7702?ttl=0");
  unsetenv("LCM_DEFAULT_URL");
  expectError([] { transport::resolveUrl(""); }, "no LCM URL");
}

// For lcm-spy and lcm-logplayer-gui: every type compiled into build/share/java/handarm_lcmtypes.jar.
TEST(LcmTypes, TheJavaJarHoldsEveryType) {
  if (std::string(HANDARM_LCMTYPES_JAR).empty()) GTEST_SKIP() << "built without a JDK";
  const CommandResult listing = runCommand({HANDARM_JAR_TOOL, "tf", HANDARM_LCMTYPES_JAR});
  ASSERT_EQ(listing.exit_code, 0) << listing.err;
  for (const char* type :
       {"joint_state_t", "joint_command_t", "force_sensor_t", "force_t", "setpoint_t", "gains_t", "ik_status_t",
        "process_status_t", "run_control_t", "mac_rejections_t", "run_description_t"}) {
    EXPECT_NE(listing.out.find("handarm/" + std::string(type) + ".class"), std::string::npos) << type;
  }
}

}  // namespace
}  // namespace handarm::test
