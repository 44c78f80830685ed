// Files for the tests: a fresh temporary folder, a whole file as text.
#pragma once

#include <stdlib.h>

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace handarm::test {

// A new folder /tmp/handarm-<what>-XXXXXX.
inline std::string temporaryDirectory(const std::string& what) {
  std::string pattern = "/tmp/handarm-" + what + "-XXXXXX";
  if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp " + pattern + " failed");
  return pattern;
}

// The file's text; "" if it cannot be read.
inline std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace handarm::test
