#include "handarm/transport/bus.hpp"

#include <poll.h>
#include <regex.h>
#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <unistd.h>
#include <lcm/lcm-cpp.hpp>

#include <array>
#include <cerrno>
#include <deque>
#include <exception>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <unordered_map>
#include <utility>

#include "handarm/transport/channels.hpp"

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
  lcm::LCM* lcm = nullptr;  // the instance (port) it listens on
  lcm::Subscription* lcm_subscription = nullptr;
  std::optional<ChannelPattern> pattern;  // memq://: matched by the Bus itself
  int queue_capacity = 0;                 // memq://: as LCM's, 0 unbounded
  int queued = 0;                         // memq://: messages waiting for this handler
  std::exception_ptr* handler_error = nullptr;
  ReceiveLoss* loss = nullptr;

  void deliver(const std::string& channel, const void* data, int size, int64_t receive_utime) {
    if (loss->drops(channel)) return;
    try {
      handler(RawMessage{channel, data, size, receive_utime});
    } catch (...) {
      if (!*handler_error) *handler_error = std::current_exception();
    }
  }
  void onMessage(const lcm::ReceiveBuffer* buffer, const std::string& channel) {
    deliver(channel, buffer->data, static_cast<int>(buffer->data_size), buffer->recv_utime);
  }
};

int64_t wallMicroseconds() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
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
  std::vector<Message> spare;                                  // popped messages, their buffers kept for reuse
  std::unordered_map<std::string, std::vector<int>> matching;  // channel -> handler ids, until (un)subscribe
  int wake_fd = -1;  // made by fileDescriptor(): readable while a message waits

  void setWake(bool readable) const {
    if (wake_fd < 0) return;
    uint64_t count = 1;
    const ssize_t done = readable ? write(wake_fd, &count, sizeof count) : read(wake_fd, &count, sizeof count);
    static_cast<void>(done);  // EAGAIN: it already was
  }
};

}  // namespace

// One LCM instance per port in use, opened when first used. LCM sets up a receiving socket (and its reader
// thread) only for an instance that is subscribed to: the ports a process only sends on never wake it.
struct Bus::Impl {
  explicit Impl(const std::string& url) : run_url(url), routed(udpmPort(url) > 0) {
    if (url.rfind("memq://", 0) == 0) {
      memory.emplace();
      return;
    }
    if (routed) {
      epoll_fd = epoll_create1(EPOLL_CLOEXEC);
      if (epoll_fd < 0) throw TransportError("cannot create an epoll descriptor for " + url);
    }
    instance(0);
  }
  ~Impl() {
    for (auto& port : ports) port.reset();  // before the descriptor they are registered with
    if (epoll_fd >= 0) close(epoll_fd);
    if (memory && memory->wake_fd >= 0) close(memory->wake_fd);
  }

  // The ids of the handlers whose pattern matches `channel` (memq://), in subscription order as LCM's.
  const std::vector<int>& matching(const std::string& channel) {
    auto found = memory->matching.find(channel);
    if (found == memory->matching.end()) {
      found = memory->matching.emplace(channel, std::vector<int>()).first;
      for (const auto& [id, handler] : handlers) {
        if (handler->pattern->matches(channel)) found->second.push_back(id);
      }
    }
    return found->second;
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

  // The instance of `port_offset` after its first subscription: a descriptor handle() waits on.
  void listen(lcm::LCM& lcm) {
    if (!routed || !listening.insert(&lcm).second) return;
    epoll_event event{};
    event.events = EPOLLIN;
    event.data.ptr = &lcm;
    if (epoll_ctl(epoll_fd, EPOLL_CTL_ADD, lcm.getFileno(), &event) != 0) {
      throw TransportError("cannot watch an LCM port of " + run_url);
    }
  }

  std::string run_url;
  bool routed;                        // udpm://: a port per delivery group; else one instance for everything
  std::optional<MemoryQueue> memory;  // memq://
  std::array<std::unique_ptr<lcm::LCM>, kDeliveryPorts + 1> ports;
  std::set<lcm::LCM*> listening;
  int epoll_fd = -1;  // readable when any listening instance has a message
  std::map<int, std::unique_ptr<RawHandler>> handlers;
  int next_id = 0;
  std::exception_ptr handler_error;  // the first exception a handler threw during handle()
  ReceiveLoss loss;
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

Bus::Bus(const std::string& url, std::string prefix, Listen listen)
    : url_(url), prefix_(std::move(prefix)), listen_(listen) {
  checkChannelPrefix(prefix_);
  if (url_.empty()) throw TransportError("empty LCM URL");
  impl_ = std::make_unique<Impl>(url_);
}

Bus::~Bus() = default;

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
  if (impl_->memory) {
    raw_handler->pattern.emplace(channel_regex);
    raw_handler->queue_capacity = queue_capacity;
    impl_->memory->matching.clear();
  } else {
    raw_handler->lcm = &impl_->instance(port_offset);
    raw_handler->lcm_subscription =
        raw_handler->lcm->subscribe(channel_regex, &RawHandler::onMessage, raw_handler.get());
    if (raw_handler->lcm_subscription == nullptr) {
      throw TransportError("cannot subscribe to '" + channel_regex + "' on " + url_);
    }
    raw_handler->lcm_subscription->setQueueCapacity(queue_capacity);
    impl_->listen(*raw_handler->lcm);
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
  if (impl_->memory) {
    impl_->memory->matching.clear();
  } else {
    it->second->lcm->unsubscribe(it->second->lcm_subscription);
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
    for (const int id : impl_->matching(channel)) {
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
    message.utime = wallMicroseconds();
    memory.waiting.push_back(std::move(message));
    if (memory.waiting.size() == 1) memory.setWake(true);
    return;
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
  } else {
    std::array<epoll_event, kDeliveryPorts + 1> ready;
    result = epoll_wait(impl_->epoll_fd, ready.data(), static_cast<int>(ready.size()), timeout_ms);
    for (int i = 0; i < result; ++i) {
      if (static_cast<lcm::LCM*>(ready[static_cast<size_t>(i)].data.ptr)->handle() != 0) result = -1;
    }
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
  return impl_->routed ? impl_->epoll_fd : impl_->ports[0]->getFileno();
}

}  // namespace handarm::transport
