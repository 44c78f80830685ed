#pragma once

#include <stdexcept>

namespace handarm::transport {

// Every failure of the transport that a user can cause: a bad URL, port, prefix or channel, a bus that
// cannot be opened, a reply that never came.
class TransportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace handarm::transport
