#include "handarm/transport/channels.hpp"

#include <algorithm>
#include <charconv>
#include <cstdlib>

#include "handarm/transport/transport_error.hpp"

namespace handarm::transport {

namespace {

constexpr std::string_view kUdpm = "udpm://";
constexpr int kLcmDefaultPort = 7667;

// Where the port of a udpm:// URL is: [begin, end) of its digits (empty if it names none), `colon` npos then.
struct PortPlace {
  size_t colon, begin, end;
};
PortPlace portPlace(const std::string& url) {
  const size_t end = std::min(url.find('?'), url.size());
  const size_t colon = url.rfind(':', end);
  if (colon == std::string::npos || colon < kUdpm.size()) return {std::string::npos, end, end};
  return {colon, colon + 1, end};
}

}  // namespace

std::string defaultUrl(int port) {
  if (port < 1 || port > kMaxRunPort) {
    throw TransportError("LCM port " + std::to_string(port) + " is outside 1.." + std::to_string(kMaxRunPort) +
                         " (a run also uses the " + std::to_string(kDeliveryPorts) + " ports after its own)");
  }
  return "udpm://239.255.76.67:" + std::to_string(port) + "?ttl=0";
}

int udpmPort(const std::string& url) {
  if (url.rfind(kUdpm, 0) != 0) return -1;
  const PortPlace place = portPlace(url);
  if (place.colon == std::string::npos) return kLcmDefaultPort;
  int port = 0;
  const char* first = url.data() + place.begin;
  const char* last = url.data() + place.end;
  const auto [stop, error] = std::from_chars(first, last, port);
  return error == std::errc() && stop == last ? port : -1;
}

std::string withPortOffset(const std::string& url, int offset) {
  const PortPlace place = portPlace(url);
  const std::string port = std::to_string(udpmPort(url) + offset);
  if (place.colon == std::string::npos) {
    return url.substr(0, place.begin) + (place.begin == kUdpm.size() ? "239.255.76.67:" : ":") + port +
           url.substr(place.end);
  }
  return url.substr(0, place.begin) + port + url.substr(place.end);
}

std::string withReceiveBuffer(const std::string& url, int bytes) {
  if (url.rfind("udpm://", 0) != 0 || url.find("recv_buf_size=") != std::string::npos) return url;
  return url + (url.find('?') == std::string::npos ? '?' : '&') + "recv_buf_size=" + std::to_string(bytes);
}

std::string resolveUrl(const std::string& url) {
  if (!url.empty()) return url;
  const char* from_environment = std::getenv("LCM_DEFAULT_URL");
  if (from_environment == nullptr || *from_environment == '\0') {
    throw TransportError("no LCM URL: give one (--lcm-url) or set LCM_DEFAULT_URL");
  }
  return from_environment;
}

void checkChannelPrefix(const std::string& prefix) {
  for (const char c : prefix) {
    if (!((c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_')) {
      throw TransportError("channel prefix '" + prefix + "' may only hold capitals, digits and '_'");
    }
  }
}

std::string escapeRegex(std::string_view text) {
  std::string escaped;
  escaped.reserve(text.size());
  for (const char c : text) {
    if (std::string_view(".[]{}()\\*+?^$|").find(c) != std::string_view::npos) escaped += '\\';
    escaped += c;
  }
  return escaped;
}

}  // namespace handarm::transport
