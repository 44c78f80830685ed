#include "handarm/node/message_columns.hpp"

namespace handarm::node {

std::string ColumnName::text() const {
  std::string name;
  if (!group.empty()) {
    name += group;
    if (group_index > 0) name += std::to_string(group_index);
    name += '_';
  }
  name += base;
  if (index > 0) name += std::to_string(index);
  if (!unit.empty()) {
    name += '_';
    name += unit;
  }
  return name;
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
