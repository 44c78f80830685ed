#include "describe.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "handarm/config/robot_config.hpp"
#include "handarm/model/structure.hpp"

namespace handarm::apps {
namespace {

using model::Frame;
using model::JointType;
using model::Model;
using model::Structure;
using model::SuggestedGroup;
using Json = nlohmann::ordered_json;

std::string number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", value);
  return text;
}

std::string frameName(const Model& model, int index) { return index < 0 ? "-" : model.frame(index).name; }

std::string jointNames(const Model& model, const std::vector<int>& q_indices) {
  std::string names;
  for (const int q : q_indices) names += (names.empty() ? "" : ", ") + model.jointName(q);
  return names.empty() ? "none" : names;
}

// Plain where YAML reads the text back as that string, else single-quoted.
std::string yamlScalar(const std::string& text) {
  bool plain = !text.empty() && (std::isalpha(static_cast<unsigned char>(text[0])) != 0 || text[0] == '_');
  for (const char c : text) {
    plain = plain && (std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '.' || c == '/' || c == '-');
  }
  for (const char* word : {"null", "Null", "NULL", "true", "True", "TRUE", "false", "False", "FALSE", "yes", "no", "on",
                           "off", "y", "n"}) {
    plain = plain && text != word;
  }
  if (plain) return text;
  std::string quoted = "'";
  for (const char c : text) quoted += c == '\'' ? std::string("''") : std::string(1, c);
  return quoted + "'";
}

std::string groupsYaml(const Structure& structure) {
  std::string yaml = "groups:\n";
  for (const SuggestedGroup& group : structure.groups) {
    yaml += "  " + yamlScalar(group.spec.name) + ": {from: " + yamlScalar(group.spec.chain_from) +
            ", to: " + yamlScalar(group.spec.chain_to) + "}\n";
  }
  return yaml;
}

// Rows of columns, two spaces apart and indented by two, each column as wide as its widest cell that is
// not the last of its row (a mimic joint's text runs on past the limits' columns).
std::string table(const std::vector<std::vector<std::string>>& rows) {
  std::vector<size_t> widths;
  for (const auto& row : rows) {
    widths.resize(std::max(widths.size(), row.size()));
    for (size_t c = 0; c + 1 < row.size(); ++c) widths[c] = std::max(widths[c], row[c].size());
  }
  std::string out;
  for (const auto& row : rows) {
    std::string line = " ";
    for (size_t c = 0; c < row.size(); ++c) {
      line += " " + row[c];
      if (c + 1 < row.size()) line += std::string(widths[c] - row[c].size() + 1, ' ');
    }
    out += line + "\n";
  }
  return out;
}

bool prismatic(const Frame& frame) { return frame.joint_type == JointType::kPrismatic; }

std::string positionLimits(const Frame& frame, const model::JointLimits& limits) {
  if (std::isinf(limits.lower) && std::isinf(limits.upper)) {
    return frame.joint_type == JointType::kContinuous ? "unbounded (continuous)" : "unbounded";
  }
  return number(limits.lower) + " .. " + number(limits.upper) + (prismatic(frame) ? " m" : " rad");
}

std::string rateLimit(double value, const char* unit) {
  return std::isinf(value) ? "unlimited" : number(value) + " " + unit;
}

std::string mimicText(const Frame& frame) {
  return "mimics " + frame.mimic_of + " x " + number(frame.multiplier) + " + " + number(frame.offset);
}

// The moving joints: their frames, in q order, then the mimic joints.
std::vector<int> jointFrames(const Model& model) {
  std::vector<int> frames;
  for (int q = 0; q < model.nq(); ++q) frames.push_back(model.jointFrame(q));
  frames.insert(frames.end(), model.mimicFrames().begin(), model.mimicFrames().end());
  return frames;
}

std::string describeText(const Model& model, const Structure& structure, const std::string& robot_path) {
  std::ostringstream out;
  out << "model " << model.name() << '\n';
  out << table({{"source", model.source() + (robot_path == model.source() ? "" : " (from " + robot_path + ")")},
                {"frames", std::to_string(model.nframes())},
                {"moving joints", std::to_string(model.nq()) + " (nq)"},
                {"mimic joints", std::to_string(model.mimicFrames().size())}});

  out << "\njoints (" << model.nq() << " in q order, then " << model.mimicFrames().size() << " mimic):\n";
  std::vector<std::vector<std::string>> rows = {
      {"q", "name", "type", "parent -> child", "position", "velocity", "effort"}};
  for (const int f : jointFrames(model)) {
    const Frame& frame = model.frame(f);
    std::vector<std::string> row = {frame.mimic_of.empty() ? std::to_string(frame.q_index) : "-", frame.joint_name,
                                    model::jointTypeName(frame.joint_type),
                                    frameName(model, frame.parent) + " -> " + frame.name};
    if (frame.mimic_of.empty()) {
      const model::JointLimits& limits = model.limits(frame.q_index);
      row.push_back(positionLimits(frame, limits));
      row.push_back(rateLimit(limits.velocity, prismatic(frame) ? "m/s" : "rad/s"));
      row.push_back(rateLimit(limits.effort, prismatic(frame) ? "N" : "N m"));
    } else {
      row.push_back(mimicText(frame));
    }
    rows.push_back(std::move(row));
  }
  out << table(rows);

  out << "\nchains (root to each leaf, with the moving joints on the way):\n";
  rows.clear();
  std::string still;
  for (const model::LeafChain& chain : structure.chains) {
    if (chain.joint_frames.empty()) {
      still += (still.empty() ? "" : ", ") + model.frame(chain.leaf).name;
      continue;
    }
    std::string names;
    for (const int f : chain.joint_frames) names += (names.empty() ? "" : ", ") + model.frame(f).joint_name;
    const size_t n = chain.joint_frames.size();
    rows.push_back({model.frame(0).name + " -> " + model.frame(chain.leaf).name,
                    std::to_string(n) + (n == 1 ? " joint: " : " joints: ") + names});
  }
  out << table(rows);
  if (!still.empty()) out << "  leaves with no moving joint on their chain: " << still << '\n';

  out << "\nsuggested groups (";
  if (structure.hands.empty()) {
    out << "no hand";
  } else {
    std::string hands;
    for (const int hand : structure.hands) hands += (hands.empty() ? "" : ", ") + model.frame(hand).name;
    out << (structure.hands.size() == 1 ? "hand " : "hands ") << hands;
  }
  if (structure.groups.empty()) {
    out << "): none, the model has no joint of its own\n";
  } else {
    out << "), to paste into a robot description:\n" << groupsYaml(structure);
    out << "joints in no suggested group: " << jointNames(model, structure.ungrouped) << '\n';
  }
  if (!model.groups().empty()) {
    out << "\ngroups of the robot description:\n";
    rows.clear();
    for (const auto& [name, indices] : model.groups()) rows.push_back({name, jointNames(model, indices)});
    out << table(rows);
  }

  out << "\nframes (" << model.nframes() << "):\n";
  rows = {{"name", "parent", "joint"}};
  for (int f = 0; f < model.nframes(); ++f) {
    const Frame& frame = model.frame(f);
    rows.push_back({frame.name, frameName(model, frame.parent),
                    f == 0 ? "-" : frame.joint_name + " (" + model::jointTypeName(frame.joint_type) + ")"});
  }
  out << table(rows);
  return out.str();
}

Json namesJson(const Model& model, const std::vector<int>& q_indices) {
  Json names = Json::array();
  for (const int q : q_indices) names.push_back(model.jointName(q));
  return names;
}

// Non-finite numbers (no limit) are written as null.
std::string describeJson(const Model& model, const Structure& structure, const std::string& robot_path) {
  Json json;
  json["model"] = model.name();
  json["source"] = model.source();
  json["robot"] = robot_path;
  json["nframes"] = model.nframes();
  json["nq"] = model.nq();
  json["nmimic"] = model.mimicFrames().size();
  Json& joints = json["joints"] = Json::array();
  for (const int f : jointFrames(model)) {
    const Frame& frame = model.frame(f);
    Json joint = {{"name", frame.joint_name},
                  {"type", model::jointTypeName(frame.joint_type)},
                  {"parent", model.frame(frame.parent).name},
                  {"child", frame.name}};
    if (frame.mimic_of.empty()) {
      const model::JointLimits& limits = model.limits(frame.q_index);
      joint["q_index"] = frame.q_index;
      joint["lower"] = limits.lower;
      joint["upper"] = limits.upper;
      joint["velocity"] = limits.velocity;
      joint["effort"] = limits.effort;
      joint["mimic"] = nullptr;
    } else {
      joint["q_index"] = nullptr;
      joint["mimic"] = {{"leader", frame.mimic_of}, {"multiplier", frame.multiplier}, {"offset", frame.offset}};
    }
    joints.push_back(std::move(joint));
  }
  Json& chains = json["chains"] = Json::array();
  for (const model::LeafChain& chain : structure.chains) {
    Json names = Json::array();
    for (const int f : chain.joint_frames) names.push_back(model.frame(f).joint_name);
    chains.push_back({{"from", model.frame(0).name}, {"leaf", model.frame(chain.leaf).name}, {"joints", names}});
  }
  Json& hands = json["hands"] = Json::array();
  for (const int hand : structure.hands) hands.push_back(model.frame(hand).name);
  Json& groups = json["suggested_groups"] = Json::array();
  for (const SuggestedGroup& group : structure.groups) {
    groups.push_back({{"name", group.spec.name},
                      {"kind", group.kind == SuggestedGroup::Kind::kArm ? "arm" : "finger"},
                      {"from", group.spec.chain_from},
                      {"to", group.spec.chain_to},
                      {"joints", namesJson(model, group.joints)}});
  }
  json["suggested_groups_yaml"] = structure.groups.empty() ? "" : groupsYaml(structure);
  json["ungrouped_joints"] = namesJson(model, structure.ungrouped);
  Json& described = json["groups"] = Json::object();
  for (const auto& [name, indices] : model.groups()) described[name] = namesJson(model, indices);
  Json& frames = json["frames"] = Json::array();
  for (int f = 0; f < model.nframes(); ++f) {
    const Frame& frame = model.frame(f);
    frames.push_back({{"name", frame.name},
                      {"parent", f == 0 ? Json(nullptr) : Json(model.frame(frame.parent).name)},
                      {"joint", f == 0 ? Json(nullptr) : Json(frame.joint_name)},
                      {"joint_type", model::jointTypeName(frame.joint_type)}});
  }
  return json.dump();
}

}  // namespace

CLI::App* addDescribeCommand(CLI::App& app, DescribeQuery& query) {
  CLI::App* describe = app.add_subcommand(
      "describe", "What a robot holds: joints and limits, chains to its leaves, suggested groups (YAML), frames");
  describe->add_option("ROBOT", query.robot_path, "A URDF file, or a robot description .yaml")->required();
  describe->add_option("--package-path", query.package_paths,
                       "A folder where package:// URIs are found (a package, or one holding packages; repeatable, "
                       "before ROS_PACKAGE_PATH)");
  describe->add_flag("--json", query.json, "The same as one JSON object (no limit: null)");
  return describe;
}

int runDescribe(const DescribeQuery& query) {
  const Model model = config::loadRobotOrUrdf(query.robot_path, query.package_paths);
  const Structure structure = model::analyzeStructure(model);
  if (query.json) {
    std::cout << describeJson(model, structure, query.robot_path) << '\n';
  } else {
    std::cout << describeText(model, structure, query.robot_path);
  }
  return 0;
}

}  // namespace handarm::apps
