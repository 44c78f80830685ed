// The message types of a run and the channel each one travels on: `<PREFIX><SUFFIX>`, e.g. the joint
// state of run prefix "RUN7_" on "RUN7_STATE". One type, one channel, so a typed publish or subscribe
// needs no channel argument and a log can be decoded by channel or by fingerprint alike.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "handarm/force_t.hpp"
#include "handarm/gains_t.hpp"
#include "handarm/ik_status_t.hpp"
#include "handarm/joint_command_t.hpp"
#include "handarm/joint_state_t.hpp"
#include "handarm/mac_rejections_t.hpp"
#include "handarm/process_status_t.hpp"
#include "handarm/run_control_t.hpp"
#include "handarm/run_description_t.hpp"
#include "handarm/setpoint_t.hpp"

namespace handarm::transport {

template <class Message>
struct ChannelOf;  // every message type of a run specialises this with its channel suffix

// `delivery_port`: on udpm://, the offset after the run's port P of the port that carries the message to
// the processes that act on it (0: none, it travels on P alone, which carries every message; channels.hpp).
#define HANDARM_CHANNEL(Message, suffix_text, port_offset) \
  template <>                                              \
  struct ChannelOf<Message> {                              \
    static constexpr const char* suffix = suffix_text;     \
    static constexpr int delivery_port = port_offset;      \
  }

// The plant hears P+4, the IK P+2 and P+3, the supervisor P+2 and P+5, every process P+1.
HANDARM_CHANNEL(handarm::joint_state_t, "STATE", 2);
HANDARM_CHANNEL(handarm::joint_command_t, "COMMAND", 4);
HANDARM_CHANNEL(handarm::force_t, "FORCE", 3);
HANDARM_CHANNEL(handarm::setpoint_t, "SETPOINT", 3);
HANDARM_CHANNEL(handarm::gains_t, "GAINS", 0);
HANDARM_CHANNEL(handarm::ik_status_t, "IK_STATUS", 5);
HANDARM_CHANNEL(handarm::process_status_t, "HEARTBEAT", 1);
HANDARM_CHANNEL(handarm::run_control_t, "RUN_CONTROL", 1);
HANDARM_CHANNEL(handarm::mac_rejections_t, "MAC_REJECTS", 0);  // for the launcher and the logger alone
// No longer than the longest suffix above: a longer one would shorten the longest run id.
HANDARM_CHANNEL(handarm::run_description_t, "DESCRIPTION", 1);

#undef HANDARM_CHANNEL

// lcm-gen's encode trusts the size fields (num_joints, ...) and reads past the end of a shorter
// vector. These say what is wrong ("num_joints 5 but position holds 3"), or "" if the sizes agree.
std::string sizeMismatch(const handarm::joint_state_t& message);
std::string sizeMismatch(const handarm::joint_command_t& message);
std::string sizeMismatch(const handarm::force_t& message);
std::string sizeMismatch(const handarm::setpoint_t& message);
std::string sizeMismatch(const handarm::run_description_t& message);
template <class Message>
std::string sizeMismatch(const Message&) {  // the types without variable-length arrays
  return {};
}

// The length of the encoded message that `data` holds if it is a `Message`, read from its length
// fields alone (array counts, string lengths) and each checked against the `size` bytes; -1 if one
// does not fit. lcm-gen's decode trusts them: it resizes an array to its count before it looks at the
// bytes, its bounds check computes 8 * count in an int (which overflows from 2^28 on and lets it read
// past the buffer), and on a string length of INT32_MIN it copies 2 GB. messages.cpp lists each
// type's fields; if they drift from lcmtypes/, no message of the type decodes (test_transport fails).
int wireLength(const handarm::joint_state_t&, const void* data, int size);
int wireLength(const handarm::joint_command_t&, const void* data, int size);
int wireLength(const handarm::force_t&, const void* data, int size);
int wireLength(const handarm::setpoint_t&, const void* data, int size);
int wireLength(const handarm::gains_t&, const void* data, int size);
int wireLength(const handarm::ik_status_t&, const void* data, int size);
int wireLength(const handarm::process_status_t&, const void* data, int size);
int wireLength(const handarm::run_control_t&, const void* data, int size);
int wireLength(const handarm::mac_rejections_t&, const void* data, int size);
int wireLength(const handarm::run_description_t&, const void* data, int size);

// Decodes `message` from exactly `size` received bytes; false if they are anything else: another type,
// too few or too many bytes, or length fields they cannot hold. Every decode of received bytes goes
// through here.
// lcm-gen's decode resizes an array only when its count is not 0, so a message decoded into an object
// that held a longer one keeps the old elements: these cut every array to its count (never allocating).
void fitArraysToCounts(handarm::joint_state_t& message);
void fitArraysToCounts(handarm::joint_command_t& message);
void fitArraysToCounts(handarm::force_t& message);
void fitArraysToCounts(handarm::setpoint_t& message);
void fitArraysToCounts(handarm::run_description_t& message);
template <class Message>
void fitArraysToCounts(Message&) {}  // the types without variable-length arrays

template <class Message>
bool decodeExactly(Message& message, const void* data, int size) {
  if (wireLength(message, data, size) != size || message.decode(data, 0, size) != size) return false;
  fitArraysToCounts(message);
  return true;
}

template <class... Messages>
struct MessageList {};

// Every top-level message type (force_sensor_t is only ever nested in force_t). Each but the run
// description has a table of its own in the run folder.
using RunMessages = MessageList<handarm::joint_state_t, handarm::joint_command_t, handarm::force_t, handarm::setpoint_t,
                                handarm::gains_t, handarm::ik_status_t, handarm::process_status_t,
                                handarm::run_control_t, handarm::mac_rejections_t, handarm::run_description_t>;

// The channel suffixes of a list of types, e.g. channelSuffixes(RunMessages{}).
template <class... Messages>
std::vector<std::string> channelSuffixes(MessageList<Messages...>) {
  return {ChannelOf<Messages>::suffix...};
}

// The delivery port offset of the run channel ending in `suffix` (ChannelOf::delivery_port), 0 for any
// other channel.
int deliveryPortOffset(std::string_view suffix);

namespace detail {
// lcm-gen's decode leaves its fingerprint variable unset when the buffer is shorter than 8 bytes and
// then returns early; inlined here, GCC cannot see that and warns about the generated header (clang
// knows no such warning, and would warn about the pragma).
#ifndef __clang__
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
template <class Visitor, class First, class... Rest>
bool decodeFirstMatch(const void* data, int size, Visitor& visitor, MessageList<First, Rest...>) {
  First message;
  if (decodeExactly(message, data, size)) {  // a walk of the length fields, then the fingerprint: cheap on a miss
    visitor(message);
    return true;
  }
  if constexpr (sizeof...(Rest) > 0) {
    return decodeFirstMatch(data, size, visitor, MessageList<Rest...>{});
  } else {
    return false;
  }
}
#ifndef __clang__
#pragma GCC diagnostic pop
#endif
}  // namespace detail

// Decodes an encoded message of any run type and calls `visitor(const Message&)` with it. Returns false
// (and calls nothing) if the bytes are no complete message of any of the types.
template <class Visitor>
bool decodeRunMessage(const void* data, int size, Visitor&& visitor) {
  return detail::decodeFirstMatch(data, size, visitor, RunMessages{});
}

}  // namespace handarm::transport
