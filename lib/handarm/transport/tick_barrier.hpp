// The lockstep loop: the requester (the plant) publishes tick k's request (its state) and waits for
// tick k's reply (the IK's command) before it steps. A request that times out is published again; the
// responder answers a tick it has already answered from its cache instead of computing it twice, so a
// lost reply costs one timeout and never a double integration step.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>

#include "handarm/transport/bus.hpp"

namespace handarm::transport {

struct TickBarrierOptions {
  std::chrono::milliseconds attempt_timeout{200};  // wait this long for the reply before asking again
  int attempts = 5;                                 // then give up
};

template <class Request, class Reply>
class TickBarrier {
 public:
  TickBarrier(Bus& bus, int queue_capacity, TickBarrierOptions options = {})
      : bus_(bus),
        options_(options),
        subscription_(bus.subscribe<Reply>([this](const Reply& reply) { onReply(reply); }, queue_capacity)) {
    if (options_.attempts < 1 || options_.attempt_timeout.count() < 1) {
      throw TransportError("tick barrier needs at least 1 attempt of at least 1 ms (got " +
                           std::to_string(options_.attempts) + " of " +
                           std::to_string(options_.attempt_timeout.count()) + " ms)");
    }
  }
  TickBarrier(const TickBarrier&) = delete;
  TickBarrier& operator=(const TickBarrier&) = delete;

  // Publishes `request` and handles the bus (every subscription of it) until the reply carrying
  // request.tick arrives. Throws TransportError naming the tick and both channels when every attempt
  // timed out.
  const Reply& exchange(const Request& request) {
    awaited_tick_ = request.tick;
    received_ = false;
    for (int attempt = 0; attempt < options_.attempts && !received_; ++attempt) {
      if (attempt > 0) ++resent_requests_;
      bus_.publish(request);
      const auto deadline = std::chrono::steady_clock::now() + options_.attempt_timeout;
      while (!received_) {
        const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
        if (left.count() <= 0) break;
        bus_.handle(left);
      }
    }
    if (!received_) {
      throw TransportError("no " + bus_.channel(ChannelOf<Reply>::suffix) + " for tick " +
                           std::to_string(request.tick) + " after " + std::to_string(options_.attempts) + " x " +
                           std::to_string(options_.attempt_timeout.count()) + " ms of " +
                           bus_.channel(ChannelOf<Request>::suffix));
    }
    return reply_;
  }

  int64_t staleReplies() const { return stale_replies_; }      // replies for a tick nobody awaited
  int64_t resentRequests() const { return resent_requests_; }  // attempts after the first

 private:
  void onReply(const Reply& reply) {
    if (!received_ && reply.tick == awaited_tick_) {
      reply_ = reply;
      received_ = true;
    } else {
      ++stale_replies_;
    }
  }

  Bus& bus_;
  TickBarrierOptions options_;
  Subscription subscription_;
  int64_t awaited_tick_ = -1;
  bool received_ = false;
  Reply reply_;
  int64_t stale_replies_ = 0;
  int64_t resent_requests_ = 0;
};

// The other side: `answer` runs once per new tick; a repeated request gets the cached reply again,
// a request older than the last answered tick is dropped.
template <class Request, class Reply>
class TickResponder {
 public:
  TickResponder(Bus& bus, std::function<Reply(const Request&)> answer, int queue_capacity)
      : bus_(bus),
        answer_(std::move(answer)),
        subscription_(bus.subscribe<Request>([this](const Request& request) { onRequest(request); }, queue_capacity)) {}
  TickResponder(const TickResponder&) = delete;
  TickResponder& operator=(const TickResponder&) = delete;

  int64_t repeatedRequests() const { return repeated_requests_; }
  int64_t staleRequests() const { return stale_requests_; }

 private:
  void onRequest(const Request& request) {
    if (has_reply_ && request.tick <= reply_.tick) {
      if (request.tick < reply_.tick) {
        ++stale_requests_;
        return;
      }
      ++repeated_requests_;
      bus_.publish(reply_);
      return;
    }
    reply_ = answer_(request);
    if (reply_.tick != request.tick) {
      throw TransportError("the reply to " + bus_.channel(ChannelOf<Request>::suffix) + " tick " +
                           std::to_string(request.tick) + " carries tick " + std::to_string(reply_.tick));
    }
    has_reply_ = true;
    bus_.publish(reply_);
  }

  Bus& bus_;
  std::function<Reply(const Request&)> answer_;
  Subscription subscription_;
  bool has_reply_ = false;
  Reply reply_;
  int64_t repeated_requests_ = 0;
  int64_t stale_requests_ = 0;
};

}  // namespace handarm::transport
