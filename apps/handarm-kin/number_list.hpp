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

// The comma-separated items of `text`, without the spaces around them.
inline std::vector<std::string> splitItems(const std::string& text) {
  std::vector<std::string> items;
  size_t start = 0;
  while (true) {
    const size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const size_t first = item.find_first_not_of(" \t\r");
    const size_t last = item.find_last_not_of(" \t\r");
    items.push_back(first == std::string::npos ? "" : item.substr(first, last - first + 1));
    if (comma == std::string::npos) return items;
    start = comma + 1;
  }
}

// Whether the whole item is a number (strtod alone stops at a NUL byte inside it as at its end).
inline bool readNumber(const std::string& item, double& value) {
  char* end = nullptr;
  errno = 0;
  value = std::strtod(item.c_str(), &end);
  return !item.empty() && end == item.c_str() + item.size() && errno != ERANGE;
}

// A header row of column names ("x,y,z"): not one of its items is a number.
inline bool isHeaderRow(const std::string& text) {
  double value = 0.0;
  for (const std::string& item : splitItems(text)) {
    if (readNumber(item, value)) return false;
  }
  return true;
}

// Parses "a,b,c" (spaces allowed around values). `what` names the input in errors; `expected` is the
// required count, or -1 for any.
inline Eigen::VectorXd parseNumbers(const std::string& text, const std::string& what, int expected) {
  std::vector<double> values;
  for (const std::string& item : splitItems(text)) {
    double value = 0.0;
    const std::string position = std::to_string(values.size() + 1);
    if (!readNumber(item, value)) {
      std::string shown = item;  // a control byte would garble the terminal
      for (char& c : shown) c = static_cast<unsigned char>(c) < 0x20 ? '?' : c;
      throw std::invalid_argument(what + ": value " + position + " '" + shown + "' is not a number");
    }
    if (!std::isfinite(value)) {
      throw std::invalid_argument(what + ": value " + position + " is " + item + ", not a finite number");
    }
    values.push_back(value);
  }
  if (expected >= 0 && static_cast<int>(values.size()) != expected) {
    throw std::invalid_argument(what + ": expected " + std::to_string(expected) + " values, got " +
                                std::to_string(values.size()));
  }
  return Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
}

}  // namespace handarm::apps
