// The memo's "ideal system" (§4.5): a plant without dynamics. The joints move exactly as commanded,
// q_{k+1} = q_k + dt q̇_cmd (the integration of the memo's simulations), and a fingertip that touches
// the environment feels a linear spring wall: F = k d n, with k the object's stiffness, d the fingertip's
// penetration and n the surface normal (out of the object), zero when it does not penetrate. No servo
// lag, no inertia, no impact: beside the ODE Plant it shows what the dynamics add to a figure.
//
// It takes the same PlantConfig and gives the same State as Plant. Joint limits as in Plant: q stays
// within the position limits (each value clamped is counted in State::clamped_setpoints) and q̇ within
// the velocity limits. A fingertip is a force-sensor link; its URDF collision spheres and meshes touch
// the environment's planes, boxes and spheres (free objects and other shapes are refused). A mesh presses
// by its deepest vertex: d is that vertex's depth and n the normal there, exact against a plane and a
// face wider than the mesh's part in contact, short of it where an object's edge, corner or curve presses
// into a mesh face between its vertices. The materials' damping and friction, gravity and the servo
// settings play no part; the reading has no fingertip weight but the sensor's bias and noise. Without a
// fresh command q holds (as the ODE servos hold the last set-point, which q already is). step() does not
// allocate on the heap.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "handarm/model/kinematics.hpp"
#include "handarm/model/model.hpp"
#include "handarm/sim/plant.hpp"

namespace handarm::sim {

class KinematicPlant : public PlantInterface {
 public:
  // Checks the model and the config (throws PlantError naming the item and value) and puts the robot
  // at initial_q.
  KinematicPlant(const model::Model& model, const PlantConfig& config = {});

  // Integrates command.velocity (required: the kinematic plant moves by it) over dt.
  const State& step(const Command& command) override;
  const State& step() override;
  const State& state() const override { return state_; }

 private:
  // A collision sphere or mesh of a fingertip, in its link frame.
  struct Tip {
    int sensor = 0;
    int frame = 0;
    Eigen::Vector3d center = Eigen::Vector3d::Zero();  // a mesh's bounding sphere's
    double radius = 0.0;
    std::vector<Eigen::Vector3d> vertices;  // a mesh's, each once; empty for a sphere
  };
  void moveJoints(const Eigen::VectorXd& velocity);
  const State& finishStep();
  void touch();  // contacts and sensor readings at state_.q

  model::Model model_;
  PlantConfig config_;
  std::vector<Tip> tips_;
  std::vector<int> sensor_frames_;    // per sensor
  std::uint64_t watchdog_steps_ = 0;  // steps without a command before the hold; 0: never
  std::uint64_t steps_since_command_ = 0;
  model::Data data_;
  Eigen::VectorXd no_motion_;  // q̇ = 0, for a step without a command
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  State state_;
};

}  // namespace handarm::sim
