#include "handarm/runtime/port_reservation.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

namespace handarm::runtime {
namespace {

constexpr int kAttempts = 100;

std::runtime_error socketError(const std::string& what, int port) {
  return std::runtime_error("cannot " + what + " UDP port " + std::to_string(port) + ": " + std::strerror(errno));
}

// A UDP socket bound to `port` (0: one the kernel picks) on every address, without SO_REUSEADDR: -1 (errno
// EADDRINUSE) while any other socket holds the port.
int bindAlone(int port) {
  const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::runtime_error(std::string("cannot open a UDP socket: ") + std::strerror(errno));
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_ANY);
  address.sin_port = htons(static_cast<uint16_t>(port));
  if (bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) == 0) return fd;
  const int error = errno;
  close(fd);
  errno = error;
  if (error == EADDRINUSE) return -1;
  throw socketError("bind", port);
}

int boundPort(int fd) {
  sockaddr_in address{};
  socklen_t length = sizeof address;
  if (getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) != 0) {
    throw std::runtime_error(std::string("cannot read the port of a UDP socket: ") + std::strerror(errno));
  }
  return ntohs(address.sin_port);
}

// The run's processes may bind the held port from now on. The held socket joins no multicast group, and with
// IP_MULTICAST_ALL off it gets no copy of the groups they join (by default a socket on the port gets them all).
void shareWithTheRun(int fd, int port) {
  const int on = 1, off = 0;
  if (setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &on, sizeof on) != 0) throw socketError("share", port);
  if (setsockopt(fd, IPPROTO_IP, IP_MULTICAST_ALL, &off, sizeof off) != 0) throw socketError("share", port);
}

}  // namespace

PortReservation::PortReservation() {
  sockets_.fill(-1);
  try {
    for (int attempt = 0; attempt < kAttempts; ++attempt) {
      sockets_[0] = bindAlone(0);
      if (sockets_[0] < 0) {
        throw std::runtime_error(std::string("cannot find a free UDP port: ") + std::strerror(errno));
      }
      port_ = boundPort(sockets_[0]);
      bool held = port_ <= transport::kMaxRunPort;
      for (int offset = 1; held && offset <= transport::kDeliveryPorts; ++offset) {
        sockets_[static_cast<size_t>(offset)] = bindAlone(port_ + offset);
        held = sockets_[static_cast<size_t>(offset)] >= 0;
      }
      if (held) {
        for (size_t offset = 0; offset < sockets_.size(); ++offset) {
          shareWithTheRun(sockets_[offset], port_ + static_cast<int>(offset));
        }
        return;
      }
      release();
    }
  } catch (...) {
    release();
    throw;
  }
  throw std::runtime_error("cannot find " + std::to_string(transport::kDeliveryPorts + 1) +
                           " free UDP ports in a row (" + std::to_string(kAttempts) + " tries)");
}

PortReservation::~PortReservation() { release(); }

void PortReservation::release() {
  for (int& fd : sockets_) {
    if (fd >= 0) close(fd);
    fd = -1;
  }
}

}  // namespace handarm::runtime
