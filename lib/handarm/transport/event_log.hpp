// An .lcmlog file in lcm-logger's format, for replay with lcm-logplayer (or lcm-logplayer-gui with
// build/share/java/handarm_lcmtypes.jar on the CLASSPATH).
#pragma once

#include <functional>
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

// Reads an .lcmlog (lcm-logger's or ours) event by event, for replay into the logger.
class EventLogReader {
 public:
  // Opens `path`; throws TransportError naming it if that fails.
  explicit EventLogReader(const std::string& path);
  ~EventLogReader();
  EventLogReader(const EventLogReader&) = delete;
  EventLogReader& operator=(const EventLogReader&) = delete;

  // Calls `handler` with the next event (its timestamp as receive_utime); false at the end of the log.
  // A log cut off in the middle of an event (a killed writer) ends before that event.
  bool next(const std::function<void(const RawMessage&)>& handler);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace handarm::transport
