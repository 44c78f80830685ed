#include "handarm/transport/event_log.hpp"

#include <lcm/lcm-cpp.hpp>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace handarm::transport {

struct EventLogWriter::Impl {
  explicit Impl(const std::string& path) : file(path, "w") {}
  lcm::LogFile file;
};

EventLogWriter::EventLogWriter(const std::string& path) : path_(path) {
  errno = 0;
  impl_ = std::make_unique<Impl>(path);
  if (!impl_->file.good()) {
    throw TransportError("cannot create LCM log '" + path + "'" + (errno != 0 ? ": " + std::string(std::strerror(errno)) : ""));
  }
}

EventLogWriter::~EventLogWriter() = default;

void EventLogWriter::write(const RawMessage& message) {
  lcm::LogEvent event;
  event.eventnum = 0;  // LogFile numbers the events itself
  event.timestamp = message.receive_utime;
  event.channel = message.channel;
  event.datalen = message.size;
  event.data = const_cast<void*>(message.data);  // LogFile only reads it
  if (impl_->file.writeEvent(&event) != 0 || std::fflush(impl_->file.getFilePtr()) != 0) {
    throw TransportError("cannot write to LCM log '" + path_ + "': " + std::strerror(errno));
  }
}

}  // namespace handarm::transport
