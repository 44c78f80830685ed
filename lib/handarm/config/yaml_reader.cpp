#include "handarm/config/yaml_reader.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string_view>
#include <utility>
#include <vector>

#include <yaml-cpp/depthguard.h>

#include "handarm/io/files.hpp"
#include "handarm/io/quoting.hpp"

namespace handarm::config {
namespace {

std::string location(const std::string& file, const YAML::Mark& mark) {
  if (mark.line < 0) return file;
  return file + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
}

std::string describe(double value) {
  std::ostringstream text;
  text << value;
  return text.str();
}

std::string childPath(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

// yaml-cpp's reason for refusing a text, in words where it has none of its own: of lists and maps nested deeper
// than it reads it says "bad file".
std::string yamlReason(const YAML::Exception& error) {
  const auto* deep = dynamic_cast<const YAML::DeepRecursion*>(&error);
  if (deep == nullptr) return error.msg;
  return "lists and maps nested too deeply (yaml-cpp stops at " + std::to_string(deep->depth()) + " levels)";
}

// The edit distance of `a` and `b` (insertions, deletions, substitutions and swaps of neighbours: the optimal
// string alignment distance), or `limit` + 1 where it is more than `limit`.
std::size_t editDistance(std::string_view a, std::string_view b, std::size_t limit) {
  if ((a.size() > b.size() ? a.size() - b.size() : b.size() - a.size()) > limit) return limit + 1;
  // Three rows of the table: the two before (for a swap) and this one.
  std::vector<std::size_t> before(b.size() + 1), previous(b.size() + 1), row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) previous[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t substitution = previous[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      row[j] = std::min({previous[j] + 1, row[j - 1] + 1, substitution});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) row[j] = std::min(row[j], before[j - 2] + 1);
    }
    std::swap(before, previous);
    std::swap(previous, row);
  }
  return std::min(previous[b.size()], limit + 1);
}

// The known key that `key` is most likely a misspelling of: the nearest within a third of its length (a slip of
// the fingers, not another word), or "" when none is that near.
std::string nearestKey(const std::string& key, std::initializer_list<const char*> known) {
  const std::size_t limit = std::max<std::size_t>(key.size(), 3) / 3;
  std::string nearest;
  std::size_t nearest_distance = limit + 1;
  for (const char* candidate : known) {
    const std::size_t distance = editDistance(key, candidate, limit);
    if (distance < nearest_distance) {
      nearest = candidate;
      nearest_distance = distance;
    }
  }
  return nearest;
}

// yaml-cpp keeps every entry of a map and finds the first of a repeated key, where most YAML readers
// take the last: a repeated key is refused wherever it is, so that no reader sees another config. A
// node reached again through an alias (same place in the file) is not walked again: nested aliases
// would make the walk exponential.
void refuseDuplicateKeys(const std::string& file, const YAML::Node& node, const std::string& path,
                         std::set<std::pair<int, int>>& walked) {
  if (!(node.IsMap() || node.IsSequence()) || !walked.emplace(node.Mark().line, node.Mark().column).second) return;
  if (node.IsSequence()) {
    for (size_t i = 0; i < node.size(); ++i) {
      refuseDuplicateKeys(file, node[i], path + "[" + std::to_string(i) + "]", walked);
    }
    return;
  }
  std::map<std::string, YAML::Mark> seen;
  for (const auto& entry : node) {
    const std::string key = entry.first.Scalar();
    if (entry.first.IsScalar()) {
      const auto [first, inserted] = seen.emplace(key, entry.first.Mark());
      if (!inserted) {
        throw ConfigError(location(file, entry.first.Mark()) + ": " + childPath(path, key) +
                          ": the key is given twice (first at line " + std::to_string(first->second.line + 1) + ")");
      }
    }
    refuseDuplicateKeys(file, entry.second, childPath(path, key), walked);
  }
}

// The parts of an override's key path: map keys and list indices ("[0]").
std::vector<std::string> pathParts(const Override& override_) {
  static const std::regex grammar(R"([^.\[\]\s]+(\.[^.\[\]\s]+|\[[0-9]{1,6}\])*)");
  static const std::regex part(R"([^.\[\]\s]+|\[[0-9]{1,6}\])");
  if (!std::regex_match(override_.path, grammar)) {
    throw ConfigError(override_.origin + ": " + io::quoted(override_.path) +
                      " is not a key path (keys separated by '.', list items as [i]: plant.sensors[0].link)");
  }
  std::vector<std::string> parts;
  for (auto it = std::sregex_iterator(override_.path.begin(), override_.path.end(), part); it != std::sregex_iterator();
       ++it) {
    parts.push_back(it->str());
  }
  return parts;
}

std::string joinPath(const std::string& path, const std::string& part) {
  return part[0] == '[' ? path + part : childPath(path, part);
}

// Puts the override's value at its path of `root`; returns the path of the topmost node it put there
// (a map it made on the way, or the value).
std::string applyOverride(const std::string& file, YAML::Node& root, const Override& override_) {
  const std::string& where = override_.origin;
  YAML::Node value;
  try {
    value = YAML::Load(override_.value);
    std::set<std::pair<int, int>> walked;
    refuseDuplicateKeys(where, value, override_.path, walked);
  } catch (const YAML::Exception& e) {
    throw ConfigError(where + ": " + override_.path + ": the value is not YAML: " + yamlReason(e));
  }
  const std::vector<std::string> parts = pathParts(override_);
  YAML::Node node = root;  // rebound below with reset(): assigning to a Node would overwrite what it refers to
  std::string path, origin;
  for (size_t i = 0; i < parts.size(); ++i) {
    const std::string& part = parts[i];
    const bool last = i + 1 == parts.size();
    const std::string at = path.empty() ? "(top level)" : path;
    path = joinPath(path, part);
    if (part[0] == '[') {
      const size_t index = std::stoul(part.substr(1));
      if (!node.IsSequence() || index >= node.size()) {
        throw ConfigError(where + ": " + path + ": " + file + " has no such item (" + at +
                          (node.IsSequence() ? " has " + std::to_string(node.size()) + " items" : " is not a list") +
                          ")");
      }
      if (last) node[index] = value;
      YAML::Node item = node[index];
      node.reset(item);
      continue;
    }
    if (!node.IsMap()) {
      throw ConfigError(where + ": " + path + ": " + at + " in " + file + " is not a map, it holds no keys");
    }
    if (!node[part]) {
      if (origin.empty()) origin = path;
      if (!last) node[part] = YAML::Node(YAML::NodeType::Map);
    }
    if (last) node[part] = value;
    YAML::Node next = node[part];
    node.reset(next);
  }
  return origin.empty() ? path : origin;
}

}  // namespace

Override parseOverride(const std::string& setting, const std::string& origin) {
  const std::string given = origin.empty() ? "--set " + setting : origin;
  const size_t equals = setting.find('=');
  if (equals == std::string::npos || equals == 0) {
    throw ConfigError(given + ": expected key.path=value (e.g. --set run.duration=2)");
  }
  return {given, setting.substr(0, equals), setting.substr(equals + 1)};
}

YamlNode::YamlNode(std::string file, YAML::Node node, std::string path)
    : YamlNode(std::move(file), std::move(node), std::move(path), nullptr) {}

YamlNode::YamlNode(std::string file, YAML::Node node, std::string path, std::shared_ptr<const Origins> origins)
    : file_(std::move(file)), node_(std::move(node)), path_(std::move(path)), origins_(std::move(origins)) {}

YamlNode YamlNode::child(YAML::Node node, std::string path) const {
  return YamlNode(file_, std::move(node), std::move(path), origins_);
}

std::string YamlNode::text() const {
  YAML::Emitter out;
  out << node_;
  return std::string(out.c_str()) + '\n';
}

YamlNode YamlNode::loadFile(const std::string& file, const std::vector<Override>& overrides) {
  const std::string text = [&] {
    try {
      return io::readRegularFile(file, "the file", kMaxFileSize);
    } catch (const io::FileReadError& e) {
      throw ConfigError(e.what());
    }
  }();
  for (size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c < 0x20 && c != '\n' && c != '\r' && c != '\t') {
      char byte[8];
      std::snprintf(byte, sizeof byte, "0x%02x", c);
      throw ConfigError(file + ": not a text file (byte " + byte + " at offset " + std::to_string(i) + ")");
    }
  }
  try {
    YAML::Node root = YAML::Load(text);
    if (!root.IsMap()) {
      const std::string where = root.Mark().line < 0 ? file + ":1:1" : location(file, root.Mark());  // an empty file
      throw ConfigError(where + ": (top level): expected a map of sections");
    }
    std::set<std::pair<int, int>> walked;
    refuseDuplicateKeys(file, root, "", walked);
    auto origins = std::make_shared<Origins>();
    for (size_t i = 0; i < overrides.size(); ++i) {
      for (size_t j = 0; j < i; ++j) {
        if (overrides[j].path == overrides[i].path) {
          throw ConfigError(overrides[i].origin + ": " + overrides[i].path + ": given twice (also " +
                            overrides[j].origin + ")");
        }
      }
      origins->emplace_back(applyOverride(file, root, overrides[i]), overrides[i].origin);
    }
    return YamlNode(file, root, "", std::move(origins));
  } catch (const YAML::Exception& e) {
    throw ConfigError(location(file, e.mark) + ": " + yamlReason(e));
  }
}

void YamlNode::fail(const std::string& what) const {
  const std::string path = path_.empty() ? "(top level)" : path_;
  // A node an override put there is named by the override, the deepest that holds it (a later
  // --set task.frame=x within an earlier --set task={...}).
  const std::pair<std::string, std::string>* from = nullptr;
  static const Origins none;
  for (const auto& origin : origins_ ? *origins_ : none) {
    const std::string& put = origin.first;
    const bool within = path_.compare(0, put.size(), put) == 0 &&
                        (path_.size() == put.size() || path_[put.size()] == '.' || path_[put.size()] == '[');
    if (within && (!from || put.size() >= from->first.size())) from = &origin;
  }
  if (from) throw ConfigError(from->second + ": " + path + ": " + what);
  throw ConfigError(location(file_, node_.Mark()) + ": " + path + ": " + what);
}

bool YamlNode::has(const std::string& key) const { return node_.IsMap() && node_[key]; }

YamlNode YamlNode::required(const std::string& key) const {
  if (!node_.IsMap()) fail("expected a map");
  const YAML::Node child = node_[key];
  if (!child) fail("missing key '" + key + "'");
  return this->child(child, path_.empty() ? key : path_ + "." + key);
}

std::optional<YamlNode> YamlNode::optional(const std::string& key) const {
  if (!has(key)) return std::nullopt;
  return required(key);
}

void YamlNode::allowOnly(std::initializer_list<const char*> known) const {
  if (!node_.IsMap()) fail("expected a map");
  for (const auto& entry : node_) {
    const std::string key = entry.first.Scalar();
    bool found = false;
    for (const char* k : known) found = found || key == k;
    if (!found) {
      std::string list;
      for (const char* k : known) list += (list.empty() ? "" : ", ") + std::string(k);
      const std::string nearest = nearestKey(key, known);
      child(entry.first, path_.empty() ? key : path_ + "." + key)
          .fail("unknown key" + (nearest.empty() ? "" : ", did you mean " + io::quoted(nearest) + "?") + " (expected " +
                list + ")");
    }
  }
}

std::vector<YamlNode> YamlNode::items() const {
  if (!node_.IsSequence()) fail("expected a list");
  std::vector<YamlNode> out;
  for (size_t i = 0; i < node_.size(); ++i) out.push_back(child(node_[i], path_ + "[" + std::to_string(i) + "]"));
  return out;
}

std::vector<std::pair<std::string, YamlNode>> YamlNode::entries() const {
  if (!node_.IsMap()) fail("expected a map");
  std::vector<std::pair<std::string, YamlNode>> out;
  for (const auto& entry : node_) {
    const std::string key = entry.first.Scalar();
    out.emplace_back(key, child(entry.second, path_.empty() ? key : path_ + "." + key));
  }
  return out;
}

double YamlNode::number(double min, double max) const {
  if (!node_.IsScalar()) fail("expected a number");
  const std::string& text = node_.Scalar();
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(text.c_str(), &end);
  const bool yaml_special = text == ".nan" || text == ".NaN" || text == ".NAN" ||
                            text.find(".inf") != std::string::npos || text.find(".Inf") != std::string::npos ||
                            text.find(".INF") != std::string::npos;
  if (yaml_special) fail(io::quoted(text) + " is not a finite number");
  if (text.empty() || *end != '\0' || errno == ERANGE) fail(io::quoted(text) + " is not a number");
  if (!std::isfinite(value)) fail(io::quoted(text) + " is not a finite number");
  if (value < min || value > max) {
    fail(describe(value) + " is out of range [" + describe(min) + ", " + describe(max) + "]");
  }
  return value;
}

double YamlNode::positive(double max) const {
  const double value = number(-1e300, max);
  if (!(value > 0)) fail(describe(value) + " must be positive");
  return value;
}

int YamlNode::integer(int min, int max) const {
  const double value = number(min, max);
  if (value != std::floor(value)) fail(describe(value) + " is not a whole number");
  return static_cast<int>(value);
}

bool YamlNode::boolean() const {
  if (node_.IsScalar()) {
    const std::string& text = node_.Scalar();
    if (text == "true") return true;
    if (text == "false") return false;
  }
  fail("expected true or false");
}

std::string YamlNode::string() const {
  if (!node_.IsScalar() || node_.Scalar().empty()) fail("expected a non-empty string");
  return node_.Scalar();
}

std::string YamlNode::choice(std::initializer_list<const char*> options) const {
  const std::string value = string();
  std::string list;
  for (const char* option : options) {
    if (value == option) return value;
    list += (list.empty() ? "" : ", ") + std::string(option);
  }
  fail(io::quoted(value) + " is not one of " + list);
}

Eigen::VectorXd YamlNode::vector(int size, double min, double max) const {
  const std::vector<YamlNode> values = items();
  if (size >= 0 && static_cast<int>(values.size()) != size) {
    fail("expected " + std::to_string(size) + " numbers, got " + std::to_string(values.size()));
  }
  Eigen::VectorXd out(static_cast<Eigen::Index>(values.size()));
  for (size_t i = 0; i < values.size(); ++i) out[static_cast<Eigen::Index>(i)] = values[i].number(min, max);
  return out;
}

Eigen::Vector3d YamlNode::vector3(double min, double max) const { return vector(3, min, max); }

double YamlNode::number(const std::string& key, double fallback, double min, double max) const {
  const auto child = optional(key);
  return child ? child->number(min, max) : fallback;
}

double YamlNode::positive(const std::string& key, double fallback, double max) const {
  const auto child = optional(key);
  return child ? child->positive(max) : fallback;
}

bool YamlNode::boolean(const std::string& key, bool fallback) const {
  const auto child = optional(key);
  return child ? child->boolean() : fallback;
}

std::string YamlNode::string(const std::string& key, const std::string& fallback) const {
  const auto child = optional(key);
  return child ? child->string() : fallback;
}

int YamlNode::integer(const std::string& key, int fallback, int min, int max) const {
  const auto child = optional(key);
  return child ? child->integer(min, max) : fallback;
}

Eigen::Vector3d YamlNode::vector3(const std::string& key, const Eigen::Vector3d& fallback, double min,
                                  double max) const {
  const auto child = optional(key);
  return child ? child->vector3(min, max) : fallback;
}

}  // namespace handarm::config
