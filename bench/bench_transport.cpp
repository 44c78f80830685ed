// What the run's MAC costs per message (message_authentication.hpp): signing one message and checking one, for
// the state of the Puma + finger (9 joints, the default run's largest message per tick) and of a 43-joint robot
// (the G1 of configs/real/), against issue 27's 1 us per message. The lockstep cost of the whole run, signed
// against unsigned, is tools/bench_runtime.sh's (mode processes_unsigned).
#include <benchmark/benchmark.h>

#include <cstdint>
#include <string>
#include <vector>

#include "handarm/joint_state_t.hpp"
#include "handarm/transport/message_authentication.hpp"

namespace {

using handarm::transport::kTrailerBytes;

// An encoded joint state of `joints` joints with room for its trailer.
std::vector<uint8_t> encodedState(int joints, size_t& payload_size) {
  handarm::joint_state_t state;
  state.utime = 123456789;
  state.run_id = "puma_finger_line-12345";
  state.tick = 812;
  state.num_joints = joints;
  state.position.assign(static_cast<size_t>(joints), 0.25);
  state.velocity.assign(static_cast<size_t>(joints), -0.5);
  state.effort.assign(static_cast<size_t>(joints), 1.5);
  payload_size = static_cast<size_t>(state.getEncodedSize());
  std::vector<uint8_t> bytes(payload_size + kTrailerBytes);
  state.encode(bytes.data(), 0, static_cast<int>(payload_size));
  return bytes;
}

void sign(benchmark::State& state) {
  size_t payload_size = 0;
  std::vector<uint8_t> message = encodedState(static_cast<int>(state.range(0)), payload_size);
  handarm::transport::MessageSigner signer(handarm::transport::newRunKey());
  const std::string channel = "PUMA_FINGER_LINE_12345_STATE";
  for (auto _ : state) {
    signer.sign(channel, message.data(), payload_size);
    benchmark::DoNotOptimize(message.data());
  }
  state.counters["bytes"] = static_cast<double>(message.size());
}

// A message signed and checked, as between two processes: the check's cost is this less sign's. (The counter
// refuses a message checked twice, so each check needs a message signed after the last one.)
void signAndVerify(benchmark::State& state) {
  size_t payload_size = 0;
  std::vector<uint8_t> message = encodedState(static_cast<int>(state.range(0)), payload_size);
  const handarm::transport::RunKey key = handarm::transport::newRunKey();
  handarm::transport::MessageSigner signer(key);
  handarm::transport::MessageVerifier verifier(key);
  const std::string channel = "PUMA_FINGER_LINE_12345_STATE";
  int64_t refused = 0;
  for (auto _ : state) {
    signer.sign(channel, message.data(), payload_size);
    refused += verifier.verify(0, channel, message.data(), static_cast<int>(message.size())) !=
               handarm::transport::MessageVerifier::Verdict::kAccepted;
  }
  if (refused > 0) state.SkipWithError("a signed message was refused");
  state.counters["bytes"] = static_cast<double>(message.size());
}

}  // namespace

BENCHMARK(sign)->Name("mac/sign/state")->Arg(9)->Arg(43)->Unit(benchmark::kNanosecond);
BENCHMARK(signAndVerify)->Name("mac/sign_and_verify/state")->Arg(9)->Arg(43)->Unit(benchmark::kNanosecond);
BENCHMARK_MAIN();
