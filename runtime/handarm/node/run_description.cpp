#include "handarm/node/run_description.hpp"

namespace handarm::node {

handarm::run_description_t describeRun(const config::Scenario& scenario, const std::string& run_id,
                                       const std::string& config_sha256) {
  const model::Model& model = *scenario.model;
  handarm::run_description_t description;
  description.utime = 0;
  description.run_id = run_id;
  description.tick = -1;
  description.scenario = scenario.name;
  description.config_sha256 = config_sha256;
  description.tick_period = scenario.controller.period;
  description.last_tick = scenario.ticks();
  description.num_joints = model.nq();
  for (int j = 0; j < model.nq(); ++j) {
    description.joint_names.push_back(model.jointName(j));
    description.joint_types.push_back(model::jointTypeName(model.jointType(j)));
    description.lower_limits.push_back(model.lowerLimits()[j]);
    description.upper_limits.push_back(model.upperLimits()[j]);
  }
  for (const auto& [name, joints] : model.groups()) {
    std::string names;
    for (const int j : joints) names += (names.empty() ? "" : ",") + model.jointName(j);
    description.group_names.push_back(name);
    description.group_joints.push_back(names);
  }
  description.num_groups = static_cast<int32_t>(description.group_names.size());
  return description;
}

TableLabels tableLabels(const handarm::run_description_t& description) {
  TableLabels labels;
  for (size_t j = 0; j < description.joint_names.size(); ++j)
    labels.joints.push_back({description.joint_names[j], description.joint_types[j] == "prismatic"});
  labels.period = description.tick_period;
  return labels;
}

}  // namespace handarm::node
