// The wall clock as the run's messages carry it (heartbeats, run control, reception times): µs since the epoch.
#pragma once

#include <chrono>
#include <cstdint>

namespace handarm::io {

inline int64_t wallMicroseconds() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace handarm::io
