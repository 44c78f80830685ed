// example_plant: a "robot" outside the simulator that takes the plant's place in a handarm run, written
// against LCM and the handarm message types only (no handarm library), as a real robot's driver would be.
// It follows docs/plant-contract.md in lockstep (run.clock: lockstep): heartbeats on <PREFIX>HEARTBEAT from the start,
// tick 0 once the run's IK and supervisor have sent theirs (or the launcher said START), then for every tick k FORCE
// and STATE out, tick k's COMMAND in (the state re-sent when no reply came within the reply timeout), and one step. Its
// joints follow the commanded positions with a first-order lag of time constant tau, q_{k+1} = q_k + (1 - e^{-T/tau})
// (q_cmd - q_k), the set-point clamped into the position limits and each step's motion into the velocity limits. It
// measures no torque (effort 0) and no force (its force sensors read 0, without contact).
// It listens on the run's port P, which carries every message, and sends each message both there and on its
// delivery port (P+2 the state, P+3 the force, P+1 the heartbeat), where the IK and the others listen.
// With --key-file (the run's key, as for handarm-run --only ... --key-file) it signs what it sends and takes only
// what is signed with that key and new from its sender (the contract's "Authentication", with libsodium); without
// it, for a run with run.authenticate: false, it signs nothing and takes everything.
//
//   example_plant --run-id ID --prefix PREFIX --period T --duration D --initial-q Q1,Q2,...
//                 --lower L1,... --upper U1,... --max-velocity V1,... [--sensors LINK,...] [--time-constant tau]
//                 [--reply-timeout S] [--heartbeat-timeout S] [--lcm-url URL] [--key-file FILE]
//
// Exit 0 after the answer to the last tick's state, 2 on bad arguments, 1 when the IK stops answering, 130 when stopped
// by SIGINT or SIGTERM.
#include <signal.h>
#include <sodium.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "handarm/force_t.hpp"
#include "handarm/joint_command_t.hpp"
#include "handarm/joint_state_t.hpp"
#include "handarm/process_status_t.hpp"
#include "handarm/run_control_t.hpp"

namespace {

using Clock = std::chrono::steady_clock;

volatile sig_atomic_t stop_requested = 0;
void requestStop(int) { stop_requested = 1; }

struct Options {
  std::string run_id, prefix, lcm_url, key_file;
  double period = 0, duration = 0, time_constant = 0.02, reply_timeout = 0.5, heartbeat_timeout = 2.0;
  std::vector<double> initial_q, lower, upper, max_velocity;
  std::vector<std::string> sensors;
};

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> items;
  std::istringstream in(text);
  for (std::string item; std::getline(in, item, ',');) items.push_back(item);
  return items;
}

double number(const std::string& option, const std::string& text) {
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(value)) {
    throw std::invalid_argument(option + ": '" + text + "' is not a number");
  }
  return value;
}

Options parse(int argc, char** argv) {
  std::map<std::string, std::string> given;
  for (int i = 1; i < argc; i += 2) {
    if (i + 1 >= argc) throw std::invalid_argument(std::string(argv[i]) + " needs a value");
    given[argv[i]] = argv[i + 1];
  }
  Options options;
  const auto take = [&](const std::string& option, bool required) {
    const auto found = given.find(option);
    if (found == given.end()) {
      if (required) throw std::invalid_argument(option + " is required");
      return std::string();
    }
    std::string value = found->second;
    given.erase(found);
    return value;
  };
  const auto numbers = [&](const std::string& option) {
    std::vector<double> values;
    for (const std::string& item : split(take(option, true))) values.push_back(number(option, item));
    return values;
  };
  const auto positive = [&](const std::string& option, double& value, bool required) {
    const std::string text = take(option, required);
    if (!text.empty()) value = number(option, text);
    if (value <= 0) throw std::invalid_argument(option + ": '" + text + "' is not positive");
  };
  options.run_id = take("--run-id", true);
  options.prefix = take("--prefix", false);
  options.lcm_url = take("--lcm-url", false);
  options.key_file = take("--key-file", false);
  positive("--period", options.period, true);
  positive("--duration", options.duration, true);
  positive("--time-constant", options.time_constant, false);
  positive("--reply-timeout", options.reply_timeout, false);
  positive("--heartbeat-timeout", options.heartbeat_timeout, false);
  options.initial_q = numbers("--initial-q");
  options.lower = numbers("--lower");
  options.upper = numbers("--upper");
  options.max_velocity = numbers("--max-velocity");
  options.sensors = split(take("--sensors", false));
  if (!given.empty()) throw std::invalid_argument("unknown option " + given.begin()->first);
  const size_t joints = options.initial_q.size();
  if (options.lower.size() != joints || options.upper.size() != joints || options.max_velocity.size() != joints) {
    throw std::invalid_argument("--initial-q, --lower, --upper and --max-velocity need one value per joint");
  }
  for (size_t j = 0; j < joints; ++j) {
    if (!(options.lower[j] <= options.initial_q[j] && options.initial_q[j] <= options.upper[j])) {
      throw std::invalid_argument("--initial-q: joint " + std::to_string(j + 1) + " outside its limits");
    }
  }
  if (options.lcm_url.empty() && std::getenv("LCM_DEFAULT_URL")) options.lcm_url = std::getenv("LCM_DEFAULT_URL");
  if (options.lcm_url.empty()) throw std::invalid_argument("give --lcm-url or set LCM_DEFAULT_URL");
  return options;
}

// `url` (udpm://GROUP:PORT?OPTIONS) on PORT + offset: one of the run's delivery ports.
std::string deliveryUrl(const std::string& url, int offset) {
  const size_t end = std::min(url.find('?'), url.size());
  const size_t colon = url.rfind(':', end);
  if (url.rfind("udpm://", 0) != 0 || colon < 7 || colon == std::string::npos) {
    throw std::invalid_argument("--lcm-url '" + url + "': give udpm://GROUP:PORT");
  }
  return url.substr(0, colon + 1) + std::to_string(std::stoi(url.substr(colon + 1, end - colon - 1)) + offset) +
         url.substr(end);
}

// The run's MAC (docs/plant-contract.md, "Authentication"): after the LCM payload a 48-byte trailer, sender (8
// bytes, big-endian), counter (8), tag (32) = keyed BLAKE2b-256 of: the channel's length (1 byte), the channel, the
// payload, the sender and the counter. A message is taken if its tag matches and its counter is above the last
// one taken from its sender.
class RunSignature {
 public:
  static constexpr size_t kTrailer = 48;

  explicit RunSignature(const std::string& key_file) {
    if (sodium_init() < 0) throw std::runtime_error("libsodium cannot start");
    std::ifstream file(key_file);
    std::string hex;
    if (!(file >> hex) || sodium_hex2bin(key_, sizeof key_, hex.data(), hex.size(), nullptr, nullptr, nullptr) != 0 ||
        hex.size() != 2 * sizeof key_) {
      throw std::invalid_argument("--key-file '" + key_file + "': give a file of 64 hex digits (handarm-run key FILE)");
    }
    randombytes_buf(&sender_, sizeof sender_);
  }

  // `message` holds the payload; the trailer is appended.
  void sign(const std::string& channel, std::vector<uint8_t>& message) {
    const size_t payload = message.size();
    message.resize(payload + kTrailer);
    putNumber(sender_, &message[payload]);
    putNumber(++counter_, &message[payload + 8]);
    tag(channel, message.data(), payload + 16, &message[payload + 16]);
  }

  // The payload's size if the message is the run's and new, else -1.
  int verify(const std::string& channel, const uint8_t* data, size_t size) {
    if (size < kTrailer) return -1;
    const size_t payload = size - kTrailer;
    uint8_t expected[32];
    tag(channel, data, payload + 16, expected);
    if (crypto_verify_32(expected, data + payload + 16) != 0) return -1;
    uint64_t sender = 0, counter = 0;
    for (int i = 0; i < 8; ++i) {
      sender = (sender << 8) | data[payload + i];
      counter = (counter << 8) | data[payload + 8 + i];
    }
    uint64_t& last = last_counter_[sender];
    if (counter <= last) return -1;
    last = counter;
    return static_cast<int>(payload);
  }

 private:
  static void putNumber(uint64_t value, uint8_t* out) {
    for (int i = 7; i >= 0; --i, value >>= 8) out[i] = static_cast<uint8_t>(value & 0xff);
  }
  // Over the channel, the payload and the sender and counter that follow it.
  void tag(const std::string& channel, const uint8_t* signed_bytes, size_t size, uint8_t* out) const {
    crypto_generichash_state state;
    crypto_generichash_init(&state, key_, sizeof key_, 32);
    const auto length = static_cast<uint8_t>(channel.size());
    crypto_generichash_update(&state, &length, 1);
    crypto_generichash_update(&state, reinterpret_cast<const uint8_t*>(channel.data()), channel.size());
    crypto_generichash_update(&state, signed_bytes, size);
    crypto_generichash_final(&state, out, 32);
  }

  uint8_t key_[32];
  uint64_t sender_ = 0, counter_ = 0;
  std::map<uint64_t, uint64_t> last_counter_;  // per sender
};

int64_t wallMicroseconds() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// The robot: joint positions following the commanded ones with a first-order lag, inside its limits.
class Robot {
 public:
  explicit Robot(const Options& options)
      : options_(options),
        q_(options.initial_q),
        qdot_(q_.size(), 0.0),
        gain_(1.0 - std::exp(-options.period / options.time_constant)) {}

  void step(const std::vector<double>& commanded) {
    for (size_t j = 0; j < q_.size(); ++j) {
      const double target = std::clamp(commanded[j], options_.lower[j], options_.upper[j]);
      const double reach = options_.max_velocity[j] * options_.period;
      const double motion = std::clamp(gain_ * (target - q_[j]), -reach, reach);
      const double next = std::clamp(q_[j] + motion, options_.lower[j], options_.upper[j]);
      qdot_[j] = (next - q_[j]) / options_.period;
      q_[j] = next;
    }
  }
  const std::vector<double>& q() const { return q_; }
  const std::vector<double>& qdot() const { return qdot_; }

 private:
  const Options& options_;
  std::vector<double> q_, qdot_;
  double gain_;  // the share of the remaining distance covered in one period
};

class PlantProcess {
 public:
  explicit PlantProcess(const Options& options)
      : options_(options),
        lcm_(options.lcm_url),
        heartbeat_port_(deliveryUrl(options.lcm_url, 1)),
        state_port_(deliveryUrl(options.lcm_url, 2)),
        force_port_(deliveryUrl(options.lcm_url, 3)),
        robot_(options),
        signature_(options.key_file.empty() ? nullptr : new RunSignature(options.key_file)),
        last_tick_(std::llround(options.duration / options.period)),
        heartbeat_period_(
            std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options.heartbeat_timeout / 4))) {
    for (lcm::LCM* port : {&lcm_, &heartbeat_port_, &state_port_, &force_port_}) {
      if (!port->good()) throw std::invalid_argument("cannot open LCM on '" + options.lcm_url + "'");
    }
    lcm_.subscribe(options.prefix + "HEARTBEAT", &PlantProcess::onMessage, this);
    lcm_.subscribe(options.prefix + "RUN_CONTROL", &PlantProcess::onMessage, this);
    lcm_.subscribe(options.prefix + "COMMAND", &PlantProcess::onMessage, this);
  }

  int run() {
    // The first heartbeat at once; tick 0 waits for the IK and the supervisor.
    while (!started_ && !(peers_.count("ik") && peers_.count("supervisor"))) {
      if (!handleAndBeat(Clock::now() + heartbeat_period_)) return stopped();
    }
    for (tick_ = 0;; ++tick_) {
      publishTick();
      // The last state is answered too (its command is not applied): the IK's status of it ends the run.
      if (!awaitCommand()) return stop_requested ? stopped() : unanswered();
      if (tick_ == last_tick_) break;
      robot_.step(command_.position);
    }
    std::cerr << "example_plant: completed tick " << tick_ << "; " << rejected_ << " commands rejected, " << resent_
              << " states re-sent, " << unauthentic_ << " messages without the run's MAC\n";
    publishHeartbeat("exited", 0);
    return 0;
  }

 private:
  // What comes is checked for the run's MAC, then decoded by its channel; a message that does not decode whole is
  // dropped.
  void onMessage(const lcm::ReceiveBuffer* buffer, const std::string& channel) {
    const auto* data = static_cast<const uint8_t*>(buffer->data);
    const int size =
        signature_ ? signature_->verify(channel, data, buffer->data_size) : static_cast<int>(buffer->data_size);
    if (size < 0) {
      ++unauthentic_;
      return;
    }
    const std::string suffix = channel.substr(options_.prefix.size());
    if (suffix == "HEARTBEAT") {
      handarm::process_status_t status;
      if (status.decode(data, 0, size) == size) onHeartbeat(status);
    } else if (suffix == "RUN_CONTROL") {
      handarm::run_control_t control;
      if (control.decode(data, 0, size) == size) onRunControl(control);
    } else {
      handarm::joint_command_t command;
      if (command.decode(data, 0, size) == size) onCommand(command);
    }
  }
  void onHeartbeat(const handarm::process_status_t& status) {
    if (status.run_id == options_.run_id) peers_.insert(status.name);
  }
  void onRunControl(const handarm::run_control_t& control) {
    started_ = started_ || (control.run_id == options_.run_id && control.command == handarm::run_control_t::START);
  }
  // Only this run's answer to the current tick, of the robot's size and finite, moves the robot.
  void onCommand(const handarm::joint_command_t& command) {
    if (command.run_id != options_.run_id || command.tick != tick_ || have_command_) return;
    const size_t joints = robot_.q().size();
    const bool sound = command.num_joints == static_cast<int32_t>(joints) && command.position.size() == joints &&
                       std::all_of(command.position.begin(), command.position.end(),
                                   [](double value) { return std::isfinite(value); });
    if (!sound) {
      ++rejected_;
      return;
    }
    command_ = command;
    have_command_ = true;
  }

  void publishHeartbeat(const std::string& state, int exit_code) {
    handarm::process_status_t status;
    status.utime = wallMicroseconds();
    status.run_id = options_.run_id;
    status.tick = tick_;
    status.name = "plant";
    status.pid = static_cast<int32_t>(getpid());
    status.state = state;
    status.exit_code = exit_code;
    status.restarts = 0;
    status.cpu_usage = 0;
    status.rss_bytes = 0;
    publish(heartbeat_port_, "HEARTBEAT", status);
    last_heartbeat_ = Clock::now();
  }

  // On the run's port (where the logger hears it) first, so that the answer cannot come before it there; then
  // on the delivery port, where the IK waits for it.
  template <class Message>
  void publish(lcm::LCM& delivery_port, const std::string& suffix, const Message& message) {
    const std::string channel = options_.prefix + suffix;
    std::vector<uint8_t> bytes(static_cast<size_t>(message.getEncodedSize()));
    message.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
    if (signature_) signature_->sign(channel, bytes);
    for (lcm::LCM* port : {&lcm_, &delivery_port}) {
      port->publish(channel, bytes.data(), static_cast<unsigned>(bytes.size()));
    }
  }

  // Handles LCM until `until` (at most to the next heartbeat, which it then sends); false once stopped.
  bool handleAndBeat(Clock::time_point until) {
    const Clock::time_point beat = last_heartbeat_ + heartbeat_period_;
    if (Clock::now() >= beat) publishHeartbeat("running", 0);
    const auto left = std::chrono::ceil<std::chrono::milliseconds>(std::min(until, beat) - Clock::now());
    if (left.count() > 0) lcm_.handleTimeout(static_cast<int>(left.count()));
    return !stop_requested;
  }

  void publishTick() {
    const int64_t utime = std::llround(static_cast<double>(tick_) * options_.period * 1e6);
    handarm::force_t force;  // before the state: the IK answers the state with this tick's force
    force.utime = utime;
    force.run_id = options_.run_id;
    force.tick = tick_;
    force.num_sensors = static_cast<int32_t>(options_.sensors.size());
    for (const std::string& name : options_.sensors) {
      handarm::force_sensor_t sensor{};
      sensor.name = name;
      sensor.contact = false;
      force.sensors.push_back(sensor);
    }
    publish(force_port_, "FORCE", force);
    handarm::joint_state_t state;
    state.utime = utime;
    state.run_id = options_.run_id;
    state.tick = tick_;
    state.num_joints = static_cast<int32_t>(robot_.q().size());
    state.position = robot_.q();
    state.velocity = robot_.qdot();
    state.effort.assign(robot_.q().size(), 0.0);
    publish(state_port_, "STATE", state);
  }

  // Tick k's command; the state goes out again after each reply timeout, for as long as the heartbeat
  // timeout (then the launcher has noticed what stalled).
  bool awaitCommand() {
    have_command_ = false;
    const auto timeout =
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.reply_timeout));
    const int attempts = 1 + static_cast<int>(std::ceil(options_.heartbeat_timeout / options_.reply_timeout));
    for (int attempt = 0; attempt < attempts; ++attempt) {
      if (attempt > 0) {
        ++resent_;
        publishTick();
      }
      const Clock::time_point deadline = Clock::now() + timeout;
      while (!have_command_ && Clock::now() < deadline) {
        if (!handleAndBeat(deadline)) return false;
      }
      if (have_command_) return true;
    }
    return false;
  }

  int stopped() {
    std::cerr << "example_plant: stopped at tick " << tick_ << '\n';
    publishHeartbeat("exited", 130);
    return 130;
  }
  int unanswered() {
    std::cerr << "example_plant: no " << options_.prefix << "COMMAND for tick " << tick_ << '\n';
    publishHeartbeat("exited", 1);
    return 1;
  }

  const Options& options_;
  lcm::LCM lcm_;                                       // the run's port: every message in, and out again
  lcm::LCM heartbeat_port_, state_port_, force_port_;  // send only: LCM opens no receiving socket for them
  Robot robot_;
  std::unique_ptr<RunSignature> signature_;  // none: the run signs nothing
  int64_t last_tick_;
  Clock::duration heartbeat_period_;
  Clock::time_point last_heartbeat_{};
  int64_t tick_ = -1;
  std::set<std::string> peers_;
  bool started_ = false;
  bool have_command_ = false;
  handarm::joint_command_t command_;
  int64_t rejected_ = 0, resent_ = 0, unauthentic_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  Options options;
  try {
    options = parse(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "example_plant: " << e.what() << '\n';
    return 2;
  }
  signal(SIGINT, requestStop);
  signal(SIGTERM, requestStop);
  try {
    PlantProcess process(options);
    return process.run();
  } catch (const std::exception& e) {
    std::cerr << "example_plant: " << e.what() << '\n';
    return 2;
  }
}
