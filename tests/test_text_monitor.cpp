// handarm-run spy --text's monitor: what it shows of a run's messages, signed or not, and the rates.
#include "handarm/runtime/text_monitor.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "handarm/transport/message_authentication.hpp"
#include "lcm_samples.hpp"

namespace handarm::runtime {
namespace {

using test::encoded;

constexpr int64_t kStart = 1'000'000'000;

template <class Message>
void take(TextMonitor& monitor, const std::string& channel, const Message& message) {
  const std::vector<uint8_t> bytes = encoded(message);
  monitor.take(channel, bytes.data(), static_cast<int>(bytes.size()));
}

// 200 ticks of a run in one second: states, commands, IK statuses (the last one's error and phase), gains.
void feedASecond(TextMonitor& monitor) {
  for (int64_t tick = 0; tick < 200; ++tick) {
    handarm::joint_state_t state = test::sampleJointState(tick);
    state.utime = 5000 * tick;
    take(monitor, "RUN_A_STATE", state);
    take(monitor, "RUN_A_COMMAND", test::sampleJointCommand(tick));
    handarm::ik_status_t status = test::sampleIkStatus(tick);
    status.tracking_error = 4.125e-4;
    status.status = tick < 100 ? "finger" : "arm";
    take(monitor, "RUN_A_IK_STATUS", status);
    take(monitor, "RUN_A_GAINS", test::sampleGains(tick));
  }
}

TEST(TextMonitor, ShowsTheRunsTimeTickErrorPhaseGainsAndEachChannelsRate) {
  TextMonitor monitor("RUN_A_", false, kStart);
  EXPECT_EQ(monitor.screen(kStart + 500'000),
            (std::vector<std::string>{"waiting for a run's messages",
                                      "processes: no heartbeat yet  (unverified: give --key-file to check the "
                                      "messages' MAC)",
                                      "channel                          rate/s   messages  last tick"}));
  take(monitor, "RUN_A_DESCRIPTION", test::sampleRunDescription(0));
  feedASecond(monitor);
  take(monitor, "RUN_A_HEARTBEAT", test::sampleProcessStatus(199));
  handarm::process_status_t plant = test::sampleProcessStatus(199);
  plant.name = "plant";
  plant.state = "exited";
  plant.exit_code = 3;
  take(monitor, "RUN_A_HEARTBEAT", plant);
  const std::vector<std::string> screen = monitor.screen(kStart + 1'500'000);
  EXPECT_EQ(screen, (std::vector<std::string>{
                        "run run-a (planar)  t 0.995 s  tick 199 of 800  error 0.412 mm  phase arm  arm_only α 0.00 "
                        "1.00 0.50",
                        "processes: ik running, plant exited 3  (unverified: give --key-file to check the messages' "
                        "MAC)",
                        "channel                          rate/s   messages  last tick",
                        "COMMAND                           200.0        200        199",
                        "DESCRIPTION                         1.0          1          0",
                        "GAINS                             200.0        200        199",
                        "HEARTBEAT                           2.0          2        199",
                        "IK_STATUS                         200.0        200        199",
                        "STATE                             200.0        200        199"}));
  // Nothing for half a second: the rates fall to 0; the run's STOP is said.
  take(monitor, "RUN_A_RUN_CONTROL", test::sampleRunControl(199));
  EXPECT_EQ(monitor.line(kStart + 2'000'000),
            "run run-a (planar)  t 0.995 s  tick 199 of 800  error 0.412 mm  phase arm  arm_only α 0.00 1.00 0.50  "
            "stopped: scenario complete, \"all\" done  COMMAND 0/s  DESCRIPTION 0/s  GAINS 0/s  HEARTBEAT 0/s  "
            "IK_STATUS 0/s  RUN_CONTROL 2/s  STATE 0/s");
}

// Without the key a signed message is read past its trailer, as lcm-spy reads it; bytes of no run type and
// another run's channels count for their channel alone, under their whole name.
TEST(TextMonitor, ReadsSignedMessagesWithoutTheKeyAndCountsWhatItCannotRead) {
  TextMonitor monitor("", false, kStart);
  std::vector<uint8_t> signed_state = encoded(test::sampleJointState(7));
  const size_t payload = signed_state.size();
  signed_state.resize(payload + transport::kTrailerBytes);
  transport::MessageSigner(transport::newRunKey()).sign("RUN_A_STATE", signed_state.data(), payload);
  monitor.take("RUN_A_STATE", signed_state.data(), static_cast<int>(signed_state.size()));
  const std::string garbage = "not an LCM message";
  monitor.take("RUN_A_COMMAND", garbage.data(), static_cast<int>(garbage.size()));
  take(monitor, "RUN_B_GAINS", test::sampleGains(3));
  const std::vector<std::string> screen = monitor.screen(kStart + 1'000'000);
  ASSERT_EQ(screen.size(), 6u);
  EXPECT_EQ(screen[0], "run run-a  t 0.007 s  tick 7");
  EXPECT_EQ(screen[3], "RUN_A_COMMAND                       1.0          1         -1");
  EXPECT_EQ(screen[4], "STATE                               1.0          1          7");
  EXPECT_EQ(screen[5], "RUN_B_GAINS                         1.0          1          3");
}

TEST(TextMonitor, WithTheKeySaysWhatTheBusRefused) {
  TextMonitor monitor("RUN_A_", true, kStart);
  monitor.setRejections("3 forged, 1 replayed");
  EXPECT_EQ(monitor.screen(kStart)[1],
            "processes: no heartbeat yet  (verified with the run's key; refused: 3 forged, 1 replayed)");
  EXPECT_EQ(monitor.line(kStart), "waiting for a run's messages  refused: 3 forged, 1 replayed");
}

}  // namespace
}  // namespace handarm::runtime
