#include "handarm/transport/bus.hpp"

#include <poll.h>
#include <regex.h>
#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <unistd.h>
#include <lcm/lcm-cpp.hpp>

#include <array>
#include <cerrno>
#include <cstring>
#include <deque>
#include <exception>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <thread>
#include <unordered_map>
#include <utility>

#include "handarm/io/wall_clock.hpp"
#include "handarm/transport/channels.hpp"
#include "handarm/transport/message_authentication.hpp"
#include "handarm/transport/udpm_receiver.hpp"

namespace handarm::transport {

namespace {

// The lossy link of the fault tests: drops a fraction of the messages received on some channels, from a
// fixed seed, before any handler sees them.
struct ReceiveLoss {
  double fraction = 0.0;
  std::vector<std::string> suffixes;
  std::mt19937_64 random{1};

  bool drops(const std::string& channel) {
    if (fraction <= 0.0) return false;
    for (const std::string& suffix : suffixes) {
      if (channel.size() >= suffix.size() &&
          channel.compare(channel.size() - suffix.size(), suffix.size(), suffix) == 0) {
        return std::uniform_real_distribution<double>(0.0, 1.0)(random) < fraction;
      }
    }
    return false;
  }
};

// What a Bus with the run's key takes from the network: messages signed with it, each once. The others are
// counted by reason; an unsigned one is told from a forged one by being a whole message of the run's types.
struct Admission {
  std::optional<MessageVerifier> verifier;
  Rejections rejections;

  // The payload's size, or -1 if the message is refused.
  int admit(int stream, const std::string& channel, const void* data, int size) {
    if (!verifier) return size;
    switch (verifier->verify(stream, channel, data, size)) {
      case MessageVerifier::Verdict::kAccepted: return size - kTrailerBytes;
      case MessageVerifier::Verdict::kReplayed: ++rejections.replayed; return -1;
      case MessageVerifier::Verdict::kBadTag: break;
    }
    ++(decodeRunMessage(data, size, [](const auto&) {}) ? rejections.unsigned_messages : rejections.forged);
    return -1;
  }
};

// A subscription's channel regex as LCM matches it: POSIX extended, against the whole channel name.
class ChannelPattern {
 public:
  explicit ChannelPattern(const std::string& channel_regex) {
    if (regcomp(&regex_, ("^(" + channel_regex + ")$").c_str(), REG_EXTENDED | REG_NOSUB) != 0) {
      throw TransportError("cannot subscribe to '" + channel_regex + "': not a regular expression");
    }
  }
  ~ChannelPattern() { regfree(&regex_); }
  ChannelPattern(const ChannelPattern&) = delete;
  ChannelPattern& operator=(const ChannelPattern&) = delete;
  bool matches(const std::string& channel) const { return regexec(&regex_, channel.c_str(), 0, nullptr, 0) == 0; }

 private:
  regex_t regex_;
};

// LCM calls a member function with the raw buffer; this holds the std::function at a stable address.
// An exception must not unwind through LCM's C code: it is kept and rethrown by Bus::handle.
struct RawHandler {
  std::function<void(const RawMessage&)> handler;
  lcm::LCM* lcm = nullptr;  // neither memq:// nor udpm://: the LCM instance that matches and delivers
  lcm::Subscription* lcm_subscription = nullptr;
  std::optional<ChannelPattern> pattern;  // memq://, udpm://: matched by the Bus itself
  int port_offset = 0;                    // udpm://: the port it listens on
  int queue_capacity = 0;                 // memq://: as LCM's, 0 unbounded
  int queued = 0;                         // memq://: messages waiting for this handler
  std::exception_ptr* handler_error = nullptr;
  ReceiveLoss* loss = nullptr;
  // Neither memq:// nor udpm://: each handler hears every message from its LCM instance and checks it itself,
  // on a stream of its own (a refused message is counted once per such handler).
  Admission* admission = nullptr;
  int stream = 0;

  void deliver(const std::string& channel, const void* data, int size, int64_t receive_utime) {
    if (loss->drops(channel)) return;
    try {
      handler(RawMessage{channel, data, size, receive_utime});
    } catch (...) {
      if (!*handler_error) *handler_error = std::current_exception();
    }
  }
  void onMessage(const lcm::ReceiveBuffer* buffer, const std::string& channel) {
    const int size = admission->admit(stream, channel, buffer->data, static_cast<int>(buffer->data_size));
    if (size >= 0) deliver(channel, buffer->data, size, buffer->recv_utime);
  }
};

// An observer's reader pauses this long between batches: at 10,000 ticks/s some 60 messages come meanwhile, a
// few % of its socket buffer, and it wakes 1,000 times a second instead of once per message.
constexpr std::chrono::microseconds kObserverPause{1000};
// What one handle() of a process of the loop reads of a port at most before it returns (its stop checks).
constexpr int kMaxBatchesPerHandle = 64;
constexpr uint32_t kStopReader = ~0u;  // the epoll token of the reader's stop request

void signal(int event_fd) {
  const uint64_t one = 1;
  static_cast<void>(write(event_fd, &one, sizeof one));  // EAGAIN: it already is readable
}
void reset(int event_fd) {
  uint64_t count = 0;
  static_cast<void>(read(event_fd, &count, sizeof count));
}

// memq:// without LCM: LCM 1.3.1's memq writes a pipe for every message and selects and reads it back, most
// of an in-process tick's system calls. A Bus is used from one thread, so a queue does the same: messages in
// publishing order, each for the subscriptions that matched it and had room (LCM's queue capacities).
struct MemoryQueue {
  static constexpr size_t kSpareMessages = 64;
  struct Message {
    std::string channel;
    std::vector<uint8_t> data;
    std::vector<int> handlers;  // ids; one unsubscribed meanwhile is skipped
    int64_t utime = 0;
  };
  std::deque<Message> waiting;
  std::vector<Message> spare;  // popped messages, their buffers kept for reuse
  int wake_fd = -1;            // made by fileDescriptor(): readable while a message waits

  void setWake(bool readable) const {
    if (wake_fd < 0) return;
    uint64_t count = 1;
    const ssize_t done = readable ? write(wake_fd, &count, sizeof count) : read(wake_fd, &count, sizeof count);
    static_cast<void>(done);  // EAGAIN: it already was
  }
};

}  // namespace

// udpm://: one LCM instance per port sent on, opened when first used (for sending only: LCM starts no thread
// for that), and one UdpmReceiver per port listened on; the ports a process only sends on never wake it. A
// process of the loop reads its sockets in handle(). An observer (Listen::kRunPort) has a reader thread that
// moves what comes into memory, pausing between batches: read in handle() instead, a starved observer (the
// logger on a busy machine) would fall behind a fast run until its socket buffer (~1,000 ticks) overflowed;
// so it falls behind in memory and catches up after the run, as with LCM's own reader thread.
struct Bus::Impl {
  // More channel names than a run has: a flood of made-up ones must not grow the table without bound.
  static constexpr size_t kMaxRoutes = 1024;

  Impl(const std::string& url, bool observer, const std::optional<RunKey>& key)
      : run_url(url), routed(udpmPort(url) > 0) {
    if (url.rfind("memq://", 0) == 0) {
      memory.emplace();
      return;
    }
    if (key) {
      signer.emplace(*key);
      admission.verifier.emplace(*key);
    }
    if (routed) {
      epoll_fd = epoll_create1(EPOLL_CLOEXEC);
      if (epoll_fd < 0) throw TransportError("cannot create an epoll descriptor for " + url);
      if (observer) {
        received_fd = eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
        stop_fd = eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
        epoll_event event{};
        event.events = EPOLLIN;
        event.data.u32 = kStopReader;
        if (received_fd < 0 || stop_fd < 0 || epoll_ctl(epoll_fd, EPOLL_CTL_ADD, stop_fd, &event) != 0) {
          throw TransportError("cannot create the reader's descriptors for " + url);
        }
      }
    }
    instance(0);
  }
  ~Impl() {
    if (reader.joinable()) {
      signal(stop_fd);
      reader.join();
    }
    for (auto& receiver : receivers) receiver.reset();  // before the descriptor they are registered with
    for (const int fd : {epoll_fd, received_fd, stop_fd}) {
      if (fd >= 0) close(fd);
    }
    if (memory && memory->wake_fd >= 0) close(memory->wake_fd);
  }

  bool observer() const { return received_fd >= 0; }

  // An observer's: every datagram waiting in the sockets into `received`, in the order of each socket. Called
  // with received_mutex held, by the reader thread and by handle(), so that handle() also takes what came
  // since the reader's last batch (a process's last messages before its exit: the launcher's verdict).
  void readSockets() {
    for (size_t port_offset = 0; port_offset < receivers.size(); ++port_offset) {
      if (!receivers[port_offset]) continue;
      const auto keep = [&](const std::string& channel, const void* data, int size, int64_t utime) {
        const auto* bytes = static_cast<const uint8_t*>(data);
        received.push_back({static_cast<int>(port_offset), channel, std::vector<uint8_t>(bytes, bytes + size), utime});
      };
      while (receivers[port_offset]->receive(keep) == UdpmReceiver::kBatch) {
      }
    }
  }

  // The observer's reader thread: what comes into `received`, a batch at a time, until stop_fd.
  void read() {
    try {
      for (;;) {
        std::array<epoll_event, kDeliveryPorts + 2> ready;
        const int count = epoll_wait(epoll_fd, ready.data(), static_cast<int>(ready.size()), -1);
        if (count < 0 && errno != EINTR) throw TransportError("LCM failed while receiving on " + run_url);
        for (int i = 0; i < count; ++i) {
          if (ready[static_cast<size_t>(i)].data.u32 == kStopReader) return;
        }
        {
          const std::lock_guard<std::mutex> lock(received_mutex);
          const bool was_empty = received.empty();
          readSockets();
          if (was_empty && !received.empty()) signal(received_fd);
        }
        std::this_thread::sleep_for(kObserverPause);
      }
    } catch (...) {
      const std::lock_guard<std::mutex> lock(received_mutex);
      reader_error = std::current_exception();
      signal(received_fd);
    }
  }

  // The ids of the handlers on `port_offset` whose pattern matches `channel` (memq://, udpm://), in subscription
  // order as LCM's.
  const std::vector<int>& matching(int port_offset, const std::string& channel) {
    auto& table = routes.at(static_cast<size_t>(port_offset));
    auto found = table.find(channel);
    if (found == table.end()) {
      if (table.size() >= kMaxRoutes) table.clear();
      found = table.emplace(channel, std::vector<int>()).first;
      for (const auto& [id, handler] : handlers) {
        if (handler->port_offset == port_offset && handler->pattern->matches(channel)) found->second.push_back(id);
      }
    }
    return found->second;
  }
  void forgetRoutes() {
    for (auto& table : routes) table.clear();
  }

  // udpm://: a message received on `port_offset` to its handlers, if it is admitted (each port is a stream:
  // one socket, every sender's messages in their order).
  void dispatch(int port_offset, const std::string& channel, const void* data, int received_size, int64_t utime) {
    const int size = admission.admit(port_offset, channel, data, received_size);
    if (size < 0) return;
    dispatching = matching(port_offset, channel);  // a copy: a handler may (un)subscribe
    for (const int id : dispatching) {
      const auto handler = handlers.find(id);
      if (handler != handlers.end()) handler->second->deliver(channel, data, size, utime);
    }
  }

  lcm::LCM& instance(int port_offset) {
    std::unique_ptr<lcm::LCM>& port = ports.at(routed ? static_cast<size_t>(port_offset) : 0);
    if (!port) {
      const std::string url = port_offset == 0 || !routed ? run_url : withPortOffset(run_url, port_offset);
      port = std::make_unique<lcm::LCM>(url);
      if (!port->good()) throw TransportError("cannot open LCM URL '" + url + "'");
    }
    return *port;
  }

  // The socket of `port_offset`, opened at its first subscription: a descriptor handle() waits on.
  void listen(int port_offset) {
    std::unique_ptr<UdpmReceiver>& receiver = receivers.at(static_cast<size_t>(port_offset));
    if (receiver) return;
    auto opened = std::make_unique<UdpmReceiver>(port_offset == 0 ? run_url : withPortOffset(run_url, port_offset));
    {
      const std::lock_guard<std::mutex> lock(received_mutex);
      receiver = std::move(opened);
    }
    if (observer() && !reader.joinable()) reader = std::thread([this] { read(); });
    epoll_event event{};
    event.events = EPOLLIN;
    event.data.u32 = static_cast<uint32_t>(port_offset);
    if (epoll_ctl(epoll_fd, EPOLL_CTL_ADD, receiver->fileDescriptor(), &event) != 0) {
      throw TransportError("cannot watch an LCM port of " + run_url);
    }
  }

  std::string run_url;
  bool routed;                        // udpm://: a port per delivery group; else one instance for everything
  std::optional<MemoryQueue> memory;  // memq://
  std::array<std::unique_ptr<lcm::LCM>, kDeliveryPorts + 1> ports;
  std::array<std::unique_ptr<UdpmReceiver>, kDeliveryPorts + 1> receivers;  // udpm://
  int epoll_fd = -1;  // udpm://: readable when any receiver has a message
  // memq://, udpm://: per port, channel -> handler ids, until (un)subscribe.
  std::array<std::unordered_map<std::string, std::vector<int>>, kDeliveryPorts + 1> routes;
  std::vector<int> dispatching;

  // An observer's: what the reader read (under received_mutex, with receivers, reader_error), and what
  // handle() took of it.
  struct Received {
    int port_offset;
    std::string channel;
    std::vector<uint8_t> data;
    int64_t utime;
  };
  std::mutex received_mutex;
  std::vector<Received> received, taken;
  std::exception_ptr reader_error;
  int received_fd = -1;  // readable while `received` holds messages
  int stop_fd = -1;      // in epoll_fd: ends the reader
  std::thread reader;
  std::map<int, std::unique_ptr<RawHandler>> handlers;
  int next_id = 0;
  std::exception_ptr handler_error;  // the first exception a handler threw during handle()
  ReceiveLoss loss;
  std::optional<MessageSigner> signer;  // with the run's key, not on memq://
  std::vector<uint8_t> signed_message;  // the message being sent, with its trailer
  Admission admission;
};

Subscription::Subscription(Subscription&& other) noexcept : bus_(other.bus_), id_(other.id_) { other.bus_ = nullptr; }

Subscription& Subscription::operator=(Subscription&& other) noexcept {
  if (this != &other) {
    if (bus_ != nullptr) bus_->unsubscribe(id_);
    bus_ = other.bus_;
    id_ = other.id_;
    other.bus_ = nullptr;
  }
  return *this;
}

Subscription::~Subscription() {
  if (bus_ != nullptr) bus_->unsubscribe(id_);
}

Bus::Bus(const std::string& url, std::string prefix, Listen listen, const std::optional<RunKey>& key)
    : url_(url), prefix_(std::move(prefix)), listen_(listen) {
  checkChannelPrefix(prefix_);
  if (url_.empty()) throw TransportError("empty LCM URL");
  impl_ = std::make_unique<Impl>(url_, listen_ == Listen::kRunPort, key);
}

Bus::~Bus() = default;

const Rejections& Bus::rejections() const { return impl_->admission.rejections; }

Subscription Bus::subscribeRun(std::function<void(const RawMessage&)> handler, int queue_capacity) {
  return subscribeRegex(escapeRegex(prefix_) + ".*", std::move(handler), queue_capacity);
}

Subscription Bus::subscribeRegex(const std::string& channel_regex, std::function<void(const RawMessage&)> handler,
                                 int queue_capacity) {
  return subscribeOn(0, channel_regex, std::move(handler), queue_capacity);
}

Subscription Bus::subscribeOn(int port_offset, const std::string& channel_regex,
                              std::function<void(const RawMessage&)> handler, int queue_capacity) {
  if (queue_capacity < 0) {
    throw TransportError("queue capacity " + std::to_string(queue_capacity) + " for '" + channel_regex +
                         "' is negative (0 means unbounded)");
  }
  auto raw_handler = std::make_unique<RawHandler>();
  raw_handler->handler = std::move(handler);
  raw_handler->handler_error = &impl_->handler_error;
  raw_handler->loss = &impl_->loss;
  raw_handler->admission = &impl_->admission;
  raw_handler->stream = kDeliveryPorts + 1 + impl_->next_id;
  if (impl_->memory || impl_->routed) {
    // udpm://: the kernel's socket buffer is the queue (handled as it comes, not dropped by a capacity).
    raw_handler->pattern.emplace(channel_regex);
    raw_handler->queue_capacity = queue_capacity;
    if (impl_->routed) {
      raw_handler->port_offset = port_offset;
      impl_->listen(port_offset);
    }
    impl_->forgetRoutes();
  } else {
    raw_handler->lcm = &impl_->instance(port_offset);
    raw_handler->lcm_subscription =
        raw_handler->lcm->subscribe(channel_regex, &RawHandler::onMessage, raw_handler.get());
    if (raw_handler->lcm_subscription == nullptr) {
      throw TransportError("cannot subscribe to '" + channel_regex + "' on " + url_);
    }
    raw_handler->lcm_subscription->setQueueCapacity(queue_capacity);
  }
  const int id = impl_->next_id++;
  impl_->handlers.emplace(id, std::move(raw_handler));
  return Subscription(this, id);
}

void Bus::simulateReceiveLoss(double fraction, std::vector<std::string> suffixes, uint64_t seed) {
  if (!(fraction >= 0.0 && fraction < 1.0)) {
    throw TransportError("receive loss " + std::to_string(fraction) + " is outside [0, 1)");
  }
  impl_->loss.fraction = fraction;
  impl_->loss.suffixes = std::move(suffixes);
  impl_->loss.random.seed(seed);
}

void Bus::unsubscribe(int id) {
  const auto it = impl_->handlers.find(id);
  if (it == impl_->handlers.end()) return;
  if (it->second->lcm != nullptr) {
    it->second->lcm->unsubscribe(it->second->lcm_subscription);
  } else {
    impl_->forgetRoutes();
  }
  impl_->handlers.erase(it);
}

void Bus::publishRaw(const std::string& channel, const void* data, int size) {
  const bool run_channel = channel.size() > prefix_.size() && channel.compare(0, prefix_.size(), prefix_) == 0;
  publishOn(run_channel ? deliveryPortOffset(std::string_view(channel).substr(prefix_.size())) : 0, channel, data,
            size);
}

void Bus::publishOn(int port_offset, const std::string& channel, const void* data, int size) {
  if (impl_->memory) {
    MemoryQueue& memory = *impl_->memory;
    MemoryQueue::Message message;
    if (!memory.spare.empty()) {
      message = std::move(memory.spare.back());
      memory.spare.pop_back();
    }
    message.handlers.clear();
    for (const int id : impl_->matching(0, channel)) {
      RawHandler& handler = *impl_->handlers.at(id);
      if (handler.queue_capacity != kUnboundedQueue && handler.queued >= handler.queue_capacity) continue;
      ++handler.queued;
      message.handlers.push_back(id);
    }
    if (message.handlers.empty()) {  // as LCM: nobody has room for it
      memory.spare.push_back(std::move(message));
      return;
    }
    message.channel = channel;
    const auto* bytes = static_cast<const uint8_t*>(data);
    message.data.assign(bytes, bytes + size);
    message.utime = io::wallMicroseconds();
    memory.waiting.push_back(std::move(message));
    if (memory.waiting.size() == 1) memory.setWake(true);
    return;
  }
  if (impl_->signer) {
    std::vector<uint8_t>& message = impl_->signed_message;
    message.resize(static_cast<size_t>(size) + kTrailerBytes);
    std::memcpy(message.data(), data, static_cast<size_t>(size));
    impl_->signer->sign(channel, message.data(), static_cast<size_t>(size));
    data = message.data();
    size += kTrailerBytes;
  }
  const auto send = [&](lcm::LCM& lcm) {
    if (lcm.publish(channel, data, static_cast<unsigned int>(size)) != 0) {
      throw TransportError("cannot publish " + std::to_string(size) + " bytes on '" + channel + "' (" + url_ + ")");
    }
  };
  // The run's port first: there every message comes after the ones that caused it (the launcher's latency,
  // the logger's order), as the answer to a delivered message cannot overtake its copy on the run's port.
  send(impl_->instance(0));
  if (impl_->routed && port_offset != 0) send(impl_->instance(port_offset));
}

bool Bus::handle(std::chrono::milliseconds timeout) {
  const int timeout_ms = static_cast<int>(std::max<int64_t>(0, timeout.count()));
  int result = 0;
  if (impl_->memory) {
    result = handleMemory(timeout_ms);
  } else if (!impl_->routed) {
    result = impl_->ports[0]->handleTimeout(timeout_ms);
  } else if (impl_->observer()) {
    result = handleObserver(timeout_ms);
  } else {
    result = handleUdpm(timeout_ms);
  }
  if (impl_->handler_error) std::rethrow_exception(std::exchange(impl_->handler_error, nullptr));
  if (result < 0 && errno == EINTR) return false;  // a signal (e.g. the stop request) woke the wait
  if (result < 0) throw TransportError("LCM failed while receiving on " + url_);
  return result > 0;
}

int Bus::handlePending() {
  int handled = 0;
  while (handle(std::chrono::milliseconds(0))) ++handled;
  return handled;
}

int Bus::handleUdpm(int timeout_ms) {
  std::array<epoll_event, kDeliveryPorts + 1> ready;
  const int ports = epoll_wait(impl_->epoll_fd, ready.data(), static_cast<int>(ready.size()), timeout_ms);
  int result = std::min(ports, 0);
  for (int i = 0; i < ports; ++i) {
    const int port_offset = static_cast<int>(ready[static_cast<size_t>(i)].data.u32);
    UdpmReceiver& receiver = *impl_->receivers.at(static_cast<size_t>(port_offset));
    const auto dispatch = [&](const std::string& channel, const void* data, int size, int64_t utime) {
      impl_->dispatch(port_offset, channel, data, size, utime);
    };
    // Everything that waits (within reason).
    for (int batch = 0, received = UdpmReceiver::kBatch;
         batch < kMaxBatchesPerHandle && received == UdpmReceiver::kBatch; ++batch) {
      received = receiver.receive(dispatch);
      if (received > 0) result = 1;
    }
  }
  return result;
}

int Bus::handleObserver(int timeout_ms) {
  pollfd readable{impl_->received_fd, POLLIN, 0};
  if (poll(&readable, 1, timeout_ms) < 0) return -1;
  {
    const std::lock_guard<std::mutex> lock(impl_->received_mutex);
    if (impl_->reader_error) std::rethrow_exception(impl_->reader_error);
    impl_->readSockets();
    impl_->taken.swap(impl_->received);
    reset(impl_->received_fd);
  }
  for (const Impl::Received& message : impl_->taken) {
    impl_->dispatch(message.port_offset, message.channel, message.data.data(), static_cast<int>(message.data.size()),
                    message.utime);
  }
  const bool handled = !impl_->taken.empty();
  impl_->taken.clear();
  return handled ? 1 : 0;
}

int Bus::handleMemory(int timeout_ms) {
  MemoryQueue& memory = *impl_->memory;
  if (memory.waiting.empty()) {
    // Nothing else can publish on this bus while its only thread waits: sleep out the timeout, as LCM would
    // (a signal ends it early).
    return timeout_ms > 0 ? std::min(0, poll(nullptr, 0, timeout_ms)) : 0;
  }
  MemoryQueue::Message message = std::move(memory.waiting.front());
  memory.waiting.pop_front();
  if (memory.waiting.empty()) memory.setWake(false);
  for (const int id : message.handlers) {
    const auto handler = impl_->handlers.find(id);
    if (handler == impl_->handlers.end()) continue;  // unsubscribed since
    --handler->second->queued;
    handler->second->deliver(message.channel, message.data.data(), static_cast<int>(message.data.size()),
                             message.utime);
  }
  if (memory.spare.size() < MemoryQueue::kSpareMessages) memory.spare.push_back(std::move(message));
  return 1;
}

int Bus::fileDescriptor() {
  if (impl_->memory) {
    MemoryQueue& memory = *impl_->memory;
    if (memory.wake_fd < 0) {
      memory.wake_fd = eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
      if (memory.wake_fd < 0) throw TransportError("cannot create an eventfd for " + url_);
      if (!memory.waiting.empty()) memory.setWake(true);
    }
    return memory.wake_fd;
  }
  if (impl_->observer()) return impl_->received_fd;
  return impl_->routed ? impl_->epoll_fd : impl_->ports[0]->getFileno();
}

}  // namespace handarm::transport
