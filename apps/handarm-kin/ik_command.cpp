#include "ik_command.hpp"

#include <cmath>
#include <iostream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "handarm/io/csv.hpp"
#include "handarm/model/chain_values.hpp"
#include "json_writer.hpp"
#include "number_list.hpp"

namespace handarm::apps {
namespace {

std::string describe(double value) {
  std::ostringstream text;
  text << value;
  return text.str();
}

// The value of a number option, refused (naming the option and the value) unless finite and positive.
double positive(double value, const char* option) {
  if (!(std::isfinite(value) && value > 0)) {
    throw std::invalid_argument(std::string(option) + " is " + describe(value) + "; it must be a positive number");
  }
  return value;
}

int atLeast(int value, int least, const char* option) {
  if (value < least) {
    throw std::invalid_argument(std::string(option) + " is " + std::to_string(value) + "; it must be at least " +
                                std::to_string(least));
  }
  return value;
}

ik::SolverSettings solverSettings(const IkQuery& query) {
  ik::SolverSettings settings;
  if (query.max_step) settings.setMaxStep(positive(*query.max_step, "--max-step"));
  if (query.max_joint_step) settings.setMaxJointStep(positive(*query.max_joint_step, "--max-joint-step"));
  if (!query.increment_evaluation.empty()) {
    settings.setIncrementEvaluation(ik::parseIncrementEvaluation(query.increment_evaluation, "--increment-evaluation"));
  }
  if (query.switch_distance) settings.switched.switch_distance = positive(*query.switch_distance, "--switch-distance");
  if (query.gain_directions) {
    settings.jacobian_transpose.directions = atLeast(*query.gain_directions, 1, "--gain-directions");
  }
  return settings;
}

}  // namespace

IkCalculator::IkCalculator(const model::Model& model, const std::string& frame, const Eigen::Vector3d& point,
                           const IkQuery& query)
    : model_(model),
      query_(query),
      chain_(model::properChainTo(model, frame)),
      position_task_(solved(), frame, point),
      pose_task_(solved(), frame, point),
      position_solver_(ik::makeSolver(query.solver, solved(), 3, solverSettings(query))),
      pose_solver_(ik::makeSolver(query.solver, solved(), 6, solverSettings(query))),
      default_seed_(Eigen::VectorXd::Zero(model.nq())) {
  options_.position_tolerance = positive(query.tolerance, "--tol");
  options_.orientation_tolerance =
      query.angle_tolerance ? positive(*query.angle_tolerance, "--angle-tol") : query.tolerance;
  if (query.max_iterations) options_.max_iterations = atLeast(*query.max_iterations, 1, "--max-iter");
  if (query.restarts) options_.restarts = atLeast(*query.restarts, 0, "--restarts");
  if (query.time_budget_us) {
    const double budget = *query.time_budget_us;
    options_.time_budget_us =
        budget == std::numeric_limits<double>::infinity() ? budget : positive(budget, "--time-budget-us");
  }
  if (query.stall_iterations) options_.stall_iterations = atLeast(*query.stall_iterations, 0, "--stall-iterations");
  if (!(query.stall_decrease > 0 && query.stall_decrease < 1)) {
    throw std::invalid_argument("--stall-decrease is " + describe(query.stall_decrease) + "; it must lie in (0, 1)");
  }
  options_.stall_decrease = query.stall_decrease;
  options_.respect_position_limits = !query.ignore_limits;
}

int IkCalculator::solve(const Eigen::VectorXd& target_values, const Eigen::VectorXd& seed, const std::string& where) {
  model_.checkConfiguration(seed, (where + ": seed").c_str());
  ik::Target target;
  target.pose.translation() = target_values.head<3>();
  const bool pose = target_values.size() == 7 && !query_.position_only;
  if (pose) {
    const Eigen::Quaterniond quaternion(target_values[3], target_values[4], target_values[5], target_values[6]);
    if (std::abs(quaternion.norm() - 1.0) > 1e-3) {
      throw std::invalid_argument(where + ": quaternion [w, x, y, z] has norm " + std::to_string(quaternion.norm()) +
                                  ", not 1");
    }
    target.pose.linear() = quaternion.normalized().toRotationMatrix();
  }
  Eigen::VectorXd q = seed;
  if (chain_) model::gatherChain(*chain_, seed, chain_q_);
  Eigen::VectorXd& solved_q = chain_ ? chain_q_ : q;
  ik::SolveOptions options = options_;
  std::unique_ptr<io::FileLineSink> trace;
  io::CsvLine line;
  // The trace: one row per iteration, the point's position x = x_d − e and the joints (finger paper Figs. 2-3).
  const std::function<void(int, const Eigen::VectorXd&, const Eigen::VectorXd&)> record =
      [&](int iteration, const Eigen::VectorXd& at, const Eigen::VectorXd& error) {
        line.clear();
        line.addInteger(iteration);
        for (int k = 0; k < 3; ++k) line.addNumber(target_values[k] - error[k]);
        line.addNumber(error.head<3>().norm());
        line.addNumber(pose ? error.tail<3>().norm() : 0.0);
        if (chain_) model::scatterChain(*chain_, at, q);
        const Eigen::VectorXd& joints = chain_ ? q : at;
        for (Eigen::Index j = 0; j < joints.size(); ++j) line.addNumber(joints[j]);
        trace->writeLine(line.finish());
      };
  if (!query_.trace_path.empty()) {
    trace = std::make_unique<io::FileLineSink>(query_.trace_path);
    line.addText("iteration");
    for (const char* column : {"x_m", "y_m", "z_m", "position_error_m", "orientation_error_rad"}) line.addText(column);
    for (int j = 0; j < model_.nq(); ++j)
      line.addText(model_.jointName(j) + (model_.jointType(j) == model::JointType::kPrismatic ? "_m" : "_rad"));
    trace->writeLine(line.finish());
    options.observer = &record;
  }
  const ik::SolveResult result = pose ? pose_solver_->solve(pose_task_, target, solved_q, options)
                                      : position_solver_->solve(position_task_, target, solved_q, options);
  if (chain_) model::scatterChain(*chain_, chain_q_, q);
  if (result.status == ik::Status::kInvalidInput) throw std::invalid_argument(where + ": " + result.message);
  JsonWriter json;
  json.beginObject().key("status").value(ik::statusName(result.status)).key("q").vector(q);
  json.key("iterations").value(result.iterations).key("restarts").value(result.restarts);
  json.key("position_error").value(result.position_error).key("orientation_error").value(result.orientation_error);
  json.key("time_us").value(result.time_us);
  if (!result.message.empty()) json.key("message").value(result.message);
  std::cout << json.endObject().str() << '\n';
  return result.status == ik::Status::kConverged ? 0 : 1;
}

int IkCalculator::solveRow(const std::string& row, const std::string& where) {
  const Eigen::VectorXd values = parseNumbers(row, where, -1);
  const int n = static_cast<int>(values.size()), nq = model_.nq();
  const int target_size = query_.position_only ? 3 : (n == 7 || n == 7 + nq ? 7 : 3);
  if (n != target_size && n != target_size + nq) {
    throw std::invalid_argument(where + ": expected " + std::to_string(target_size) + " target values" +
                                (query_.position_only ? "" : " (x,y,z or x,y,z,qw,qx,qy,qz)") + " and optionally " +
                                std::to_string(nq) + " seed values, got " + std::to_string(n));
  }
  return solve(values.head(target_size), n > target_size ? Eigen::VectorXd(values.tail(nq)) : default_seed_, where);
}

int IkCalculator::solveQuery(const IkQuery& query) {
  const Eigen::VectorXd target = parseNumbers(query.target_text, "--target", -1);
  if (target.size() != 3 && target.size() != 7) {
    throw std::invalid_argument("--target: expected x,y,z or x,y,z,qw,qx,qy,qz, got " + std::to_string(target.size()) +
                                " values");
  }
  const Eigen::VectorXd seed =
      query.seed_text.empty() ? default_seed_ : parseNumbers(query.seed_text, "--seed", model_.nq());
  return solve(target, seed, "--target");
}

}  // namespace handarm::apps
