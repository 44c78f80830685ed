// What a run's LCM URL and channel names may be, checked before anything opens the bus.
#pragma once

#include <cstddef>
#include <string>

namespace handarm::transport {

// LCM refuses a channel name longer than this (LCM_MAX_CHANNEL_NAME_LENGTH).
constexpr std::size_t kMaxChannelLength = 63;

// The longest channel prefix a run can have: its longest channel is <prefix><the longest suffix>.
std::size_t maxChannelPrefixLength();

// What a run's LCM URL asks for: udpm:// (UDP multicast, `ttl` router hops beyond this host; 0 keeps
// the packets on it) or memq:// (within one process). Throws TransportError for any other transport
// (file:// would write an event log) and for a ttl outside 0..255 (LCM would take its low byte).
struct RunUrl {
  bool in_process = false;  // memq://
  int ttl = 0;              // udpm's ttl option; LCM's default 0 when not given
};
RunUrl parseRunUrl(const std::string& url);

}  // namespace handarm::transport
