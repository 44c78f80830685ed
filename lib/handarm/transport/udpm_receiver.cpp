#include "handarm/transport/udpm_receiver.hpp"

#include <arpa/inet.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "handarm/transport/channels.hpp"
#include "handarm/transport/run_url.hpp"
#include "handarm/transport/transport_error.hpp"

namespace handarm::transport {
namespace {

constexpr uint32_t kShortMagic = 0x4c433032;  // "LC02": header, channel, payload in one datagram
constexpr uint32_t kLongMagic = 0x4c433033;   // "LC03": one fragment of a longer message
constexpr int kShortHeader = 8;               // magic, sequence number
constexpr int kLongHeader = 20;               // magic, sequence number, size, offset, fragment number, count
constexpr size_t kDatagramBytes = 65536;
constexpr uint32_t kMaxFragmentedBytes = 16 * 1024 * 1024;  // LCM's limit for all fragments held
constexpr size_t kMaxSenders = 16;                          // whose fragments are held at once

uint32_t bigEndian32(const uint8_t* bytes) {
  uint32_t value;
  std::memcpy(&value, bytes, sizeof value);
  return ntohl(value);
}
uint16_t bigEndian16(const uint8_t* bytes) {
  uint16_t value;
  std::memcpy(&value, bytes, sizeof value);
  return ntohs(value);
}

// The NUL-terminated channel name at `text` within `size` bytes, if it is one LCM accepts.
bool readChannel(const uint8_t* text, int size, std::string& channel) {
  const void* end = std::memchr(text, '\0', static_cast<size_t>(std::max(0, size)));
  if (end == nullptr) return false;
  const auto length = static_cast<size_t>(static_cast<const uint8_t*>(end) - text);
  if (length > kMaxChannelLength) return false;
  channel.assign(reinterpret_cast<const char*>(text), length);
  return true;
}

// The multicast group and the option recv_buf_size of a udpm:// URL.
struct Endpoint {
  in_addr group{};
  int port = 0;
  int receive_buffer = 0;
};
Endpoint endpointOf(const std::string& url) {
  Endpoint endpoint;
  const size_t start = std::string("udpm://").size();
  const size_t query = std::min(url.find('?'), url.size());
  const size_t colon = url.rfind(':', query);
  std::string group = url.substr(start, (colon == std::string::npos || colon < start ? query : colon) - start);
  if (group.empty()) group = "239.255.76.67";  // LCM's default
  if (inet_aton(group.c_str(), &endpoint.group) == 0) {
    throw TransportError("cannot open LCM URL '" + url + "': '" + group + "' is no IPv4 address");
  }
  endpoint.port = udpmPort(url);
  if (endpoint.port < 0 || endpoint.port > 65535) throw TransportError("cannot open LCM URL '" + url + "': bad port");
  const size_t option = url.find("recv_buf_size=", query);
  if (option != std::string::npos) endpoint.receive_buffer = std::atoi(url.c_str() + option + 14);
  return endpoint;
}

}  // namespace

UdpmReceiver::UdpmReceiver(const std::string& url) : url_(url), buffers_(size_t{kBatch} * kDatagramBytes) {
  const Endpoint endpoint = endpointOf(url);
  const auto fail = [&](const char* what) {
    const std::string reason = std::strerror(errno);
    if (fd_ >= 0) close(fd_);
    throw TransportError("cannot open LCM URL '" + url + "': " + what + ": " + reason);
  };
  fd_ = socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) fail("socket");
  const int on = 1;
  if (setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &on, sizeof on) != 0) fail("SO_REUSEADDR");
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_ANY);
  address.sin_port = htons(static_cast<uint16_t>(endpoint.port));
  if (bind(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) fail("bind");
  if (endpoint.receive_buffer > 0 &&
      setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &endpoint.receive_buffer, sizeof endpoint.receive_buffer) != 0) {
    fail("SO_RCVBUF");
  }
  if (setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMP, &on, sizeof on) != 0) fail("SO_TIMESTAMP");
  ip_mreq membership{};
  membership.imr_multiaddr = endpoint.group;
  membership.imr_interface.s_addr = htonl(INADDR_ANY);
  if (setsockopt(fd_, IPPROTO_IP, IP_ADD_MEMBERSHIP, &membership, sizeof membership) != 0) {
    fail("joining the multicast group (is there a route for 224.0.0.0/4?)");
  }
}

UdpmReceiver::~UdpmReceiver() {
  if (fd_ >= 0) close(fd_);
}

int UdpmReceiver::receive(const Handler& handler) {
  std::array<mmsghdr, kBatch> messages{};
  std::array<iovec, kBatch> vectors{};
  std::array<sockaddr_in, kBatch> senders{};
  alignas(cmsghdr) std::array<std::array<char, CMSG_SPACE(sizeof(timeval))>, kBatch> controls{};
  for (size_t i = 0; i < messages.size(); ++i) {
    vectors[i] = {buffers_.data() + i * kDatagramBytes, kDatagramBytes};
    msghdr& header = messages[i].msg_hdr;
    header.msg_name = &senders[i];
    header.msg_namelen = sizeof senders[i];
    header.msg_iov = &vectors[i];
    header.msg_iovlen = 1;
    header.msg_control = controls[i].data();
    header.msg_controllen = controls[i].size();
  }
  const int received = recvmmsg(fd_, messages.data(), kBatch, MSG_DONTWAIT, nullptr);
  if (received < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return 0;
    throw TransportError("LCM failed while receiving on " + url_ + ": " + std::strerror(errno));
  }
  for (size_t i = 0; i < static_cast<size_t>(received); ++i) {
    const msghdr& header = messages[i].msg_hdr;
    int64_t utime = 0;
    for (cmsghdr* control = CMSG_FIRSTHDR(&header); control != nullptr;
         control = CMSG_NXTHDR(const_cast<msghdr*>(&header), control)) {
      if (control->cmsg_level == SOL_SOCKET && control->cmsg_type == SCM_TIMESTAMP) {
        timeval arrival;
        std::memcpy(&arrival, CMSG_DATA(control), sizeof arrival);
        utime = static_cast<int64_t>(arrival.tv_sec) * 1000000 + arrival.tv_usec;
      }
    }
    if (utime == 0) {
      timeval now;
      gettimeofday(&now, nullptr);
      utime = static_cast<int64_t>(now.tv_sec) * 1000000 + now.tv_usec;
    }
    if ((header.msg_flags & MSG_TRUNC) != 0) {
      ++discarded_;
      continue;
    }
    take(buffers_.data() + i * kDatagramBytes, static_cast<int>(messages[i].msg_len), senders[i], utime, handler);
  }
  return received;
}

void UdpmReceiver::take(const uint8_t* datagram, int size, const sockaddr_in& from, int64_t utime,
                        const Handler& handler) {
  const uint32_t magic = size >= kShortHeader ? bigEndian32(datagram) : 0;
  if (magic == kShortMagic && readChannel(datagram + kShortHeader, size - kShortHeader, channel_)) {
    const int payload = kShortHeader + static_cast<int>(channel_.size()) + 1;
    handler(channel_, datagram + payload, size - payload, utime);
  } else if (magic == kLongMagic && size >= kLongHeader) {
    takeFragment(datagram, size, from, utime, handler);
  } else {
    ++discarded_;
  }
}

// As LCM: fragments come in any order, one message per sender at a time; a fragment of another message
// from the same sender drops the incomplete one.
void UdpmReceiver::takeFragment(const uint8_t* datagram, int size, const sockaddr_in& from, int64_t utime,
                                const Handler& handler) {
  const uint32_t seqno = bigEndian32(datagram + 4);
  const uint32_t total = bigEndian32(datagram + 8);
  const uint32_t offset = bigEndian32(datagram + 12);
  const uint16_t number = bigEndian16(datagram + 16);
  const uint16_t count = bigEndian16(datagram + 18);
  const auto sender = std::make_pair(from.sin_addr.s_addr, from.sin_port);
  auto found = fragments_.find(sender);
  if (found != fragments_.end() && (found->second.seqno != seqno || found->second.data.size() != total)) {
    fragments_.erase(found);
    found = fragments_.end();
  }
  if (total > kMaxFragmentedBytes || count == 0 || number >= count) {
    ++discarded_;
    return;
  }
  if (found == fragments_.end()) {
    if (fragments_.size() >= kMaxSenders) fragments_.clear();
    found = fragments_.emplace(sender, Fragments{seqno, std::string(), std::vector<uint8_t>(total), count}).first;
  }
  Fragments& message = found->second;
  const uint8_t* data = datagram + kLongHeader;
  int length = size - kLongHeader;
  if (number == 0) {
    if (!readChannel(data, length, message.channel)) {
      fragments_.erase(found);
      ++discarded_;
      return;
    }
    data += message.channel.size() + 1;
    length -= static_cast<int>(message.channel.size()) + 1;
  }
  if (static_cast<uint64_t>(offset) + static_cast<uint64_t>(length) > total) {
    fragments_.erase(found);
    ++discarded_;
    return;
  }
  std::memcpy(message.data.data() + offset, data, static_cast<size_t>(length));
  if (--message.remaining > 0) return;
  const Fragments complete = std::move(message);
  fragments_.erase(found);
  if (!complete.channel.empty()) handler(complete.channel, complete.data.data(), static_cast<int>(total), utime);
}

}  // namespace handarm::transport
