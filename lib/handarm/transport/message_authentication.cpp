#include "handarm/transport/message_authentication.hpp"

#include <fcntl.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>

#include "handarm/transport/transport_error.hpp"

namespace handarm::transport {
namespace {

constexpr size_t kTagBytes = 32;
constexpr size_t kMaxKeyFileBytes = 256;

void initialiseSodium() {
  if (sodium_init() < 0) throw TransportError("libsodium cannot start (sodium_init failed)");
}

void putBigEndian(uint64_t value, uint8_t* out) {
  for (int i = 7; i >= 0; --i, value >>= 8) out[i] = static_cast<uint8_t>(value & 0xff);
}

uint64_t getBigEndian(const uint8_t* in) {
  uint64_t value = 0;
  for (int i = 0; i < 8; ++i) value = (value << 8) | in[i];
  return value;
}

std::string systemError() { return std::strerror(errno); }

}  // namespace

RunKey newRunKey() {
  initialiseSodium();
  RunKey key;
  randombytes_buf(key.data(), key.size());
  return key;
}

std::string runKeyHex(const RunKey& key) {
  std::string hex(2 * key.size() + 1, '\0');
  sodium_bin2hex(hex.data(), hex.size(), key.data(), key.size());
  hex.pop_back();
  return hex;
}

RunKey readRunKeyFile(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) throw TransportError(path + ": cannot open the key file (" + systemError() + ")");
  struct stat status {};
  std::string text(kMaxKeyFileBytes + 1, '\0');
  ssize_t got = -1;
  std::string problem;
  if (fstat(fd, &status) != 0) {
    problem = "cannot read the key file (" + systemError() + ")";
  } else if (!S_ISREG(status.st_mode)) {
    problem = "the key file is not a regular file";
  } else if ((status.st_mode & 077) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(status.st_mode & 07777));
    problem = std::string("the key file may be read or written by other users (mode ") + mode + "): chmod 600 " + path;
  } else if ((got = pread(fd, text.data(), text.size(), 0)) < 0) {
    problem = "cannot read the key file (" + systemError() + ")";
  }
  ::close(fd);
  if (!problem.empty()) throw TransportError(path + ": " + problem);
  text.resize(static_cast<size_t>(got));
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  RunKey key;
  size_t decoded = 0;
  if (text.size() != 2 * kRunKeyBytes ||
      !std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isxdigit(c); }) ||
      sodium_hex2bin(key.data(), key.size(), text.data(), text.size(), nullptr, &decoded, nullptr) != 0 ||
      decoded != kRunKeyBytes) {
    throw TransportError(path + ": a key file holds 64 hex digits (make one with 'handarm-run key " + path + "')");
  }
  return key;
}

void writeNewRunKeyFile(const std::string& path) {
  const RunKey key = newRunKey();
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) {
    if (errno == EEXIST) {
      throw TransportError(path +
                           ": exists already (a key file is never overwritten: remove it, or give another name)");
    }
    throw TransportError(path + ": cannot create the key file (" + systemError() + ")");
  }
  const std::string text = runKeyHex(key) + "\n";
  const bool written = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size()) && fsync(fd) == 0;
  const std::string reason = systemError();
  ::close(fd);
  if (!written) {
    ::unlink(path.c_str());
    throw TransportError(path + ": cannot write the key file (" + reason + ")");
  }
}

Rejections& Rejections::operator+=(const Rejections& other) {
  unsigned_messages += other.unsigned_messages;
  forged += other.forged;
  replayed += other.replayed;
  return *this;
}

std::string describe(const Rejections& rejections) {
  std::string text;
  const auto add = [&](int64_t count, const char* what) {
    if (count > 0) text += (text.empty() ? "" : ", ") + std::to_string(count) + " " + what;
  };
  add(rejections.unsigned_messages, "unsigned");
  add(rejections.forged, "forged");
  add(rejections.replayed, "replayed");
  return text.empty() ? "none" : text;
}

static_assert(sizeof(crypto_generichash_state) == 384 && alignof(crypto_generichash_state) <= 64,
              "KeyedHash holds a crypto_generichash_state");

KeyedHash::KeyedHash(const RunKey& key) {
  initialiseSodium();
  crypto_generichash_init(reinterpret_cast<crypto_generichash_state*>(keyed_.data()), key.data(), key.size(),
                          kTagBytes);
}

std::array<uint8_t, 32> KeyedHash::tag(std::string_view channel, const uint8_t* payload, size_t payload_size,
                                       uint64_t sender, uint64_t counter) const {
  crypto_generichash_state state;
  std::memcpy(&state, keyed_.data(), sizeof state);
  const auto length = static_cast<uint8_t>(std::min<size_t>(channel.size(), 255));
  crypto_generichash_update(&state, &length, 1);
  crypto_generichash_update(&state, reinterpret_cast<const uint8_t*>(channel.data()), length);
  crypto_generichash_update(&state, payload, payload_size);
  uint8_t numbers[16];
  putBigEndian(sender, numbers);
  putBigEndian(counter, numbers + 8);
  crypto_generichash_update(&state, numbers, sizeof numbers);
  std::array<uint8_t, 32> tag;
  crypto_generichash_final(&state, tag.data(), tag.size());
  return tag;
}

std::array<uint8_t, 32> messageTag(const RunKey& key, std::string_view channel, const uint8_t* payload,
                                   size_t payload_size, uint64_t sender, uint64_t counter) {
  return KeyedHash(key).tag(channel, payload, payload_size, sender, counter);
}

MessageSigner::MessageSigner(const RunKey& key) : hash_(key) { randombytes_buf(&sender_, sizeof sender_); }

void MessageSigner::sign(std::string_view channel, uint8_t* message, size_t payload_size) {
  uint8_t* trailer = message + payload_size;
  ++counter_;
  putBigEndian(sender_, trailer);
  putBigEndian(counter_, trailer + 8);
  const std::array<uint8_t, 32> tag = hash_.tag(channel, message, payload_size, sender_, counter_);
  std::memcpy(trailer + 16, tag.data(), tag.size());
}

MessageVerifier::MessageVerifier(const RunKey& key) : hash_(key) { last_.reserve(kMaxSenders); }

MessageVerifier::Verdict MessageVerifier::verify(int stream, std::string_view channel, const void* data, int size) {
  if (size < kTrailerBytes || channel.size() > 255) return Verdict::kBadTag;
  const auto* bytes = static_cast<const uint8_t*>(data);
  const size_t payload_size = static_cast<size_t>(size - kTrailerBytes);
  const uint8_t* trailer = bytes + payload_size;
  const uint64_t sender = getBigEndian(trailer);
  const uint64_t counter = getBigEndian(trailer + 8);
  const std::array<uint8_t, 32> tag = hash_.tag(channel, bytes, payload_size, sender, counter);
  if (crypto_verify_32(tag.data(), trailer + 16) != 0) return Verdict::kBadTag;
  const auto last = std::find_if(last_.begin(), last_.end(), [&](const LastCounter& entry) {
    return entry.stream == stream && entry.sender == sender;
  });
  if (last == last_.end()) {
    if (last_.size() == kMaxSenders) last_.erase(last_.begin());  // the sender first heard
    last_.push_back({stream, sender, counter});
    return Verdict::kAccepted;
  }
  if (counter <= last->counter) return Verdict::kReplayed;
  last->counter = counter;
  return Verdict::kAccepted;
}

}  // namespace handarm::transport
