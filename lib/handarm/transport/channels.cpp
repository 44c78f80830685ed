#include "handarm/transport/channels.hpp"

#include <cstdlib>

#include "handarm/transport/transport_error.hpp"

namespace handarm::transport {

std::string defaultUrl(int port) {
  if (port < 1 || port > 65535) {
    throw TransportError("LCM port " + std::to_string(port) + " is outside 1..65535");
  }
  return "udpm://239.255.76.67:" + std::to_string(port) + "?ttl=0";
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
