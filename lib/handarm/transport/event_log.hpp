// An .lcmlog file in lcm-logger's format, for replay with lcm-logplayer (or lcm-logplayer-gui with
// build/share/java/handarm_lcmtypes.jar on the CLASSPATH).
#pragma once

#include <memory>
#include <string>

#include "handarm/transport/bus.hpp"

namespace handarm::transport {

class EventLogWriter {
 public:
  // Creates or truncates `path`; throws TransportError naming it if that fails.
  explicit EventLogWriter(const std::string& path);
  ~EventLogWriter();
  EventLogWriter(const EventLogWriter&) = delete;
  EventLogWriter& operator=(const EventLogWriter&) = delete;

  // Appends one event, stamped with its receive time, and flushes it to the kernel so that a killed
  // logger loses nothing. Throws TransportError if the write fails.
  void write(const RawMessage& message);

 private:
  struct Impl;
  std::string path_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace handarm::transport
