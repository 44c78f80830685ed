// LCM URLs and channel names of a run.
#pragma once

#include <string>
#include <string_view>

namespace handarm::transport {

// A run on udpm://GROUP:P uses the ports P to P + kDeliveryPorts. P carries every message of the run (what
// the logger, the launcher, lcm-spy and lcm-logger hear); a message that a process of the loop acts on
// travels once more on P + ChannelOf<Message>::delivery_port (messages.hpp), a port that only the processes
// subscribing to it open, so that no process wakes for the messages of the others.
constexpr int kDeliveryPorts = 5;
constexpr int kMaxRunPort = 65535 - kDeliveryPorts;

// The default URL of a run: UDP multicast on this host only (ttl=0), on the run's own ports, since with
// LCM 1.3.1 only a different port isolates two runs (a different group on the same port does not).
// Throws TransportError if `port` is outside 1..kMaxRunPort.
std::string defaultUrl(int port);

// The port of a udpm:// URL (LCM's default 7667 if it names none); -1 for any other URL.
int udpmPort(const std::string& url);

// `url` (udpm://) on its port plus `offset`, with the same group and options.
std::string withPortOffset(const std::string& url, int offset);

// `url` asking the kernel for a UDP receive buffer of `bytes` (udpm's recv_buf_size option), unless
// it already sets one or is no udpm:// URL. The default buffer (~200 kB here) holds a few hundred
// small messages: a logger that falls a few ms behind a burst would lose messages in the kernel.
std::string withReceiveBuffer(const std::string& url, int bytes);

// For the processes that hear every message of a run and must not lose one (the logger, the launcher's
// summary): room for thousands of small messages while a row is written or the terminal redrawn. The
// kernel cuts the request to net.core.rmem_max (4 MiB on this machine).
constexpr int kObserverReceiveBufferBytes = 4 * 1024 * 1024;

// The URL to use: `url` if it is not empty, else $LCM_DEFAULT_URL. Throws TransportError if both are
// empty, so that no process silently falls back to LCM's shared default port.
std::string resolveUrl(const std::string& url);

// Throws TransportError unless `prefix` is empty or capitals, digits and '_' (LCM's convention for
// channel names, and safe in file names).
void checkChannelPrefix(const std::string& prefix);

// `text` with every regex metacharacter escaped: LCM's subscribe takes a POSIX extended regex that
// must match the whole channel name.
std::string escapeRegex(std::string_view text);

}  // namespace handarm::transport
