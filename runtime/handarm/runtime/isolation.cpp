#include "handarm/runtime/isolation.hpp"

#include <arpa/inet.h>
#include <net/if.h>
#include <net/route.h>
#include <netinet/in.h>
#include <sched.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

namespace handarm::runtime {
namespace {

[[noreturn]] void fail(const std::string& what, int error) {
  throw std::runtime_error("--isolated: " + what + ": " + std::strerror(error));
}

sockaddr ipv4(const char* address) {
  sockaddr_in in{};
  in.sin_family = AF_INET;
  inet_pton(AF_INET, address, &in.sin_addr);
  sockaddr out{};
  std::memcpy(&out, &in, sizeof in);
  return out;
}

}  // namespace

void enterPrivateNetwork() {
  if (unshare(CLONE_NEWNET) != 0) {
    const int as_is = errno;
    if (unshare(CLONE_NEWUSER | CLONE_NEWNET) != 0) {
      fail("cannot create a network namespace (" + std::string(std::strerror(as_is)) + "; in a user namespace", errno);
    }
  }
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) fail("cannot open a socket in the new namespace", errno);
  ifreq loopback{};
  std::strncpy(loopback.ifr_name, "lo", IFNAMSIZ - 1);
  int error = 0;
  if (ioctl(fd, SIOCGIFFLAGS, &loopback) != 0) error = errno;
  loopback.ifr_flags = static_cast<short>(loopback.ifr_flags | IFF_UP | IFF_RUNNING);
  if (error == 0 && ioctl(fd, SIOCSIFFLAGS, &loopback) != 0) error = errno;
  if (error != 0) {
    close(fd);
    fail("cannot bring up lo", error);
  }
  // ip route add 224.0.0.0/4 dev lo: LCM's multicast has no other way out of a namespace without one.
  char device[] = "lo";
  rtentry route{};
  route.rt_dst = ipv4("224.0.0.0");
  route.rt_genmask = ipv4("240.0.0.0");
  route.rt_flags = RTF_UP;
  route.rt_dev = device;
  if (ioctl(fd, SIOCADDRT, &route) != 0) error = errno;
  close(fd);
  if (error != 0) fail("cannot route 224.0.0.0/4 to lo", error);
}

}  // namespace handarm::runtime
