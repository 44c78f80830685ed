#include "handarm/runtime/run_record.hpp"

#include <lcm/lcm.h>
#include <yaml-cpp/yaml.h>
#include <Eigen/Core>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "handarm/io/files.hpp"
#include "handarm/io/sha256.hpp"
#include "handarm/launch/exit_codes.hpp"
#include "handarm/node/run_description.hpp"
#include "handarm/runtime/build_versions.hpp"

namespace handarm::runtime {
namespace {

using json = nlohmann::ordered_json;  // the keys in the order written: run.json reads top down

// A YAML scalar as JSON: the YAML 1.2 core schema's booleans, nulls and numbers, else a string.
json scalarJson(const std::string& text) {
  if (text == "true" || text == "True" || text == "TRUE") return true;
  if (text == "false" || text == "False" || text == "FALSE") return false;
  if (text.empty() || text == "~" || text == "null" || text == "Null" || text == "NULL") return nullptr;
  char* end = nullptr;
  const double number = std::strtod(text.c_str(), &end);
  if (end == text.c_str() + text.size() && text.find_first_of("0123456789") != std::string::npos) {
    const bool integral = text.find_first_of(".eE") == std::string::npos;
    if (integral) return static_cast<int64_t>(std::strtoll(text.c_str(), nullptr, 10));
    return number;
  }
  return text;
}

json yamlJson(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Sequence: {
      json array = json::array();
      for (const YAML::Node& item : node) array.push_back(yamlJson(item));
      return array;
    }
    case YAML::NodeType::Map: {
      json object = json::object();
      for (const auto& item : node) object[item.first.as<std::string>()] = yamlJson(item.second);
      return object;
    }
    case YAML::NodeType::Scalar:
      // A quoted scalar is a string whatever it holds.
      return node.Tag() == "!" ? json(node.Scalar()) : scalarJson(node.Scalar());
    default: return nullptr;
  }
}

json robotJson(const RunPlan& plan) {
  const model::Model& model = *plan.scenario.model;
  json joints = json::array();
  for (int j = 0; j < model.nq(); ++j) {
    joints.push_back({{"name", model.jointName(j)},
                      {"type", model::jointTypeName(model.jointType(j))},
                      {"lower", model.lowerLimits()[j]},
                      {"upper", model.upperLimits()[j]}});
  }
  json frames = json::array();
  for (int f = 0; f < model.nframes(); ++f) frames.push_back(model.frame(f).name);
  json groups = json::object();
  for (const auto& [name, indices] : model.groups()) {
    json names = json::array();
    for (const int j : indices) names.push_back(model.jointName(j));
    groups[name] = names;
  }
  return {{"path", plan.scenario.robot},
          {"fingerprint", plan.robot_fingerprint},
          {"joints", joints},
          {"frames", frames},
          {"groups", groups}};
}

json versionsJson() {
  return {{"handarm", kProjectVersion},
          {"git", kGitDescribe},
          {"lcm", std::to_string(LCM_MAJOR_VERSION) + "." + std::to_string(LCM_MINOR_VERSION) + "." +
                      std::to_string(LCM_MICRO_VERSION)},
          {"ode", kOdeVersion},
          {"eigen", std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) + "." +
                        std::to_string(EIGEN_MINOR_VERSION)}};
}

// The robot as the log's run description has it.
json robotJson(const handarm::run_description_t& description) {
  json joints = json::array();
  for (size_t j = 0; j < description.joint_names.size(); ++j) {
    joints.push_back({{"name", description.joint_names[j]},
                      {"type", description.joint_types[j]},
                      {"lower", description.lower_limits[j]},
                      {"upper", description.upper_limits[j]}});
  }
  json groups = json::object();
  for (size_t g = 0; g < description.group_names.size(); ++g) {
    json names = json::array();
    std::string joint_list = description.group_joints[g];
    for (size_t start = 0; !joint_list.empty() && start <= joint_list.size();) {
      const size_t end = std::min(joint_list.find(',', start), joint_list.size());
      names.push_back(joint_list.substr(start, end - start));
      start = end + 1;
    }
    groups[description.group_names[g]] = names;
  }
  return {{"joints", joints}, {"groups", groups}};
}

json fileNames(std::vector<std::string> paths, std::initializer_list<const char*> also) {
  json files = json::array();
  for (const std::string& path : paths) files.push_back(std::filesystem::path(path).filename().string());
  for (const char* written : also) {
    if (std::find(files.begin(), files.end(), written) == files.end()) files.push_back(written);
  }
  std::sort(files.begin(), files.end());
  return files;
}

void writeJson(const std::string& path, const json& record) { io::writeFileWhole(path, record.dump(2) + '\n'); }

// summary.txt's numbers.
json summaryJson(const RunPlan& plan, const node::RunSummary& summary, const RunOutcome& outcome) {
  const double simulated =
      static_cast<double>(std::max<int64_t>(summary.lastTickSeen(), 0)) * plan.scenario.controller.period;
  json switches = json::array();
  for (const node::PhaseSwitch& change : summary.switches())
    switches.push_back({{"to_name", change.to}, {"t_s", change.time}});
  const node::RunSummary::LoopLatency latency = summary.loopLatency();
  json numbers = {{"ticks_count", summary.ticks()},
                  {"expected_ticks_count", plan.scenario.ticks() + 1},
                  {"simulated_time_s", simulated},
                  {"wall_time_s", outcome.wall_seconds},
                  {"real_time_factor_ratio", outcome.wall_seconds > 0 ? simulated / outcome.wall_seconds : 0.0},
                  {"max_tracking_error_m", summary.maxTrackingError()},
                  {"rms_tracking_error_m", summary.rmsTrackingError()},
                  {"switches", switches},
                  {"ik_dropped_messages_count", summary.ikDroppedMessages()},
                  {"latency_p50_us", latency.p50_us},
                  {"latency_p99_us", latency.p99_us},
                  {"latency_max_us", latency.max_us},
                  {"latency_samples_count", latency.samples},
                  {"unanswered_states_count", latency.unanswered},
                  {"gaps", outcome.gaps},
                  {"failure", outcome.failure}};
  if (const auto force_error = summary.finalForceError()) numbers["final_force_error_n"] = *force_error;
  json refused = json::object();
  for (const auto& [name, rejections] : outcome.mac_rejections) {
    refused[name] = {{"unsigned_count", rejections.unsigned_messages},
                     {"forged_count", rejections.forged},
                     {"replayed_count", rejections.replayed}};
  }
  numbers["authentication"] = {{"mode_name", !plan.scenario.run.authenticate ? "off"
                                             : plan.key                      ? "mac"
                                                                             : "in_process"},
                               {"refused", refused}};
  if (outcome.real_time) {
    numbers["real_time"] = {{"on_time_steps_count", outcome.real_time->on_time},
                            {"late_steps_count", outcome.real_time->late},
                            {"missing_steps_count", outcome.real_time->missing}};
  }
  return numbers;
}

json runRecord(const RunPlan& plan, const node::RunSummary& summary, const RunOutcome& outcome, const std::string& mode,
               const RunTimes& times, int exit_code) {
  // This file, and the summary written next.
  const json files = fileNames(outputFiles(plan), {"run.json", "summary.txt"});
  return {{"format", "handarm-run/1"},
          {"run_id", plan.run_id},
          {"scenario", plan.scenario.name},
          {"mode", mode},
          {"config",
           {{"path", plan.scenario.source},
            {"sha256", io::sha256Hex(plan.config_text)},
            {"resolved", yamlJson(YAML::Load(plan.config_text))}}},
          {"robot", robotJson(plan)},
          {"versions", versionsJson()},
          {"start_wall_time_s", times.start_wall_s},
          {"end_wall_time_s", times.end_wall_s},
          {"exit", {{"code", exit_code}, {"name", exitCodeName(exit_code)}}},
          {"summary", summaryJson(plan, summary, outcome)},
          {"files", files}};
}

}  // namespace

double wallTimeNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

void writeRunRecord(const RunPlan& plan, const node::RunSummary& summary, const RunOutcome& outcome,
                    const std::string& mode, const RunTimes& times, int exit_code) {
  const std::string path = (std::filesystem::path(plan.output) / "run.json").string();
  writeJson(path, runRecord(plan, summary, outcome, mode, times, exit_code));
}

void writeReplayRecord(const std::string& output, const std::string& log,
                       const std::optional<handarm::run_description_t>& description,
                       const std::optional<RunPlan>& replayed, std::vector<std::string> files, const RunTimes& times) {
  json config = json::object();
  if (description) config["sha256"] = description->config_sha256;
  if (replayed) {
    config["path"] = replayed->scenario.source;
    config["resolved"] = yamlJson(YAML::Load(replayed->config_text));
  }
  const json record = {{"format", "handarm-run/1"},
                       {"run_id", description ? description->run_id : ""},
                       {"scenario", description ? description->scenario
                                    : replayed  ? replayed->scenario.name
                                                : ""},
                       {"mode", "replay"},
                       {"log", log},
                       {"config", config},
                       {"robot", replayed ? robotJson(*replayed) : robotJson(*description)},
                       {"versions", versionsJson()},
                       {"start_wall_time_s", times.start_wall_s},
                       {"end_wall_time_s", times.end_wall_s},
                       {"exit", {{"code", kExitCompleted}, {"name", exitCodeName(kExitCompleted)}}},
                       {"files", fileNames(std::move(files), {"run.json"})}};
  writeJson((std::filesystem::path(output) / "run.json").string(), record);
}

}  // namespace handarm::runtime
