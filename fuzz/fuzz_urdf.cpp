// The URDF loader on any bytes: either a Model or a ModelError, never a crash, a leak or another
// exception; a model it accepts must survive forward kinematics and a Jacobian of every frame.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "handarm/model/kinematics.hpp"
#include "handarm/model/model.hpp"

using handarm::model::Data;
using handarm::model::Model;
using handarm::model::ModelError;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::optional<Model> loaded;
  try {
    loaded.emplace(Model::fromUrdfString(std::string(reinterpret_cast<const char*>(data), size), {}, "fuzz.urdf"));
  } catch (const ModelError&) {
    return 0;
  }
  const Model& model = *loaded;
  Data workspace(model);
  // The middle of each joint's range (0 where a bound is infinite): a configuration the model allows.
  Eigen::VectorXd q = Eigen::VectorXd::Zero(model.nq());
  for (int i = 0; i < model.nq(); ++i) {
    const double middle = 0.5 * (model.lowerLimits()[i] + model.upperLimits()[i]);
    if (std::isfinite(middle)) q[i] = middle;
  }
  handarm::model::forwardKinematics(model, workspace, q);
  handarm::model::Matrix6Xd jacobian(6, model.nq());
  for (int frame = 0; frame < model.nframes(); ++frame) {
    handarm::model::frameJacobian(model, workspace, frame, jacobian);
  }
  return 0;
}
