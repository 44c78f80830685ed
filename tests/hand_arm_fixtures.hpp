// The three hand-arm systems of the memo for the hand-arm tests: the planar 2+2 robot (§5), the Puma
// with one finger of the Salisbury hand (6+3, §6 "only one finger … in the kinematic inversion") and
// the Puma with the whole hand (6+9, §4.6).
#pragma once

#include <array>
#include <memory>

#include "handarm/config/robot_config.hpp"
#include "handarm/ik/whole_hand_task.hpp"
#include "handarm/model/kinematics.hpp"
#include "handarm/model/model.hpp"
#include "test_support.hpp"

namespace handarm::test {

inline model::Model planarRobot() { return config::loadRobot(robotPath("planar4.yaml")); }

inline model::Model pumaWithHand() { return config::loadRobot(robotPath("puma560_salisbury.yaml")); }

// The Puma with only finger 1: the frames of puma560_salisbury on the chain to f1_tip, with groups
// "arm" (the Puma) and "finger" (finger 1).
inline model::Model pumaWithOneFinger() {
  const model::Model full = pumaWithHand();
  const int tip = full.frameIndex("f1_tip");
  std::vector<int> chain;
  for (int f = tip; f != -1; f = full.frame(f).parent) chain.insert(chain.begin(), f);
  model::ModelBuilder builder("puma560_one_finger");
  std::vector<int> new_index(static_cast<size_t>(full.nframes()), -1);
  for (size_t k = 0; k < chain.size(); ++k) {
    model::Frame frame = full.frame(chain[k]);
    frame.parent = frame.parent == -1 ? -1 : new_index[static_cast<size_t>(frame.parent)];
    new_index[static_cast<size_t>(chain[k])] = static_cast<int>(k);
    const model::JointLimits limits = frame.q_index >= 0 ? full.limits(frame.q_index) : model::JointLimits{};
    builder.addFrame(frame, limits);
  }
  model::GroupSpec arm{"arm", {}, "base_link", "flange"};
  model::GroupSpec finger{"finger", {}, "palm", "f1_tip"};
  return builder.build({arm, finger});
}

inline std::unique_ptr<ik::WholeHandTask> wholeHandTask(const model::Model& puma_with_hand) {
  return std::make_unique<ik::WholeHandTask>(
      puma_with_hand, "arm", "palm",
      std::array<ik::GraspFinger, 3>{ik::GraspFinger{"finger1", "f1_tip"}, ik::GraspFinger{"finger2", "f2_tip"},
                                     ik::GraspFinger{"thumb", "thumb_tip"}});
}

// The 15-DOF Puma + hand holding an object, and a goal a few mm and a few tenths of a degree from it:
// the control step's test and benchmark case.
struct WholeHandGrasp {
  model::Model model = pumaWithHand();
  std::unique_ptr<ik::WholeHandTask> task = wholeHandTask(model);
  Eigen::VectorXd q =
      (Eigen::VectorXd(15) << 0.1, 0.6, -2.4, 0.1, 0.6, 0.2, 0.2, 0.4, 0.8, -0.2, 0.4, 0.8, 0.0, 0.5, 0.9).finished();
  ik::Target target;
  WholeHandGrasp() {
    model::Data data(model);
    model::forwardKinematics(model, data, q);
    target.pose = task->objectPose(data);
    target.pose.translation() += Eigen::Vector3d(0.002, -0.001, 0.003);
    target.distances = task->distances(data) + Eigen::Vector3d(0.001, 0.0, -0.001);
  }
};

}  // namespace handarm::test
