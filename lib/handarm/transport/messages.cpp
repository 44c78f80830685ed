#include "handarm/transport/messages.hpp"

#include <initializer_list>
#include <utility>

namespace handarm::transport {

namespace {

std::string firstMismatch(const char* size_name, int32_t size,
                          std::initializer_list<std::pair<const char*, size_t>> arrays) {
  if (size < 0) return std::string(size_name) + " " + std::to_string(size) + " is negative";
  for (const auto& [array_name, length] : arrays) {
    if (length != static_cast<size_t>(size)) {
      return std::string(size_name) + " " + std::to_string(size) + " but " + array_name + " holds " +
             std::to_string(length);
    }
  }
  return {};
}

// Reads an encoded message's big-endian fields from its start, each checked against the bytes left.
class WireReader {
 public:
  WireReader(const void* data, int size) : next_(static_cast<const uint8_t*>(data)), left_(size) {}

  bool skip(int64_t bytes) {
    if (bytes < 0 || bytes > left_) return false;
    next_ += bytes;
    left_ -= bytes;
    return true;
  }

  bool int32(int32_t& value) {
    if (left_ < 4) return false;
    value = static_cast<int32_t>(uint32_t{next_[0]} << 24 | uint32_t{next_[1]} << 16 | uint32_t{next_[2]} << 8 |
                                 uint32_t{next_[3]});
    return skip(4);
  }

  // A count of elements of at least `element_bytes` each that the bytes left can hold.
  bool count(int64_t element_bytes, int32_t& n) { return int32(n) && n >= 0 && n * element_bytes <= left_; }

  // What every run message starts with: fingerprint, utime, run_id, tick.
  bool header() {
    int32_t run_id_length = 0;
    return skip(8 + 8) && int32(run_id_length) && skip(run_id_length) && skip(8);
  }

 private:
  const uint8_t* next_;
  int64_t left_;
};

constexpr int64_t kDoubleBytes = 8;

}  // namespace

bool countsFit(const handarm::joint_state_t&, const void* data, int size) {
  WireReader wire(data, size);
  int32_t joints = 0;
  return wire.header() && wire.count(3 * kDoubleBytes, joints);
}

bool countsFit(const handarm::joint_command_t&, const void* data, int size) {
  WireReader wire(data, size);
  int32_t joints = 0;
  return wire.header() && wire.count(2 * kDoubleBytes, joints);
}

bool countsFit(const handarm::force_t&, const void* data, int size) {
  WireReader wire(data, size);
  int32_t sensors = 0;
  return wire.header() && wire.count(handarm::force_sensor_t()._getEncodedSizeNoHash(), sensors);  // empty name
}

bool countsFit(const handarm::setpoint_t&, const void* data, int size) {
  WireReader wire(data, size);
  int32_t task_dim = 0, force_dim = 0;
  return wire.header() && wire.count(2 * kDoubleBytes, task_dim) && wire.skip(2 * kDoubleBytes * task_dim) &&
         wire.count(kDoubleBytes, force_dim);
}

std::string sizeMismatch(const handarm::joint_state_t& m) {
  return firstMismatch("num_joints", m.num_joints,
                       {{"position", m.position.size()}, {"velocity", m.velocity.size()}, {"effort", m.effort.size()}});
}

std::string sizeMismatch(const handarm::joint_command_t& m) {
  return firstMismatch("num_joints", m.num_joints, {{"position", m.position.size()}, {"velocity", m.velocity.size()}});
}

std::string sizeMismatch(const handarm::force_t& m) {
  return firstMismatch("num_sensors", m.num_sensors, {{"sensors", m.sensors.size()}});
}

std::string sizeMismatch(const handarm::setpoint_t& m) {
  const std::string task = firstMismatch("task_dim", m.task_dim, {{"x_d", m.x_d.size()}, {"xdot_d", m.xdot_d.size()}});
  return task.empty() ? firstMismatch("force_dim", m.force_dim, {{"f_d", m.f_d.size()}}) : task;
}

}  // namespace handarm::transport
