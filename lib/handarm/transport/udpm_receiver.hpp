// The receiving side of LCM's udpm:// provider, in the thread that handles the bus. LCM 1.3.1 gives every
// subscribed port a reader thread that takes each datagram and hands it on through a pipe: two wake-ups and
// five system calls (select, recvmsg, write, read, a futex) per message, in every process that hears it. A
// UdpmReceiver reads its socket itself, many datagrams per recvmmsg, and takes LCM's wire format (short
// messages "LC02", fragmented ones "LC03"), so that it hears every LCM publisher and LCM's tools hear us.
// Sending stays with LCM (lcm_publish), which never starts a thread.
#pragma once

#include <netinet/in.h>

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace handarm::transport {

class UdpmReceiver {
 public:
  // One complete message: its channel, its payload and the kernel's time of arrival (µs since the epoch).
  using Handler = std::function<void(const std::string& channel, const void* data, int size, int64_t utime)>;

  // Joins the multicast group of `url` (udpm://GROUP:PORT?recv_buf_size=N...) on its port, as LCM does
  // (SO_REUSEADDR, so that every process on the host hears the port). Throws TransportError naming the
  // URL if the system refuses.
  explicit UdpmReceiver(const std::string& url);
  ~UdpmReceiver();
  UdpmReceiver(const UdpmReceiver&) = delete;
  UdpmReceiver& operator=(const UdpmReceiver&) = delete;

  static constexpr int kBatch = 16;  // datagrams per recvmmsg

  int fileDescriptor() const { return fd_; }

  // Reads what waits on the socket, without blocking (kBatch datagrams at most), and calls `handler` with each
  // complete message. Returns how many datagrams it read (0: none waited); throws TransportError if the
  // socket fails.
  int receive(const Handler& handler);

  int64_t discarded() const { return discarded_; }  // datagrams that were no LCM message

 private:
  struct Fragments {
    uint32_t seqno = 0;
    std::string channel;
    std::vector<uint8_t> data;
    int remaining = 0;
  };
  void take(const uint8_t* datagram, int size, const sockaddr_in& from, int64_t utime, const Handler& handler);
  void takeFragment(const uint8_t* datagram, int size, const sockaddr_in& from, int64_t utime, const Handler& handler);

  std::string url_;
  int fd_ = -1;
  std::vector<uint8_t> buffers_;                                  // kBatch datagrams of up to 64 kB
  std::string channel_;                                           // of the short message being handled
  std::map<std::pair<uint32_t, uint16_t>, Fragments> fragments_;  // by sender (address, port)
  int64_t discarded_ = 0;
};

}  // namespace handarm::transport
