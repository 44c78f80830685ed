// LCM decoding of every run message type, the way every process decodes what it receives
// (decodeRunMessage, and Bus::subscribe through the same decodeExactly): any bytes either decode as
// one type or are refused, never a crash, a leak or an allocation beyond what the bytes can hold. A
// decoded message has its arrays as long as its size fields say, and the logger writes its CSV row.
#include <climits>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <type_traits>

#include "handarm/node/logger.hpp"
#include "handarm/transport/messages.hpp"

namespace {

struct NullSink : handarm::io::LineSink {
  void writeLine(std::string_view) override {}
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > INT_MAX) return 0;
  handarm::node::Logger logger([](const std::string&) { return std::make_unique<NullSink>(); });
  handarm::transport::decodeRunMessage(data, static_cast<int>(size), [&](const auto& message) {
    if (!handarm::transport::sizeMismatch(message).empty()) std::abort();
    // The run description has no table (the recorder keeps it aside).
    if constexpr (!std::is_same_v<std::decay_t<decltype(message)>, handarm::run_description_t>) {
      logger.record("FUZZ", message);
    }
  });
  return 0;
}
