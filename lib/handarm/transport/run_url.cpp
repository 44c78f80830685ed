#include "handarm/transport/run_url.hpp"

#include <algorithm>
#include <cctype>

#include "handarm/transport/channels.hpp"
#include "handarm/transport/messages.hpp"
#include "handarm/transport/transport_error.hpp"

namespace handarm::transport {

std::size_t maxChannelPrefixLength() {
  std::size_t longest_suffix = 0;
  for (const std::string& suffix : channelSuffixes(RunMessages{})) {
    longest_suffix = std::max(longest_suffix, suffix.size());
  }
  return kMaxChannelLength - longest_suffix;
}

RunUrl parseRunUrl(const std::string& url) {
  RunUrl parsed;
  if (url.rfind("memq://", 0) == 0) {
    parsed.in_process = true;
    return parsed;
  }
  if (url.rfind("udpm://", 0) != 0) throw TransportError("a run uses only udpm:// (or memq:// within one process)");
  const int port = udpmPort(url);
  if (port < 1 || port > kMaxRunPort) {
    throw TransportError("the port must be a number in 1.." + std::to_string(kMaxRunPort) + " (a run also uses the " +
                         std::to_string(kDeliveryPorts) + " ports after its own)");
  }
  // The options after '?', '&'-separated.
  for (size_t start = url.find('?'); start != std::string::npos;) {
    const size_t end = url.find('&', start + 1);
    const std::string option = url.substr(start + 1, end == std::string::npos ? std::string::npos : end - start - 1);
    if (option.rfind("ttl=", 0) == 0) {
      const std::string value = option.substr(4);
      const bool digits = !value.empty() && value.size() <= 3 &&
                          std::all_of(value.begin(), value.end(), [](unsigned char c) { return std::isdigit(c); });
      if (!digits || std::stoi(value) > 255) throw TransportError("ttl must be a whole number in 0..255");
      parsed.ttl = std::stoi(value);
    }
    start = end;
  }
  return parsed;
}

}  // namespace handarm::transport
