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

// A URDF of a serial chain of `links` links (revolute joints j1.., links l0.. with a small mass), written
// to `path`: a robot as large as the test needs.
inline void writeChainUrdf(const std::string& path, int links) {
  std::ofstream out(path);
  out << "<robot name='chain'>\n";
  for (int i = 0; i < links; ++i) {
    out << "<link name='l" << i << "'><inertial><mass value='0.1'/><inertia ixx='0.001' iyy='0.001' izz='0.001' "
        << "ixy='0' ixz='0' iyz='0'/></inertial></link>\n";
    if (i > 0) {
      out << "<joint name='j" << i << "' type='revolute'><parent link='l" << i - 1 << "'/><child link='l" << i
          << "'/><origin xyz='0 0 0.01'/><axis xyz='0 1 0'/><limit lower='-1' upper='1' effort='1' velocity='1'/>"
          << "</joint>\n";
    }
  }
  out << "</robot>\n";
}

}  // namespace handarm::test
