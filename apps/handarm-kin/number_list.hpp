// Strict parsing of comma-separated numbers from the command line and from CSV rows.
#pragma once

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace handarm::apps {

// Parses "a,b,c" (spaces allowed around values). `what` names the input in errors; `expected` is the
// required count, or -1 for any.
inline Eigen::VectorXd parseNumbers(const std::string& text, const std::string& what, int expected) {
  std::vector<double> values;
  size_t start = 0;
  while (true) {
    const size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const size_t first = item.find_first_not_of(" \t\r");
    const size_t last = item.find_last_not_of(" \t\r");
    const std::string trimmed = first == std::string::npos ? "" : item.substr(first, last - first + 1);
    char* end = nullptr;
    errno = 0;
    const double value = std::strtod(trimmed.c_str(), &end);
    const int position = static_cast<int>(values.size()) + 1;
    if (trimmed.empty() || *end != '\0' || errno == ERANGE) {
      throw std::invalid_argument(what + ": value " + std::to_string(position) + " '" + trimmed +
                                  "' is not a number");
    }
    if (!std::isfinite(value)) {
      throw std::invalid_argument(what + ": value " + std::to_string(position) + " is " + trimmed +
                                  ", not a finite number");
    }
    values.push_back(value);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (expected >= 0 && static_cast<int>(values.size()) != expected) {
    throw std::invalid_argument(what + ": expected " + std::to_string(expected) + " values, got " +
                                std::to_string(values.size()));
  }
  return Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
}

}  // namespace handarm::apps
