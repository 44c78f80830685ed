#include "handarm/transport/bus.hpp"

#include <lcm/lcm-cpp.hpp>

#include <cerrno>
#include <exception>
#include <map>
#include <random>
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

struct Bus::Impl {
  explicit Impl(const std::string& url) : lcm(url) {}
  lcm::LCM lcm;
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

Bus::Bus(const std::string& url, std::string prefix) : url_(url), prefix_(std::move(prefix)) {
  checkChannelPrefix(prefix_);
  if (url_.empty()) throw TransportError("empty LCM URL");
  impl_ = std::make_unique<Impl>(url_);
  if (!impl_->lcm.good()) throw TransportError("cannot open LCM URL '" + url_ + "'");
}

Bus::~Bus() = default;

Subscription Bus::subscribeRun(std::function<void(const RawMessage&)> handler, int queue_capacity) {
  return subscribeRegex(escapeRegex(prefix_) + ".*", std::move(handler), queue_capacity);
}

Subscription Bus::subscribeRegex(const std::string& channel_regex, std::function<void(const RawMessage&)> handler,
                                 int queue_capacity) {
  if (queue_capacity < 0) {
    throw TransportError("queue capacity " + std::to_string(queue_capacity) + " for '" + channel_regex +
                         "' is negative (0 means unbounded)");
  }
  auto raw_handler = std::make_unique<RawHandler>();
  raw_handler->handler = std::move(handler);
  raw_handler->handler_error = &impl_->handler_error;
  raw_handler->loss = &impl_->loss;
  raw_handler->lcm_subscription = impl_->lcm.subscribe(channel_regex, &RawHandler::onMessage, raw_handler.get());
  if (raw_handler->lcm_subscription == nullptr) {
    throw TransportError("cannot subscribe to '" + channel_regex + "' on " + url_);
  }
  raw_handler->lcm_subscription->setQueueCapacity(queue_capacity);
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
  impl_->lcm.unsubscribe(it->second->lcm_subscription);
  impl_->handlers.erase(it);
}

void Bus::publishRaw(const std::string& channel, const void* data, int size) {
  if (impl_->lcm.publish(channel, data, static_cast<unsigned int>(size)) != 0) {
    throw TransportError("cannot publish " + std::to_string(size) + " bytes on '" + channel + "' (" + url_ + ")");
  }
}

bool Bus::handle(std::chrono::milliseconds timeout) {
  const int result = impl_->lcm.handleTimeout(static_cast<int>(std::max<int64_t>(0, timeout.count())));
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

int Bus::fileDescriptor() { return impl_->lcm.getFileno(); }

}  // namespace handarm::transport
