#include "handarm/node/message_columns.hpp"

namespace handarm::node {

std::string ColumnName::text() const {
  std::string name;
  for (const std::string_view part : {prefix, base, unit}) {
    if (part.empty()) continue;
    if (!name.empty()) name += '_';
    name += part;
  }
  return name;
}

TableLabels TableLabels::of(const model::Model& model, double period) {
  TableLabels labels;
  for (int j = 0; j < model.nq(); ++j)
    labels.joints.push_back({model.jointName(j), model.jointType(j) == model::JointType::kPrismatic});
  for (int f = 0; f < model.nframes(); ++f) {
    const model::Frame& frame = model.frame(f);
    if (frame.held_type != model::JointType::kFixed) {
      labels.dependents.push_back(
          {{frame.joint_name, frame.held_type == model::JointType::kPrismatic}, -1, 0.0, frame.held_value});
    } else if (!frame.mimic_of.empty()) {
      labels.dependents.push_back({{frame.joint_name, frame.joint_type == model::JointType::kPrismatic},
                                   frame.q_index,
                                   frame.multiplier,
                                   frame.offset});
    }
  }
  labels.period = period;
  return labels;
}

TaskCoordinate taskCoordinate(int index) {
  static constexpr TaskCoordinate kCoordinates[] = {
      {"x", "m", "m_s"},      {"y", "m", "m_s"},      {"z", "m", "m_s"},       // position
      {"rx", "rad", "rad_s"}, {"ry", "rad", "rad_s"}, {"rz", "rad", "rad_s"},  // rotation vector
      {"d12", "m", "m_s"},    {"d23", "m", "m_s"},    {"d31", "m", "m_s"}};    // the whole hand's fingertip distances
  if (index >= 0 && index < 9) return kCoordinates[index];
  return {};  // no task has more
}

std::string_view runCommandName(int8_t command) {
  switch (command) {
    case handarm::run_control_t::START: return "start";
    case handarm::run_control_t::STOP: return "stop";
    case handarm::run_control_t::REREQUEST: return "rerequest";
    default: return "";
  }
}

}  // namespace handarm::node
