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

// Walks an encoded message's fields from its start, checking each against the bytes left; after a
// failed step every later one fails too, and length() is -1.
class WireReader {
 public:
  WireReader(const void* data, int size) : next_(static_cast<const uint8_t*>(data)), size_(size), left_(size) {}

  WireReader& skip(int64_t bytes) {
    if (bytes < 0 || bytes > left_) {
      left_ = -1;
    } else {
      next_ += bytes;
      left_ -= bytes;
    }
    return *this;
  }
  WireReader& int64s(int n) { return skip(8 * n); }
  WireReader& doubles(int64_t n) { return skip(8 * n); }
  WireReader& int32s(int n) { return skip(4 * n); }

  // A string: its length, counting the NUL (so at least 1), then its bytes.
  WireReader& string() {
    const int32_t length = int32();
    return length >= 1 ? skip(length) : skip(-1);
  }

  // An array count, which must be >= 0 and leave room for `n` elements of at least `element_bytes`.
  int32_t count(int64_t element_bytes) {
    const int32_t n = int32();
    if (n < 0 || n * element_bytes > left_) skip(-1);
    return ok() ? n : 0;
  }

  // What every run message starts with: fingerprint, utime, run_id, tick.
  WireReader& header() { return int64s(2).string().int64s(1); }

  bool ok() const { return left_ >= 0; }
  int length() const { return ok() ? static_cast<int>(size_ - left_) : -1; }

 private:
  int32_t int32() {
    if (left_ < 4) {
      skip(-1);
      return 0;
    }
    const auto value = static_cast<int32_t>(uint32_t{next_[0]} << 24 | uint32_t{next_[1]} << 16 |
                                            uint32_t{next_[2]} << 8 | uint32_t{next_[3]});
    skip(4);
    return value;
  }

  const uint8_t* next_;
  int64_t size_;
  int64_t left_;  // -1 once a field did not fit
};

// force_sensor_t: name, force_sensor[3], torque_sensor[3], force_base[3], torque_base[3], contact.
constexpr int64_t kMinSensorBytes = 4 + 1 + 12 * 8 + 1;

template <class... Messages>
int deliveryPortOffsetOf(std::string_view suffix, MessageList<Messages...>) {
  int offset = 0;
  ((suffix == ChannelOf<Messages>::suffix ? (offset = ChannelOf<Messages>::delivery_port, true) : false) || ...);
  return offset;
}

}  // namespace

int deliveryPortOffset(std::string_view suffix) { return deliveryPortOffsetOf(suffix, RunMessages{}); }

void fitArraysToCounts(handarm::joint_state_t& message) {
  const auto joints = static_cast<size_t>(message.num_joints);
  message.position.resize(joints);
  message.velocity.resize(joints);
  message.effort.resize(joints);
}

void fitArraysToCounts(handarm::joint_command_t& message) {
  const auto joints = static_cast<size_t>(message.num_joints);
  message.position.resize(joints);
  message.velocity.resize(joints);
}

void fitArraysToCounts(handarm::force_t& message) { message.sensors.resize(static_cast<size_t>(message.num_sensors)); }

void fitArraysToCounts(handarm::run_description_t& message) {
  const auto joints = static_cast<size_t>(message.num_joints);
  message.joint_names.resize(joints);
  message.joint_types.resize(joints);
  message.lower_limits.resize(joints);
  message.upper_limits.resize(joints);
  const auto groups = static_cast<size_t>(message.num_groups);
  message.group_names.resize(groups);
  message.group_joints.resize(groups);
}

void fitArraysToCounts(handarm::setpoint_t& message) {
  message.x_d.resize(static_cast<size_t>(message.task_dim));
  message.xdot_d.resize(static_cast<size_t>(message.task_dim));
  message.f_d.resize(static_cast<size_t>(message.force_dim));
}

int wireLength(const handarm::joint_state_t&, const void* data, int size) {
  WireReader wire(data, size);
  const int32_t joints = wire.header().count(3 * 8);
  return wire.doubles(3 * int64_t{joints}).length();
}

int wireLength(const handarm::joint_command_t&, const void* data, int size) {
  WireReader wire(data, size);
  const int32_t joints = wire.header().count(2 * 8);
  return wire.doubles(2 * int64_t{joints}).length();
}

int wireLength(const handarm::force_t&, const void* data, int size) {
  WireReader wire(data, size);
  const int32_t sensors = wire.header().count(kMinSensorBytes);
  for (int32_t i = 0; i < sensors && wire.ok(); ++i) wire.string().doubles(12).skip(1);
  return wire.length();
}

int wireLength(const handarm::setpoint_t&, const void* data, int size) {
  WireReader wire(data, size);
  const int32_t task_dim = wire.header().count(2 * 8);
  const int32_t force_dim = wire.doubles(2 * int64_t{task_dim}).count(8);
  return wire.doubles(force_dim).length();
}

int wireLength(const handarm::gains_t&, const void* data, int size) {
  return WireReader(data, size).header().doubles(3).string().length();  // alpha1..3, behaviour
}

int wireLength(const handarm::ik_status_t&, const void* data, int size) {
  // tracking_error, iterations, solver_us, status, dropped_messages
  return WireReader(data, size).header().doubles(1).int32s(1).doubles(1).string().int64s(1).length();
}

int wireLength(const handarm::process_status_t&, const void* data, int size) {
  // name, pid, state, exit_code, restarts, cpu_usage, rss_bytes
  return WireReader(data, size).header().string().int32s(1).string().int32s(2).doubles(1).int64s(1).length();
}

int wireLength(const handarm::run_control_t&, const void* data, int size) {
  return WireReader(data, size).header().skip(1).string().length();  // command, reason
}

int wireLength(const handarm::mac_rejections_t&, const void* data, int size) {
  return WireReader(data, size).header().string().int64s(3).length();  // name, unsigned_messages, forged, replayed
}

int wireLength(const handarm::run_description_t&, const void* data, int size) {
  WireReader wire(data, size);
  wire.header().string().string().doubles(1).int64s(1);  // scenario, config_sha256, tick_period, last_tick
  // joint_names, joint_types (a string is at least 5 bytes), lower_limits, upper_limits
  const int32_t joints = wire.count(2 * 5 + 2 * 8);
  for (int32_t i = 0; i < 2 * joints && wire.ok(); ++i) wire.string();
  const int32_t groups = wire.doubles(2 * int64_t{joints}).count(2 * 5);
  for (int32_t i = 0; i < 2 * groups && wire.ok(); ++i) wire.string();  // group_names, group_joints
  return wire.length();
}

std::string sizeMismatch(const handarm::run_description_t& m) {
  const std::string joints = firstMismatch("num_joints", m.num_joints,
                                           {{"joint_names", m.joint_names.size()},
                                            {"joint_types", m.joint_types.size()},
                                            {"lower_limits", m.lower_limits.size()},
                                            {"upper_limits", m.upper_limits.size()}});
  return joints.empty()
             ? firstMismatch("num_groups", m.num_groups,
                             {{"group_names", m.group_names.size()}, {"group_joints", m.group_joints.size()}})
             : joints;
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
