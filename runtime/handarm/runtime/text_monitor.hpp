// handarm-run spy --text: a run's traffic on a terminal, for a machine without a display (where lcm-spy
// cannot open its window), as `ros2 topic hz` and `ros2 topic echo` do: each channel's rate, its count and
// last tick, and what the run is doing (its time, tick, tracking error, the IK's status, the behaviour and the
// α of the gains, the processes' states). It takes messages and answers text; the bus loop is spy.cpp's.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace handarm::runtime {

class TextMonitor {
 public:
  // `prefix`: the run's channel prefix; "" takes the channels of any run (a fixed --lcm-url, the run to come).
  // `verified`: whether the bus checks the messages' MAC (a --key-file), said in the header. `start_utime`: when
  // it began to listen (wall clock, µs), where the first rates start.
  TextMonitor(std::string prefix, bool verified, int64_t start_utime);

  // A message as it came: its channel and bytes. A run's message still carrying its MAC's trailer (a monitor
  // without the key) is read without it, unverified; bytes of no run type count for their channel alone.
  void take(const std::string& channel, const void* data, int size);

  // What the bus refused for its MAC so far (with a key), said in the header.
  void setRejections(std::string description) { rejections_ = std::move(description); }

  // The screen at wall time `now_utime`: a header, then a line per channel; each rate is over the time since
  // the previous screen or line.
  std::vector<std::string> screen(int64_t now_utime);
  // The same as one line, for a log (stdout not a terminal).
  std::string line(int64_t now_utime);

 private:
  struct Channel {
    std::string run_prefix, suffix;  // of a run's channel, once a message of its type came on it
    int64_t messages = 0;
    int64_t messages_at_last_rate = 0;
    int64_t last_tick = -1;
    double rate = 0.0;
  };
  void updateRates(int64_t now_utime);
  std::string runLine() const;
  // The current run's channels by their suffix (STATE), the others by their whole name.
  std::string shortName(const std::string& channel, const Channel& counts) const;

  std::string prefix_;
  bool verified_;
  std::string rejections_ = "none";
  std::map<std::string, Channel> channels_;
  // What the header shows: of one run, the first heard, then the one whose plant ticks (a run after it on the
  // same URL); messages of other runs count for their channels alone.
  struct RunView {
    std::string prefix;
    std::string run_id;
    std::string scenario;
    std::map<std::string, std::string> process_states;  // name: state (exit code when exited)
    int64_t tick = -1;
    int64_t last_tick = -1;  // the run's final tick, from its description
    double time_s = 0.0;
    double tracking_error_m = -1.0;  // < 0: no IK status yet
    std::string ik_status;
    std::string behaviour;
    double alpha[3] = {0.0, 0.0, 0.0};
    std::string control;  // the last START or STOP and its reason
  };
  RunView run_;
  int64_t last_rate_utime_;
};

}  // namespace handarm::runtime
