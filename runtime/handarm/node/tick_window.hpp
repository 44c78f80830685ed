// The ticks an observer of a run (the logger, the launcher's summary) takes now: from `behind` ticks before
// the newest tick the run has reached to `ahead` ticks after it. A message outside is a stray's (a forged
// far-ahead or stale tick) and must neither take a row before the real message nor move the window.
//
// The window follows the run, not the observer: an observer that paused and lost messages (SIGSTOP, a
// disk stall) finds the run's messages far ahead. When nothing in the window is taken any more while
// messages come for kCatchUpTicks ever newer ticks ahead of it, the run is there: the window moves on.
// A forged message now and then between the run's own cannot do that.
#pragma once

#include <cstdint>

namespace handarm::node {

class TickWindow {
 public:
  static constexpr int kCatchUpTicks = 4;
  // An observer's window: the set-points run two ticks ahead of the state, and in real time the IK may
  // skip a few; in lockstep every tick's messages come within 3 ticks, in real time a late command may
  // come long after its state.
  static constexpr int64_t kAheadTicks = 16;
  static constexpr int64_t kBehindTicks = 256;

  // `catch_up`: whether the window may move on to ticks far ahead; only where the run's last tick bounds
  // them (a forged run of ever newer ticks could otherwise take it anywhere).
  explicit TickWindow(bool catch_up = true, int64_t behind = kBehindTicks, int64_t ahead = kAheadTicks)
      : catch_up_(catch_up), behind_(behind), ahead_(ahead) {}

  enum class Verdict { kInside, kBehind, kAhead };
  // Where `tick` lies; a tick ahead may move the window on to the run (then it lies inside).
  Verdict check(int64_t tick);
  // A message of `tick` (inside) was taken.
  void take(int64_t tick);

  int64_t reached() const { return reached_; }     // the newest tick taken, -1 before the first
  int64_t catchUps() const { return catch_ups_; }  // how often the window moved on to the run

 private:
  bool catch_up_;
  int64_t behind_, ahead_;
  int64_t reached_ = -1;
  int64_t ahead_tick_ = -1;  // the newest tick of the messages ahead since the last take
  int ahead_steps_ = 0;      // how often that tick grew
  int64_t catch_ups_ = 0;
};

}  // namespace handarm::node
