// The memo's whole-hand task assumes a rigid grasp without slip (§4.6, eq. 23): the object moves with
// the grasp triangle of the three fingertips. On the plant: the Salisbury hand on the Puma squeezes a
// free cylinder between its three distal links, holds it against gravity and carries it while the arm
// moves;
// the cylinder's pose relative to the triangle's frame (ik::WholeHandTask::objectPose) stays put, to a
// tenth of a millimetre and a hundredth of a radian over a 70 mm carry: the contacts are soft and
// three points hold a rigid body only up to small rolling. This is what lets the whole-hand configs
// (configs/whole_hand_case*.yaml) take the triangle's frame as the object.
#include <gtest/gtest.h>

#include <Eigen/LU>

#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include "hand_arm_fixtures.hpp"
#include "handarm/model/kinematics.hpp"
#include "handarm/sim/plant.hpp"

namespace handarm::sim {
namespace {

constexpr double kTipRadius = 0.0095;  // puma560_salisbury.urdf, the fingertip spheres
constexpr double kSqueeze = 5e-4;      // m, the cylinder's overlap with each fingertip at the start

Eigen::VectorXd graspPosture() {
  Eigen::VectorXd q(15);
  q << 0.1, 0.6, -2.4, 0.1, 0.6, 0.2, 0.2, 0.4, 0.8, -0.2, 0.4, 0.8, 0.0, 0.5, 0.9;
  return q;
}

Eigen::Vector2d circumcentre(const std::array<Eigen::Vector2d, 3>& p) {
  // The point equidistant from the three: 2 (p_i - p_0) · c = |p_i|² - |p_0|² for i = 1, 2.
  Eigen::Matrix2d rows;
  rows << 2 * (p[1] - p[0]).transpose(), 2 * (p[2] - p[0]).transpose();
  const Eigen::Vector2d right(p[1].squaredNorm() - p[0].squaredNorm(), p[2].squaredNorm() - p[0].squaredNorm());
  return rows.inverse() * right;
}

// The fingers whose links touch the free object (0: finger 1, 1: finger 2, 2: the thumb).
std::array<bool, 3> fingersTouching(const model::Model& model, const State& state) {
  std::array<bool, 3> touching{};
  for (const Contact& contact : state.contacts) {
    if (contact.a.frame < 0 || contact.b.object != 0) continue;
    const std::string& link = model.frame(contact.a.frame).name;
    for (size_t f = 0; f < 3; ++f)
      touching[f] = touching[f] || link.rfind(std::array{"f1_", "f2_", "thumb_"}[f], 0) == 0;
  }
  return touching;
}

TEST(PlantGrasp, ThreeFingertipsHoldACylinderThatMovesWithTheirTriangle) {
  const model::Model model = test::pumaWithHand();
  const std::unique_ptr<ik::WholeHandTask> hand = test::wholeHandTask(model);
  const ik::WholeHandTask& task = *hand;
  model::Data data(model);
  const Eigen::VectorXd q0 = graspPosture();
  model::forwardKinematics(model, data, q0);
  const Eigen::Isometry3d triangle = task.objectPose(data);
  // The cylinder's axis on the circumcentre of the fingertips, normal to their triangle.
  std::array<Eigen::Vector2d, 3> tips;  // in the triangle's plane (its frame's e1, e2)
  for (size_t i = 0; i < 3; ++i) {
    const int frame = model.frameIndex(std::array{"f1_tip", "f2_tip", "thumb_tip"}[i]);
    tips[i] = (triangle.inverse() * data.oMf[static_cast<size_t>(frame)].translation()).head<2>();
  }
  const Eigen::Vector2d centre = circumcentre(tips);
  const double circumradius = (tips[0] - centre).norm();

  PlantConfig config;
  config.initial_q = q0;
  FreeObject cylinder;
  cylinder.name = "can";
  cylinder.shape = FreeObject::Shape::kCylinder;
  cylinder.pose = triangle;  // axis along the triangle's normal
  cylinder.pose.translation() = triangle * Eigen::Vector3d(centre.x(), centre.y(), 0);
  cylinder.radius = circumradius - kTipRadius + kSqueeze;
  cylinder.length = 0.02;
  cylinder.mass = 0.05;
  cylinder.material = {1e4, 50, 1.0};
  config.environment.free_objects.push_back(cylinder);
  Plant plant(model, config);

  const auto relative = [&](const State& state) {
    model::forwardKinematics(model, data, state.q);
    return Eigen::Isometry3d(task.objectPose(data).inverse() * state.objects[0].pose);
  };
  Command command{q0, {}};
  for (int k = 0; k < 500; ++k) plant.step(command);  // 0.5 s: the squeeze settles
  const Eigen::Isometry3d held = relative(plant.state());
  const Eigen::Vector3d start = plant.state().objects[0].pose.translation();
  double slip = 0.0, turn = 0.0;  // the largest change of the object's pose in the triangle's frame
  bool always_held = true;
  for (int k = 0; k < 1500; ++k) {  // the arm turns joints 1 and 2 by 0.05 rad over 1 s, then holds
    const double s = std::min(1.0, k / 1000.0);
    command.q[0] = q0[0] + 0.05 * s;
    command.q[1] = q0[1] - 0.05 * s;
    const State& state = plant.step(command);
    const Eigen::Isometry3d now = relative(state);
    slip = std::max(slip, (now.translation() - held.translation()).norm());
    turn = std::max(turn, Eigen::AngleAxisd(held.linear().transpose() * now.linear()).angle());
    const std::array<bool, 3> touching = fingersTouching(model, state);
    always_held = always_held && touching[0] && touching[1] && touching[2];
  }
  const double carried = (plant.state().objects[0].pose.translation() - start).norm();
  std::printf("carried %.1f mm; in the triangle's frame the object moved %.3f mm and turned %.4f rad\n", carried * 1e3,
              slip * 1e3, turn);
  EXPECT_TRUE(always_held) << "a finger lost the object";
  EXPECT_GT(carried, 0.05);
  EXPECT_LT(slip, 5e-4);
  EXPECT_LT(turn, 0.02);
}

}  // namespace
}  // namespace handarm::sim
