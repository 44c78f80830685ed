// Messages only the run can send (message_authentication.hpp): the MAC of RFC 7693's keyed BLAKE2b over the
// channel and payload, the sender's counter against replays, the key files; and a keyed Bus over real UDP
// multicast (ttl=0, in ctest's private network namespace) that takes its run's messages and counts the rest.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <lcm/lcm-cpp.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "handarm/transport/bus.hpp"
#include "handarm/transport/message_authentication.hpp"
#include "lcm_samples.hpp"
#include "run_command.hpp"

namespace handarm::test {
namespace {

namespace fs = std::filesystem;
using transport::Bus;
using transport::MessageSigner;
using transport::MessageVerifier;
using transport::RunKey;
using transport::Subscription;
using Verdict = transport::MessageVerifier::Verdict;
using namespace std::chrono_literals;

// The whole message of the TransportError `action` throws.
void expectThrowsWithMessage(const std::function<void()>& action, const std::string& message) {
  try {
    action();
    ADD_FAILURE() << "no TransportError; expected: " << message;
  } catch (const transport::TransportError& e) {
    EXPECT_EQ(std::string(e.what()), message);
  }
}

// An empty folder of its own for a test.
fs::path freshFolder(const std::string& name) {
  const fs::path folder = fs::temp_directory_path() / ("handarm_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(folder);
  fs::create_directories(folder);
  return folder;
}

RunKey countingKey() {
  RunKey key;
  for (size_t i = 0; i < key.size(); ++i) key[i] = static_cast<uint8_t>(i);
  return key;
}

std::string hex(const uint8_t* bytes, size_t size) {
  std::string text;
  char digits[3];
  for (size_t i = 0; i < size; ++i) {
    std::snprintf(digits, sizeof digits, "%02x", bytes[i]);
    text += digits;
  }
  return text;
}

std::vector<uint8_t> signedMessage(MessageSigner& signer, const std::string& channel, const std::string& payload) {
  std::vector<uint8_t> message(payload.begin(), payload.end());
  message.resize(payload.size() + transport::kTrailerBytes);
  signer.sign(channel, message.data(), payload.size());
  return message;
}

Verdict verify(MessageVerifier& verifier, const std::string& channel, const std::vector<uint8_t>& message,
               int stream = 0) {
  return verifier.verify(stream, channel, message.data(), static_cast<int>(message.size()));
}

// The same vector as python/tests/test_authentication.py, from Python's hashlib.blake2b(data, key=key,
// digest_size=32): a signer in another language that passes both agrees with the run's.
TEST(MessageAuthentication, TheTagIsKeyedBlake2bOverTheChannelPayloadSenderAndCounter) {
  const std::string payload = "abc";
  const auto tag = transport::messageTag(countingKey(), "RUN_STATE", reinterpret_cast<const uint8_t*>(payload.data()),
                                         payload.size(), 0x0102030405060708, 1);
  EXPECT_EQ(hex(tag.data(), tag.size()), "6a84c8fec493fe0d0cc749df0dde476a35bb229b2df5db5cb70754ce5aaed802");
}

TEST(MessageAuthentication, AVerifierTakesEachSignedMessageOnceAndRefusesEveryChangedByte) {
  MessageSigner signer(countingKey());
  MessageVerifier verifier(countingKey());
  const std::vector<uint8_t> first = signedMessage(signer, "RUN_STATE", "a joint state");
  const std::vector<uint8_t> second = signedMessage(signer, "RUN_STATE", "the next one");
  EXPECT_EQ(verify(verifier, "RUN_STATE", first), Verdict::kAccepted);
  EXPECT_EQ(verify(verifier, "RUN_STATE", first), Verdict::kReplayed);
  EXPECT_EQ(verify(verifier, "RUN_STATE", second), Verdict::kAccepted);
  EXPECT_EQ(verify(verifier, "RUN_STATE", first), Verdict::kReplayed);  // older than the last taken
  // Each stream (socket) keeps its own order: the same message is new on another one.
  EXPECT_EQ(verify(verifier, "RUN_STATE", first, 1), Verdict::kAccepted);
  const std::vector<uint8_t> third = signedMessage(signer, "RUN_STATE", "a third");
  for (size_t byte = 0; byte < third.size(); ++byte) {  // payload, sender, counter and tag
    std::vector<uint8_t> changed = third;
    changed[byte] ^= 0x01;
    EXPECT_EQ(verify(verifier, "RUN_STATE", changed), Verdict::kBadTag) << "byte " << byte;
  }
  EXPECT_EQ(verify(verifier, "RUN_COMMAND", third), Verdict::kBadTag);  // the channel is signed too
  EXPECT_EQ(verify(verifier, "RUN_STATE", std::vector<uint8_t>(third.begin(), third.end() - 1)), Verdict::kBadTag);
  EXPECT_EQ(verify(verifier, "RUN_STATE", std::vector<uint8_t>(10, 0)), Verdict::kBadTag);  // shorter than a trailer
  EXPECT_EQ(verify(verifier, "RUN_STATE", third), Verdict::kAccepted);
}

TEST(MessageAuthentication, AnotherKeyOrAnotherSignersCountersAreNoPassage) {
  MessageSigner ours(countingKey());
  MessageSigner theirs(transport::newRunKey());
  MessageVerifier verifier(countingKey());
  EXPECT_EQ(verify(verifier, "RUN_STATE", signedMessage(theirs, "RUN_STATE", "x")), Verdict::kBadTag);
  // Two senders of the run count on their own: neither's counter refuses the other's messages.
  MessageSigner also_ours(countingKey());
  for (int i = 0; i < 3; ++i)
    EXPECT_EQ(verify(verifier, "RUN_STATE", signedMessage(ours, "RUN_STATE", "a")), Verdict::kAccepted);
  EXPECT_EQ(verify(verifier, "RUN_STATE", signedMessage(also_ours, "RUN_STATE", "b")), Verdict::kAccepted);
  EXPECT_NE(ours.sender(), also_ours.sender());
}

TEST(RunKeyFiles, ANewKeyFileIsPrivateAndReadsBack) {
  const fs::path folder = freshFolder("run_key_files");
  const std::string path = (folder / "lab.key").string();
  transport::writeNewRunKeyFile(path);
  struct stat status {};
  ASSERT_EQ(stat(path.c_str(), &status), 0);
  EXPECT_EQ(status.st_mode & 0777, 0600u);
  const RunKey key = transport::readRunKeyFile(path);
  std::ifstream file(path);
  std::string text;
  std::getline(file, text);
  EXPECT_EQ(text, transport::runKeyHex(key));
  EXPECT_NE(transport::readRunKeyFile(path), RunKey{});
  expectThrowsWithMessage([&] { transport::writeNewRunKeyFile(path); },
                          path + ": exists already (a key file is never overwritten: remove it, or give another name)");
}

TEST(RunKeyFiles, AKeyFileOthersMayReadOrThatHoldsNoKeyIsRefusedByName) {
  const fs::path folder = freshFolder("run_key_refusals");
  const std::string path = (folder / "lab.key").string();
  transport::writeNewRunKeyFile(path);
  chmod(path.c_str(), 0644);
  expectThrowsWithMessage([&] { transport::readRunKeyFile(path); },
                          path + ": the key file may be read or written by other users (mode 0644): chmod 600 " + path);
  chmod(path.c_str(), 0600);
  for (const std::string& text : std::vector<std::string>{"", "abc\n", std::string(64, 'g'), std::string(66, 'a')}) {
    std::ofstream(path, std::ios::trunc) << text;
    expectThrowsWithMessage([&] { transport::readRunKeyFile(path); },
                            path + ": a key file holds 64 hex digits (make one with 'handarm-run key " + path + "')");
  }
  const std::string missing = (folder / "none.key").string();
  expectThrowsWithMessage([&] { transport::readRunKeyFile(missing); },
                          missing + ": cannot open the key file (No such file or directory)");
  expectThrowsWithMessage([&] { transport::readRunKeyFile(folder.string()); },
                          folder.string() + ": the key file is not a regular file");
}

// How handarm-run hands the key to its children: an in-memory file of mode 0600, opened as /dev/fd/N.
TEST(RunKeyFiles, AnInheritedMemoryFileReadsAsAKeyFile) {
  const int fd = memfd_create("key", MFD_CLOEXEC);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(fchmod(fd, 0600), 0);
  const std::string text = transport::runKeyHex(countingKey()) + "\n";
  ASSERT_EQ(write(fd, text.data(), text.size()), static_cast<ssize_t>(text.size()));
  EXPECT_EQ(transport::readRunKeyFile("/dev/fd/" + std::to_string(fd)), countingKey());
  close(fd);
}

// lcm-spy decodes a message by its type's constructor from a DataInput, which reads the fields and leaves what
// follows: a signed message shows as the message it signs.
TEST(MessageAuthentication, LcmSpysJavaDecoderReadsASignedMessage) {
  if (std::string(HANDARM_LCMTYPES_JAR).empty() || std::string(HANDARM_JAVA).empty()) {
    GTEST_SKIP() << "built without a JDK";
  }
  const fs::path folder = freshFolder("java_decode");
  handarm::joint_state_t state = sampleJointState(812);
  std::vector<uint8_t> message(static_cast<size_t>(state.getEncodedSize()) + transport::kTrailerBytes);
  state.encode(message.data(), 0, state.getEncodedSize());
  MessageSigner(countingKey()).sign("RUN_STATE", message.data(), static_cast<size_t>(state.getEncodedSize()));
  std::ofstream(folder / "state.bin", std::ios::binary)
      .write(reinterpret_cast<const char*>(message.data()), static_cast<std::streamsize>(message.size()));
  std::ofstream(folder / "Decode.java") << R"(public class Decode {
  public static void main(String[] args) throws Exception {
    byte[] data = java.nio.file.Files.readAllBytes(java.nio.file.Paths.get(args[0]));
    handarm.joint_state_t state = handarm.joint_state_t.class.getConstructor(java.io.DataInput.class)
        .newInstance(new lcm.lcm.LCMDataInputStream(data, 0, data.length));
    System.out.println(state.tick + " " + state.num_joints + " " + state.position[1]);
  }
})";
  const CommandResult decoded =
      runCommand({HANDARM_JAVA, "-cp", std::string(HANDARM_LCM_JAR) + ":" + HANDARM_LCMTYPES_JAR,
                  (folder / "Decode.java").string(), (folder / "state.bin").string()});
  ASSERT_EQ(decoded.exit_code, 0) << decoded.err;
  std::ostringstream expected;
  expected << state.tick << " " << state.num_joints << " " << state.position[1];
  EXPECT_EQ(decoded.out.substr(0, decoded.out.find('\n')), expected.str()) << decoded.out;
}

// Handles until `done` or 1 s without a message.
template <class Done>
void handleUntil(Bus& bus, Done done) {
  while (!done() && bus.handle(1000ms)) {
  }
}

struct Received {
  int states = 0;
  std::vector<std::vector<uint8_t>> raw;  // what an unkeyed observer saw: trailers included
};

TEST(AuthenticatedBus, TakesTheRunsMessagesAndCountsTheUnsignedForgedAndReplayedOnes) {
  const std::string url = transport::defaultUrl(7831);
  Bus run(url, "RUN_", transport::Listen::kOwnPorts, countingKey());
  Bus process(url, "RUN_", transport::Listen::kOwnPorts, countingKey());
  Bus observer(url, "RUN_", transport::Listen::kRunPort, countingKey());
  Bus sniffer(url, "RUN_", transport::Listen::kRunPort);  // without the key: sees the bytes as sent
  Bus outsider(url, "RUN_");                              // signs nothing
  Bus forger(url, "RUN_", transport::Listen::kOwnPorts, transport::newRunKey());
  int at_process = 0, at_observer = 0;
  std::vector<std::vector<uint8_t>> sniffed;
  Subscription states = process.subscribe<handarm::joint_state_t>([&](const handarm::joint_state_t&) { ++at_process; },
                                                                  transport::kUnboundedQueue);
  Subscription everything = observer.subscribeRun([&](const transport::RawMessage&) { ++at_observer; }, 0);
  Subscription bytes = sniffer.subscribeRun(
      [&](const transport::RawMessage& raw) {
        const auto* data = static_cast<const uint8_t*>(raw.data);
        sniffed.emplace_back(data, data + raw.size);
      },
      0);
  for (int tick = 0; tick < 5; ++tick) run.publish(sampleJointState(tick));
  handleUntil(sniffer, [&] { return sniffed.size() == 5; });
  ASSERT_EQ(sniffed.size(), 5u);
  for (int tick = 0; tick < 3; ++tick) outsider.publish(sampleJointState(100 + tick));
  for (int tick = 0; tick < 2; ++tick) forger.publish(sampleJointState(200 + tick));
  // A replay: the run's own bytes sent again, on the run's port and the state's delivery port.
  lcm::LCM replayer_run(url), replayer_delivery(transport::withPortOffset(url, 2));
  for (const auto& message : sniffed) {
    replayer_run.publish("RUN_STATE", message.data(), static_cast<unsigned>(message.size()));
    replayer_delivery.publish("RUN_STATE", message.data(), static_cast<unsigned>(message.size()));
  }
  std::vector<uint8_t> damaged = sniffed.back();
  damaged[20] ^= 0x40;
  replayer_run.publish("RUN_STATE", damaged.data(), static_cast<unsigned>(damaged.size()));
  run.publish(sampleJointState(5));  // the last message: everything before it has come when it has
  handleUntil(process, [&] { return at_process == 6; });
  handleUntil(observer, [&] { return at_observer == 6 && observer.rejections().total() == 11; });
  EXPECT_EQ(at_process, 6);
  EXPECT_EQ(at_observer, 6);
  EXPECT_EQ(process.rejections().unsigned_messages, 3);
  EXPECT_EQ(process.rejections().forged, 2);
  EXPECT_EQ(process.rejections().replayed, 5);
  EXPECT_EQ(observer.rejections().unsigned_messages, 3);
  EXPECT_EQ(observer.rejections().forged, 3);  // the other key's two and the damaged one
  EXPECT_EQ(observer.rejections().replayed, 5);
  EXPECT_EQ(transport::describe(observer.rejections()), "3 unsigned, 3 forged, 5 replayed");
  // The sniffer saw the signed bytes: the payload, then the 48-byte trailer.
  EXPECT_EQ(sniffed[0].size(), static_cast<size_t>(sampleJointState(0).getEncodedSize() + transport::kTrailerBytes));
}

}  // namespace
}  // namespace handarm::test
