#include "handarm/ik/orientation_task.hpp"

namespace handarm::ik {

OrientationTask::OrientationTask(const model::Model& model, const std::string& frame)
    : Task(3), model_(model), frame_(model.frameIndex(frame)), frame_jacobian_(6, model.nq()) {}

void OrientationTask::evaluate(const model::Data& data, const Target& target, Eigen::Ref<Eigen::VectorXd> error,
                               Eigen::Ref<Eigen::MatrixXd> jacobian) const {
  error = rotationVector(target.pose.linear() * data.oMf[frame_].linear().transpose());
  model::frameJacobian(model_, data, frame_, frame_jacobian_);
  jacobian = frame_jacobian_.bottomRows<3>();
}

void OrientationTask::valueAt(const model::Data& data, Target& target) const {
  target.pose.setIdentity();
  target.pose.linear() = data.oMf[frame_].linear();
  target.distances.setZero();
}

}  // namespace handarm::ik
