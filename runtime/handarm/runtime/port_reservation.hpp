// The UDP ports of a run on this host, P to P + kDeliveryPorts (transport/channels.hpp), held by the launcher
// from its plan to the run's end, so that no other run and no kernel-chosen port can take one of them between
// the choice and the binds of the run's processes. Choosing by binding and closing a probe left that window
// open: about one clean run in 40 failed with "Address already in use" in the supervisor.
//
// How it holds a port and still lets the run's processes bind it: they bind with SO_REUSEADDR (UdpmReceiver,
// as LCM's own udpm receiver), and on Linux a UDP bind succeeds beside other sockets only when all of them have
// SO_REUSEADDR set at that moment. Each port is bound here first without it, which fails while any socket holds
// the port (so two launchers never hold the same one), and then SO_REUSEADDR is set on the bound socket. From
// then on the run's processes (and lcm-spy, lcm-logger) bind beside it, while every bind without SO_REUSEADDR
// fails: another launcher's reservation or probe, and the ephemeral port the kernel gives a socket that sends
// or connects unbound (LCM's send sockets), which therefore skips the held ports.
#pragma once

#include <array>

#include "handarm/transport/channels.hpp"

namespace handarm::runtime {

class PortReservation {
 public:
  // Holds P..P + kDeliveryPorts for a P the kernel picks. Throws std::runtime_error when no such run of free
  // ports is found or a socket cannot be had, with the reason.
  PortReservation();
  ~PortReservation();
  PortReservation(const PortReservation&) = delete;
  PortReservation& operator=(const PortReservation&) = delete;

  int port() const { return port_; }  // P, the run's own port (the URL's)

 private:
  void release();

  std::array<int, transport::kDeliveryPorts + 1> sockets_;  // bound to P + index
  int port_ = 0;
};

}  // namespace handarm::runtime
