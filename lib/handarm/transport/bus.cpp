#include "handarm/transport/bus.hpp"

#include <sys/epoll.h>
#include <unistd.h>
#include <lcm/lcm-cpp.hpp>

#include <array>
#include <cerrno>
#include <exception>
#include <map>
#include <random>
#include <set>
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

// LCM calls a member function with the raw buffer; this holds the std::function at a stable address.
// An exception must not unwind through LCM's C code: it is kept and rethrown by Bus::handle.
struct RawHandler {
  std::function<void(const RawMessage&)> handler;
  lcm::LCM* lcm = nullptr;  // the instance (port) it listens on
  lcm::Subscription* lcm_subscription = nullptr;
  std::exception_ptr* handler_error = nullptr;
  ReceiveLoss* loss = nullptr;

  void onMessage(const lcm::ReceiveBuffer* buffer, const std::string& channel) {
    if (loss->drops(channel)) return;
    try {
      handler(RawMessage{channel, buffer->data, static_cast<int>(buffer->data_size), buffer->recv_utime});
    } catch (...) {
      if (!*handler_error) *handler_error = std::current_exception();
    }
  }
};

}  // namespace

// One LCM instance per port in use, opened when first used. LCM sets up a receiving socket (and its reader
// thread) only for an instance that is subscribed to: the ports a process only sends on never wake it.
struct Bus::Impl {
  explicit Impl(const std::string& url) : run_url(url), routed(udpmPort(url) > 0) {
    if (routed) {
      epoll_fd = epoll_create1(EPOLL_CLOEXEC);
      if (epoll_fd < 0) throw TransportError("cannot create an epoll descriptor for " + url);
    }
    instance(0);
  }
  ~Impl() {
    for (auto& port : ports) port.reset();  // before the descriptor they are registered with
    if (epoll_fd >= 0) close(epoll_fd);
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
  bool routed;  // udpm://: a port per delivery group; else one instance for everything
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
  raw_handler->lcm = &impl_->instance(port_offset);
  raw_handler->lcm_subscription = raw_handler->lcm->subscribe(channel_regex, &RawHandler::onMessage, raw_handler.get());
  if (raw_handler->lcm_subscription == nullptr) {
    throw TransportError("cannot subscribe to '" + channel_regex + "' on " + url_);
  }
  raw_handler->lcm_subscription->setQueueCapacity(queue_capacity);
  impl_->listen(*raw_handler->lcm);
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
  it->second->lcm->unsubscribe(it->second->lcm_subscription);
  impl_->handlers.erase(it);
}

void Bus::publishRaw(const std::string& channel, const void* data, int size) {
  const bool run_channel = channel.size() > prefix_.size() && channel.compare(0, prefix_.size(), prefix_) == 0;
  publishOn(run_channel ? deliveryPortOffset(std::string_view(channel).substr(prefix_.size())) : 0, channel, data,
            size);
}

void Bus::publishOn(int port_offset, const std::string& channel, const void* data, int size) {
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
  if (!impl_->routed) {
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

int Bus::fileDescriptor() { return impl_->routed ? impl_->epoll_fd : impl_->ports[0]->getFileno(); }

}  // namespace handarm::transport
