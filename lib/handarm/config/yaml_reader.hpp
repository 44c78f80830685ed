// Strict reading of a YAML tree: every value checked for type and range, every map for unknown keys,
// and every error named "FILE:LINE:COL: key.path: what" (line and column 1-based).
#pragma once

#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>
#include <Eigen/Core>

#include "handarm/config/robot_config.hpp"

namespace handarm::config {

class YamlNode {
 public:
  // A config larger than this is refused before parsing (no config of ours comes near it).
  static constexpr std::uintmax_t kMaxFileSize = 1 << 20;

  YamlNode(std::string file, YAML::Node node, std::string path);
  // Parses a whole file; syntax errors become ConfigErrors with their line and column.
  static YamlNode loadFile(const std::string& file);

  [[noreturn]] void fail(const std::string& what) const;
  const std::string& path() const { return path_; }
  const std::string& file() const { return file_; }

  bool isMap() const { return node_.IsMap(); }
  bool isSequence() const { return node_.IsSequence(); }
  bool isEmptyString() const { return node_.IsScalar() && node_.Scalar().empty(); }
  bool has(const std::string& key) const;
  YamlNode required(const std::string& key) const;
  std::optional<YamlNode> optional(const std::string& key) const;
  // Fails on the first key of this map that is not in `known`.
  void allowOnly(std::initializer_list<const char*> known) const;
  std::vector<YamlNode> items() const;                            // of a sequence
  std::vector<std::pair<std::string, YamlNode>> entries() const;  // of a map, in file order

  double number(double min = -1e300, double max = 1e300) const;  // finite, within [min, max]
  double positive(double max = 1e300) const;                     // finite, > 0, <= max
  int integer(int min, int max) const;
  bool boolean() const;
  std::string string() const;
  std::string choice(std::initializer_list<const char*> options) const;
  Eigen::VectorXd vector(int size = -1, double min = -1e300, double max = 1e300) const;
  Eigen::Vector3d vector3(double min = -1e300, double max = 1e300) const;

  // Shorthands for optional keys with defaults.
  double number(const std::string& key, double fallback, double min = -1e300, double max = 1e300) const;
  double positive(const std::string& key, double fallback, double max = 1e300) const;
  bool boolean(const std::string& key, bool fallback) const;
  std::string string(const std::string& key, const std::string& fallback) const;
  int integer(const std::string& key, int fallback, int min, int max) const;
  Eigen::Vector3d vector3(const std::string& key, const Eigen::Vector3d& fallback, double min = -1e300,
                          double max = 1e300) const;

 private:
  std::string file_;
  YAML::Node node_;
  std::string path_;
};

}  // namespace handarm::config
