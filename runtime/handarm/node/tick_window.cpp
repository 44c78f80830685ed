#include "handarm/node/tick_window.hpp"

#include <algorithm>

namespace handarm::node {

TickWindow::Verdict TickWindow::check(int64_t tick) {
  if (tick < reached_ - behind_) return Verdict::kBehind;
  if (tick <= reached_ + ahead_) return Verdict::kInside;
  if (!catch_up_) return Verdict::kAhead;
  // Ahead: a run this observer lost track of, or a stray. Only a run's ticks keep growing there.
  if (ahead_tick_ >= 0 && tick > ahead_tick_ && tick <= ahead_tick_ + ahead_) {
    ahead_tick_ = tick;
    ++ahead_steps_;
  } else if (ahead_tick_ < 0 || tick < ahead_tick_ - ahead_ || tick > ahead_tick_ + ahead_) {
    ahead_tick_ = tick;
    ahead_steps_ = 0;
  }
  if (ahead_steps_ < kCatchUpTicks) return Verdict::kAhead;
  reached_ = ahead_tick_;
  ++catch_ups_;
  ahead_tick_ = -1;
  ahead_steps_ = 0;
  return tick < reached_ - behind_ ? Verdict::kBehind : Verdict::kInside;
}

void TickWindow::take(int64_t tick) {
  reached_ = std::max(reached_, tick);
  ahead_tick_ = -1;
  ahead_steps_ = 0;
}

}  // namespace handarm::node
