#include "handarm/node/logger.hpp"

namespace handarm::node {

void Logger::recordUndecodable(const std::string& channel, int size) {
  reject(channel + ": " + std::to_string(size) + " bytes that are no handarm message");
}

void Logger::reject(std::string reason) {
  ++rejected_count_;
  last_rejection_ = std::move(reason);
}

}  // namespace handarm::node
