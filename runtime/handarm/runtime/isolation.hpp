// handarm-run --isolated: the run in a private network namespace with only a loopback interface and
// multicast routed to it, so that its LCM traffic cannot leave this host nor meet another run's.
#pragma once

namespace handarm::runtime {

// Moves this process (and every child it starts afterwards) into a new network namespace: as root
// (or with CAP_SYS_ADMIN) directly, otherwise inside a new user namespace where the kernel permits
// it. Brings lo up and routes 224.0.0.0/4 to it. Throws std::runtime_error saying why it cannot.
void enterPrivateNetwork();

}  // namespace handarm::runtime
