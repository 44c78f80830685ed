// A typed LCM bus of one run: publish and subscribe by message type on `<prefix><suffix>` channels
// (messages.hpp), with an explicit receive-queue capacity for every subscription, and a handle loop
// with a timeout. LCM itself stays inside bus.cpp.
//
//   Bus bus(defaultUrl(7701), "RUN7_");                  // or "memq://" for an in-process run
//   Subscription s = bus.subscribe<handarm::joint_state_t>(
//       [&](const handarm::joint_state_t& state) { ... }, /*queue_capacity=*/30);
//   bus.publish(command);                                  // on RUN7_COMMAND
//   while (running) bus.handle(std::chrono::milliseconds(100));
//
// A memq:// bus is private to its Bus object: the nodes of an in-process run share one. It is a queue in
// the Bus (no LCM, no system call per message), with LCM's semantics: publishing order, whole-name regex
// subscriptions, queue capacities. Handlers run inside handle(), on the calling thread; a Bus is not
// thread-safe.
//
// On udpm:// a Bus sends each message on the run's port and on its delivery port (channels.hpp), through
// one LCM instance per port it sends on, and reads the ports it listens on itself (udpm_receiver.hpp: no
// reader thread, no pipe): a typed subscription listens on its type's delivery port (Listen::kOwnPorts),
// every other one (subscribeRun, subscribeRegex), and every one of a Listen::kRunPort bus, on the run's
// port. The kernel's socket buffer is then a subscription's queue: a queue capacity bounds only memq://
// and LCM's other providers.
//
// With the run's key (message_authentication.hpp) a udpm:// Bus signs every message it sends and drops every
// one it receives that is not signed with that key, or that replays one it took, before any handler sees it,
// counting them by reason (rejections()). A memq:// bus is private to its process and needs neither.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "handarm/transport/channels.hpp"
#include "handarm/transport/message_authentication.hpp"
#include "handarm/transport/messages.hpp"
#include "handarm/transport/transport_error.hpp"

namespace handarm::transport {

// Queue capacity 0: never drop. LCM 1.3.1's default of 30 drops the newest messages when full, which
// a logger must not do; a real-time consumer that only wants the newest may choose a small bound.
constexpr int kUnboundedQueue = 0;

// One received message before decoding.
struct RawMessage {
  const std::string& channel;  // the full channel name, prefix included
  const void* data;
  int size;
  int64_t receive_utime;  // wall clock at reception, µs since the epoch
};

class Bus;

// Where a udpm:// Bus's typed subscriptions listen: a process of the loop on the delivery ports, so that
// it hears only its own messages; an observer (the launcher's summary, the logger) on the run's port, which
// carries every message. An observer answers nothing, so it reads in batches: a thread of its Bus moves
// what came into memory every millisecond (the kernel queues what comes meanwhile: give it a large buffer,
// withReceiveBuffer), and handle() dispatches it, instead of the process waking for every message;
// receiveUtime() tells when a message came. Its handlers still run in the thread that calls handle().
enum class Listen { kOwnPorts, kRunPort };

// Ends its subscription when destroyed. Must not outlive the Bus that made it, nor be destroyed by its
// own handler.
class Subscription {
 public:
  Subscription() = default;
  Subscription(Subscription&& other) noexcept;
  Subscription& operator=(Subscription&& other) noexcept;
  Subscription(const Subscription&) = delete;
  Subscription& operator=(const Subscription&) = delete;
  ~Subscription();

 private:
  friend class Bus;
  Subscription(Bus* bus, int id) : bus_(bus), id_(id) {}
  Bus* bus_ = nullptr;
  int id_ = -1;
};

class Bus {
 public:
  // Opens `url` (e.g. defaultUrl(port), "memq://"); throws TransportError naming the URL if LCM cannot,
  // or if `prefix` is not a valid channel prefix (channels.hpp). Without `key` it signs nothing and takes
  // every message (run.authenticate: false).
  Bus(const std::string& url, std::string prefix, Listen listen = Listen::kOwnPorts,
      const std::optional<RunKey>& key = std::nullopt);
  ~Bus();
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;

  const std::string& url() const { return url_; }
  const std::string& prefix() const { return prefix_; }
  std::string channel(std::string_view suffix) const { return prefix_ + std::string(suffix); }

  // Encodes `message` and publishes it on this run's channel for its type. Throws TransportError if
  // a size field disagrees with its array.
  template <class Message>
  void publish(const Message& message) {
    const std::string mismatch = sizeMismatch(message);
    if (!mismatch.empty()) {
      throw TransportError(std::string("cannot publish a ") + Message::getTypeName() + ": " + mismatch);
    }
    const int size = message.getEncodedSize();
    encode_buffer_.resize(static_cast<size_t>(size));
    if (message.encode(encode_buffer_.data(), 0, size) != size) {
      throw TransportError(std::string("cannot encode a ") + Message::getTypeName());
    }
    publishOn(ChannelOf<Message>::delivery_port, channel(ChannelOf<Message>::suffix), encode_buffer_.data(), size);
  }

  // Calls `handler` with every message on this run's channel for `Message`. Bytes that do not decode
  // as a `Message` are counted (decodeFailures) and skipped.
  template <class Message>
  [[nodiscard]] Subscription subscribe(std::function<void(const Message&)> handler, int queue_capacity) {
    return subscribeOn(
        listen_ == Listen::kRunPort ? 0 : ChannelOf<Message>::delivery_port,
        escapeRegex(channel(ChannelOf<Message>::suffix)),
        [this, handler = std::move(handler), message = Message()](const RawMessage& raw) mutable {
          if (!decodeExactly(message, raw.data, raw.size)) {
            ++decode_failures_;
            return;
          }
          receive_utime_ = raw.receive_utime;
          handler(message);
        },
        queue_capacity);
  }

  // Every channel of this run (prefix followed by anything), undecoded: the logger's view.
  [[nodiscard]] Subscription subscribeRun(std::function<void(const RawMessage&)> handler, int queue_capacity);

  // `channel_regex` is matched against whole channel names (escape literal names with escapeRegex).
  [[nodiscard]] Subscription subscribeRegex(const std::string& channel_regex,
                                            std::function<void(const RawMessage&)> handler, int queue_capacity);

  // Sends on the run's port, and on the delivery port of `channel` if it is a run channel that has one.
  void publishRaw(const std::string& channel, const void* data, int size);

  // Waits up to `timeout` for a message and dispatches it to its handlers. Returns true if one was
  // handled, false on timeout or when a signal interrupted the wait; throws TransportError if LCM
  // fails, and rethrows what a handler threw.
  bool handle(std::chrono::milliseconds timeout);

  // Dispatches every message that is already waiting, without blocking. Returns how many.
  int handlePending();

  // A file descriptor that becomes readable when a message waits on any port: for poll() loops that also
  // watch other descriptors (the launcher's child pipes).
  int fileDescriptor();

  int64_t decodeFailures() const { return decode_failures_; }

  // The messages dropped so far for their MAC (with a key): unsigned, forged, replayed.
  const Rejections& rejections() const;

  // In a typed subscription's handler: when its message came (wall clock, µs since the epoch; on udpm://
  // the kernel's time of arrival, on memq:// the time it was published).
  int64_t receiveUtime() const { return receive_utime_; }

  // A simulated lossy network (run.receive_loss): from now on drops `fraction` of the messages received
  // on channels ending in one of `suffixes` (a random choice from `seed`). Throws TransportError if
  // `fraction` is not in [0, 1).
  void simulateReceiveLoss(double fraction, std::vector<std::string> suffixes, uint64_t seed);

 private:
  friend class Subscription;
  struct Impl;
  void unsubscribe(int id);
  // `port_offset`: after the run's port; 0 is the run's port itself (always so on memq://).
  void publishOn(int port_offset, const std::string& channel, const void* data, int size);
  int handleMemory(int timeout_ms);    // memq://: handle()'s wait and dispatch; 1 if one was handled
  int handleUdpm(int timeout_ms);      // udpm://: handle()'s wait and dispatch; 1 if any was read
  int handleObserver(int timeout_ms);  // udpm://, Listen::kRunPort: takes what the reader thread read
  Subscription subscribeOn(int port_offset, const std::string& channel_regex,
                           std::function<void(const RawMessage&)> handler, int queue_capacity);

  std::string url_;
  std::string prefix_;
  Listen listen_;
  std::unique_ptr<Impl> impl_;
  std::vector<uint8_t> encode_buffer_;
  int64_t decode_failures_ = 0;
  int64_t receive_utime_ = 0;
};

}  // namespace handarm::transport
