// Strict reading of a YAML tree: every value checked for type and range, every map for unknown keys,
// and every error named "FILE:LINE:COL: key.path: what" (line and column 1-based), or for a value
// given on the command line "--set key.path=value: key.path: what".
#pragma once

#include <cstdint>
#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>
#include <Eigen/Core>

#include "handarm/config/robot_config.hpp"

namespace handarm::config {

// A command line's `--set key.path=value`: the value (YAML: 0.5, abc, [1, 2], {a: 1}) put at key.path of
// the file's tree before it is read, so that it is checked exactly as if the file held it. Map keys are
// separated by '.', a list's items are [i] (plant.sensors[0].link).
struct Override {
  std::string origin;  // what gave it, for the errors: "--set key.path=value"
  std::string path;
  std::string value;
};

// Splits "key.path=value" (`origin`: what gave it, "" for "--set SETTING"); throws ConfigError naming
// the origin when it is not of that form.
Override parseOverride(const std::string& setting, const std::string& origin = "");

class YamlNode {
 public:
  // A config larger than this is refused before parsing (no config of ours comes near it).
  static constexpr std::uintmax_t kMaxFileSize = 1 << 20;

  YamlNode(std::string file, YAML::Node node, std::string path);
  // Parses a whole file and puts the overrides into it (in order; a path given twice is refused);
  // syntax errors become ConfigErrors with their line and column.
  static YamlNode loadFile(const std::string& file, const std::vector<Override>& overrides = {});

  // The tree as YAML text (the file with its overrides: what was checked).
  std::string text() const;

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
  // The key paths the overrides put (or made, for a map they created on the way) and their origins.
  using Origins = std::vector<std::pair<std::string, std::string>>;

  YamlNode(std::string file, YAML::Node node, std::string path, std::shared_ptr<const Origins> origins);
  YamlNode child(YAML::Node node, std::string path) const;

  std::string file_;
  YAML::Node node_;
  std::string path_;
  std::shared_ptr<const Origins> origins_;
};

}  // namespace handarm::config
