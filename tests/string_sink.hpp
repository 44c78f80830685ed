// A LineSink into a string the test owns: what a table would have written to its file.
#pragma once

#include <string>
#include <string_view>

#include "handarm/io/csv.hpp"

namespace handarm::test {

struct StringSink : io::LineSink {
  explicit StringSink(std::string& text) : text_(text) {}
  void writeLine(std::string_view line) override { text_ += line; }
  std::string& text_;
};

}  // namespace handarm::test
