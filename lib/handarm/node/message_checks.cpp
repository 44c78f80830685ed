#include "handarm/node/message_checks.hpp"

namespace handarm::node {

std::string describe(const RejectionCounts& counts) {
  std::string text = std::to_string(counts.total()) + " rejected";
  std::string parts;
  const auto add = [&parts](int64_t count, const char* what) {
    if (count == 0) return;
    parts += (parts.empty() ? "" : ", ") + std::to_string(count) + " " + what;
  };
  add(counts.other_run, "other run");
  add(counts.wrong_size, "wrong size");
  add(counts.not_finite, "not finite");
  add(counts.past_tick, "past tick");
  add(counts.future_tick, "future tick");
  return parts.empty() ? text : text + " (" + parts + ")";
}

}  // namespace handarm::node
