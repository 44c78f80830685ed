// `handarm-kin ik`: inverse kinematics of a frame's position or pose with any solver of the library.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "handarm/ik/solver_factory.hpp"
#include "handarm/model/compose.hpp"

namespace handarm::apps {

struct IkQuery {
  std::string target_text;  // x,y,z[,qw,qx,qy,qz]
  std::string solver = "dls";
  std::string seed_text;
  // Unset values: the library's defaults (ik::SolveOptions, the solver's attempt limits).
  double tolerance = ik::SolveOptions{}.position_tolerance;
  std::optional<double> angle_tolerance;  // rad; unset: same as tolerance
  std::optional<int> max_iterations;
  std::optional<int> restarts;
  std::optional<double> time_budget_us;  // inf: none
  std::optional<int> stall_iterations;
  double stall_decrease = ik::SolveOptions{}.stall_decrease;
  std::string trace_path;  // CSV of every iteration of a --target solve
  bool position_only = false;
  bool ignore_limits = false;
  // The finger paper's Δx_max (m): the clamp of the task error per step (Algorithm 1 lines 8-9); for
  // msdls / jt-msdls / switched the Δx_allowable that eq. 7's optimal increment is clamped to. Unset:
  // each solver's default.
  std::optional<double> max_step;
  std::optional<double> max_joint_step;   // rad, Δq_max of eq. 7 (msdls, jt-msdls, switched)
  std::string increment_evaluation;       // every_iteration | once (Algorithm 1 lines 1-5); empty: the default
  std::optional<double> switch_distance;  // m, switched: JT-MSDLS within this distance of the goal
  std::optional<int> gain_directions;     // jt-matrix: the directions of its gain matrix (memo §7)
};

// Solves one target after another on one model and frame, printing one JSON line each (q: every joint of the model).
class IkCalculator {
 public:
  IkCalculator(const model::Model& model, const std::string& frame, const Eigen::Vector3d& point, const IkQuery& query);
  // A row of x,y,z[,qw,qx,qy,qz][,seed q...]; returns the exit code: 0 converged, 1 did not converge.
  int solveRow(const std::string& row, const std::string& where);
  // --target with the optional --seed.
  int solveQuery(const IkQuery& query);

 private:
  int solve(const Eigen::VectorXd& target, const Eigen::VectorXd& seed, const std::string& where);
  const model::Model& solved() const { return chain_ ? chain_->model : model_; }

  const model::Model& model_;
  IkQuery query_;
  // The frame's chain where the model is a tree with other branches: the solve costs what the chain costs, every
  // other joint keeping the seed's value.
  std::optional<model::Chain> chain_;
  Eigen::VectorXd chain_q_;
  ik::PositionTask position_task_;
  ik::PoseTask pose_task_;
  std::unique_ptr<ik::Solver> position_solver_, pose_solver_;
  ik::SolveOptions options_;
  Eigen::VectorXd default_seed_;
};

}  // namespace handarm::apps
