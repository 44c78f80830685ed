// Messages only the run can send: every message of a run carries a MAC under the run's secret key, so that
// traffic from outside the run is rejected and counted whatever it claims (LCM authenticates nothing).
//
// A signed message is the LCM payload followed by a 48-byte trailer, which LCM's decoders (lcm-spy,
// lcm-gen's Python and Java) ignore:
//
//   payload | sender (8 bytes, big-endian) | counter (8 bytes, big-endian) | tag (32 bytes)
//   tag = BLAKE2b-256 keyed with the run's key (RFC 7693) over
//         length of the channel name (1 byte) | channel name | payload | sender | counter
//
// The sender is a random number each Bus draws when it opens, the counter grows by one with each message it
// sends: a receiver takes a message only if its counter is above the last one it took from that sender, so
// a replayed real message is refused too. The MAC is libsodium's crypto_generichash with a key (keyed
// BLAKE2b, a MAC by design): its HMAC-SHA-512-256, crypto_auth, costs 2-3 us per message here against the
// 1 us a message may cost (bench/bench_transport.cpp). Python: hashlib.blake2b(data, key=key,
// digest_size=32) (python/handarm/authentication.py).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace handarm::transport {

constexpr size_t kRunKeyBytes = 32;
using RunKey = std::array<uint8_t, kRunKeyBytes>;

constexpr int kTrailerBytes = 8 + 8 + 32;

// A new key from the operating system's random source.
RunKey newRunKey();

// A key file holds the key as 64 hex digits (and a newline). readRunKeyFile refuses, naming the file: one
// that cannot be read, a file that its group or other users may read or write ("chmod 600 FILE"), and
// contents other than 64 hex digits. A path /dev/fd/N reads an inherited descriptor (handarm-run's children).
RunKey readRunKeyFile(const std::string& path);
// Creates `path` with mode 0600 and writes a new key into it; refuses (TransportError) a path that exists.
void writeNewRunKeyFile(const std::string& path);
std::string runKeyHex(const RunKey& key);

// Why a received message was refused before any handler saw it.
struct Rejections {
  int64_t unsigned_messages = 0;  // a whole message of the run's types without a trailer: a tool without the key
  int64_t forged = 0;             // anything else whose tag does not match: forged, damaged, or of another key
  int64_t replayed = 0;           // a valid tag, but its sender's counter is not above the last one taken

  int64_t total() const { return unsigned_messages + forged + replayed; }
  bool operator==(const Rejections& other) const {
    return unsigned_messages == other.unsigned_messages && forged == other.forged && replayed == other.replayed;
  }
  bool operator!=(const Rejections& other) const { return !(*this == other); }
  Rejections& operator+=(const Rejections& other);
};
// "3 forged, 1 replayed" ("none" when there are none).
std::string describe(const Rejections& rejections);

// BLAKE2b's state with the run's key absorbed: each tag starts from a copy (one compression fewer per message).
class KeyedHash {
 public:
  explicit KeyedHash(const RunKey& key);
  std::array<uint8_t, 32> tag(std::string_view channel, const uint8_t* payload, size_t payload_size, uint64_t sender,
                              uint64_t counter) const;

 private:
  alignas(64) std::array<unsigned char, 384> keyed_;  // libsodium's crypto_generichash_state
};

// Appends the trailer to messages of one sender.
class MessageSigner {
 public:
  explicit MessageSigner(const RunKey& key);  // draws the sender's number

  // `message` holds a payload of `payload_size` bytes and room for kTrailerBytes after it, which this fills.
  void sign(std::string_view channel, uint8_t* message, size_t payload_size);

  uint64_t sender() const { return sender_; }

 private:
  KeyedHash hash_;
  uint64_t sender_;
  uint64_t counter_ = 0;
};

// Checks the trailers of the messages received on one or more streams (a stream: what one socket reads, in
// each sender's order), remembering each sender's last counter per stream.
class MessageVerifier {
 public:
  enum class Verdict { kAccepted, kBadTag, kReplayed };

  explicit MessageVerifier(const RunKey& key);

  // kAccepted if `data` (`size` bytes, trailer included) is signed with the run's key for `channel` and new
  // from its sender on `stream`; its payload is then the first size - kTrailerBytes bytes.
  Verdict verify(int stream, std::string_view channel, const void* data, int size);

 private:
  struct LastCounter {
    int stream;
    uint64_t sender;
    uint64_t counter;
  };
  // A run has a few senders; only messages with a valid tag make an entry, so a forger cannot grow the table.
  static constexpr size_t kMaxSenders = 256;

  KeyedHash hash_;
  std::vector<LastCounter> last_;
};

// The tag of a message (the trailer's last 32 bytes) for `channel`, `payload`, `sender` and `counter`.
std::array<uint8_t, 32> messageTag(const RunKey& key, std::string_view channel, const uint8_t* payload,
                                   size_t payload_size, uint64_t sender, uint64_t counter);

}  // namespace handarm::transport
