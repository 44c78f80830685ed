#include "handarm/transport/event_log.hpp"

#include <lcm/lcm-cpp.hpp>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace handarm::transport {
namespace {

// Every event of an LCM log starts with this word, big-endian (lcm/eventlog.c's MAGIC).
constexpr unsigned char kEventSyncWord[4] = {0xED, 0xA1, 0xDA, 0x01};

}  // namespace

struct EventLogWriter::Impl {
  explicit Impl(const std::string& path) : file(path, "w") {}
  lcm::LogFile file;
};

EventLogWriter::EventLogWriter(const std::string& path) : path_(path) {
  errno = 0;
  impl_ = std::make_unique<Impl>(path);
  if (!impl_->file.good()) {
    throw TransportError("cannot create LCM log '" + path + "'" +
                         (errno != 0 ? ": " + std::string(std::strerror(errno)) : ""));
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

struct EventLogReader::Impl {
  explicit Impl(const std::string& path) : file(path, "r") {}
  lcm::LogFile file;
};

EventLogReader::EventLogReader(const std::string& path) {
  errno = 0;
  impl_ = std::make_unique<Impl>(path);
  if (!impl_->file.good()) {
    throw TransportError("cannot open LCM log '" + path + "'" +
                         (errno != 0 ? ": " + std::string(std::strerror(errno)) : ""));
  }
  // LCM's reader skips any bytes up to the next event's sync word: a CSV would read as a log of 0 events.
  std::FILE* file = impl_->file.getFilePtr();
  unsigned char start[4] = {};
  const size_t read = std::fread(start, 1, sizeof start, file);
  if (read > 0 && (read < sizeof start || std::memcmp(start, kEventSyncWord, sizeof start) != 0)) {
    throw TransportError("'" + path + "' is not an LCM log (it does not start with an LCM event)");
  }
  std::rewind(file);
}

EventLogReader::~EventLogReader() = default;

bool EventLogReader::next(const std::function<void(const RawMessage&)>& handler) {
  const lcm::LogEvent* event = impl_->file.readNextEvent();
  if (event == nullptr) return false;
  handler(RawMessage{event->channel, event->data, event->datalen, event->timestamp});
  return true;
}

}  // namespace handarm::transport
