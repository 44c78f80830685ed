// The IK solvers of both papers, tested on the properties the papers claim and users rely on.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <iterator>
#include <limits>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "handarm/ik/damped_least_squares.hpp"
#include "handarm/ik/solver_factory.hpp"
#include "test_support.hpp"

namespace handarm::ik {
namespace {

using model::Model;
using test::randomConfiguration;
using test::robotPath;

Target positionTarget(const Eigen::Vector3d& p) {
  Target target;
  target.pose.translation() = p;
  return target;
}

Target fkTarget(const Model& model, const std::string& frame, const Eigen::VectorXd& q) {
  model::Data data(model);
  model::forwardKinematics(model, data, q);
  Target target;
  target.pose = data.oMf[model.frameIndex(frame)];
  return target;
}

// Buss & Kim's SDLS written out plainly from the paper, with the full SVD and loops, as a reference.
Eigen::VectorXd referenceSdls(const Eigen::MatrixXd& j, const Eigen::VectorXd& e, double gamma_max) {
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(j, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const int m = static_cast<int>(j.rows()), n = static_cast<int>(j.cols()), k = m / 3;
  Eigen::VectorXd dtheta = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < std::min(m, n); ++i) {
    const double sigma = svd.singularValues()[i];
    if (sigma <= 1e-12 * svd.singularValues()[0]) continue;
    const Eigen::VectorXd u = svd.matrixU().col(i), v = svd.matrixV().col(i);
    double alpha = u.dot(e), big_n = 0, big_m = 0;
    for (int l = 0; l < k; ++l) big_n += u.segment<3>(3 * l).norm();
    for (int jj = 0; jj < n; ++jj) {
      double rho = 0;
      for (int l = 0; l < k; ++l) rho += j.block<3, 1>(3 * l, jj).norm();
      big_m += std::abs(v[jj]) * rho;
    }
    big_m /= sigma;
    const double gamma = std::min(1.0, big_n / big_m) * gamma_max;
    Eigen::VectorXd phi = alpha / sigma * v;
    if (phi.cwiseAbs().maxCoeff() > gamma) phi *= gamma / phi.cwiseAbs().maxCoeff();
    dtheta += phi;
  }
  if (dtheta.cwiseAbs().maxCoeff() > gamma_max) dtheta *= gamma_max / dtheta.cwiseAbs().maxCoeff();
  return dtheta;
}

TEST(Sdls, AgreesWithAPlainReferenceImplementationOfBussAndKim) {
  const Model model = Model::fromUrdfFile(robotPath("puma560.urdf"));
  std::mt19937 rng(5);
  for (int dimension : {3, 6}) {
    Sdls sdls(model, dimension);
    for (int sample = 0; sample < 200; ++sample) {
      const Eigen::MatrixXd j = Eigen::MatrixXd::Random(dimension, 6);
      const Eigen::VectorXd e = Eigen::VectorXd::Random(dimension) * 0.3;
      const Eigen::VectorXd q = randomConfiguration(model, rng);
      Eigen::VectorXd dq(6);
      sdls.computeStep(StepInput{q, e, j, Eigen::VectorXd::Zero(dimension), 1.0}, dq);
      ASSERT_LT((dq - referenceSdls(j, e, M_PI / 4)).norm(), 1e-12) << "dimension " << dimension;
    }
  }
}

// The fixed-size 3- and 6-row steps (the Puma's 6 joints, and any other count) against the formula by a general
// dense solve: Δq = Jᵀ (J Jᵀ + λ² I)⁻¹ e with λ² = λ_min² + w‖e‖².
TEST(DampedLeastSquares, TaskSideStepsAgreeWithTheFormulaForEveryTaskSizeAndJointCount) {
  for (const char* robot : {"puma560.urdf", "puma560_finger.urdf", "shadow_index.urdf"}) {
    const Model model = Model::fromUrdfFile(robotPath(robot));
    std::mt19937 rng(7);
    for (int dimension : {3, 6}) {
      if (dimension > model.nq()) continue;
      DampedLeastSquares dls(model, dimension);
      const DampedLeastSquaresOptions options;
      for (int sample = 0; sample < 100; ++sample) {
        const Eigen::MatrixXd j = Eigen::MatrixXd::Random(dimension, model.nq());
        const Eigen::VectorXd e = Eigen::VectorXd::Random(dimension) * (sample % 2 ? 1e-4 : 0.5);
        const Eigen::VectorXd q = randomConfiguration(model, rng);
        Eigen::VectorXd dq(model.nq());
        dls.computeStep(StepInput{q, e, j, Eigen::VectorXd::Zero(dimension), 1.0}, dq);
        const double lambda_squared =
            options.min_damping * options.min_damping + options.error_weight * e.squaredNorm();
        const Eigen::MatrixXd normal =
            j * j.transpose() + lambda_squared * Eigen::MatrixXd::Identity(dimension, dimension);
        const Eigen::VectorXd expected = j.transpose() * normal.fullPivLu().solve(e);
        ASSERT_LT((dq - expected).norm(), 1e-12 * (1 + expected.norm())) << robot << ", dimension " << dimension;
      }
    }
  }
}

// And with memo §7's matrix gain, whose step lowers the linearised V at least as far.
TEST(JacobianTranspose, LyapunovFunctionDecreasesAtEveryStepWithTheAdaptiveGainOfEquation11) {
  const Model model = Model::fromUrdfFile(robotPath("puma560_salisbury.urdf"));
  std::mt19937 rng(11);
  for (int problem = 0; problem < 100; ++problem) {
    PoseTask task(model, "f1_tip");
    Eigen::VectorXd weights(6);
    weights << 1, 2, 3, 0.5, 0.2, 0.1;  // a K_E other than I
    task.setWeights(weights);
    JacobianTransposeOptions options;
    options.gain = problem % 2 ? JacobianTransposeOptions::Gain::kMatrix : JacobianTransposeOptions::Gain::kAdaptive;
    JacobianTranspose jt(model, 6, options);
    Eigen::VectorXd q = randomConfiguration(model, rng);
    Eigen::VectorXd goal_q = q + 0.05 * Eigen::VectorXd::Random(model.nq());
    const Target target = fkTarget(model, "f1_tip", goal_q);
    model::Data data(model);
    Eigen::VectorXd e(6), dq(model.nq());
    Eigen::MatrixXd j(6, model.nq());
    const auto lyapunov = [&](const Eigen::VectorXd& at) {  // V = ½ eᵀ K_E e (eq. 6)
      model::forwardKinematics(model, data, at);
      task.evaluate(data, target, e, j);
      return 0.5 * e.dot(weights.cwiseProduct(e));
    };
    double v = lyapunov(q);
    for (int step = 0; step < 30 && v > 1e-20; ++step) {  // (the matrix gain reaches round-off first)
      jt.step(task, target, q, dq);
      q += dq;
      const double next = lyapunov(q);
      ASSERT_LT(next, v) << "problem " << problem << " step " << step;
      v = next;
    }
  }
}

TEST(JacobianTranspose, FixedGainFollowsEquation9AndFeedForwardAddsEquation8) {
  const Model model = Model::fromUrdfFile(robotPath("planar4.urdf"));
  PositionTask task(model, "tip");
  JacobianTransposeOptions options;
  options.gain = JacobianTransposeOptions::Gain::kFixed;
  options.lambda = 2.0;
  options.period = 0.005;
  JacobianTranspose fixed(model, 3, options);
  options.feed_forward = true;
  JacobianTranspose feed_forward(model, 3, options);
  const Eigen::Vector4d q(0.7, -1.5, 1.0, 1.0);
  Target target = positionTarget(Eigen::Vector3d(0.8, 0.2, 0));
  target.velocity = Eigen::Vector3d(0.0, 0.075, 0.0);
  model::Data data(model);
  model::forwardKinematics(model, data, q);
  Eigen::VectorXd e(3);
  Eigen::MatrixXd j(3, 4);
  task.evaluate(data, target, e, j);
  Eigen::VectorXd dq(4);
  fixed.step(task, target, q, dq);
  EXPECT_LT((dq - 0.005 * 2.0 * j.transpose() * e).norm(), 1e-15);  // Δq = T λ Jᵀ K_E e
  feed_forward.step(task, target, q, dq);
  const double gamma = 2.0 + e.dot(target.velocity) / (j.transpose() * e).squaredNorm();  // eq. 8
  EXPECT_LT((dq - 0.005 * gamma * j.transpose() * e).norm(), 1e-15);
}

// Memo §7's matrix gain: Δq = Λ_n Jᵀ K_E e minimises V (eq. 6) of the linearised task over k conjugate directions.
// With k = 1 it is eq. 11's step (with S_n too); with more, V of the linearised step falls at least as far as with
// eq. 11's λ_n, and V itself at every step; with k = 6 on the Puma's 6 joints it is the Newton step J⁻¹ e.
TEST(JacobianTranspose, TheMatrixGainIsEquation11WithOneDirectionAndLowersVAtLeastAsFarWithMore) {
  const Model model = Model::fromUrdfFile(robotPath("puma560_salisbury.urdf"));
  std::mt19937 rng(12);
  Eigen::VectorXd weights(6);
  weights << 1, 2, 3, 0.5, 0.2, 0.1;  // a K_E other than I
  const auto withGain = [](JacobianTransposeOptions::Gain gain, int directions, bool torque_limited) {
    JacobianTransposeOptions options;
    options.gain = gain;
    options.directions = directions;
    if (torque_limited) options.torque_limit = Eigen::VectorXd::Constant(15, 0.02);
    return options;
  };
  int strictly_lower = 0;
  for (int problem = 0; problem < 50; ++problem) {
    PoseTask task(model, "f1_tip");
    task.setWeights(weights);
    const bool torque_limited = problem % 2 == 1;
    JacobianTranspose eq11(model, 6, withGain(JacobianTransposeOptions::Gain::kAdaptive, 1, torque_limited));
    JacobianTranspose one(model, 6, withGain(JacobianTransposeOptions::Gain::kMatrix, 1, torque_limited));
    JacobianTranspose three(model, 6, withGain(JacobianTransposeOptions::Gain::kMatrix, 3, torque_limited));
    const Eigen::VectorXd q = randomConfiguration(model, rng);
    const Target target = fkTarget(model, "f1_tip", q + 0.05 * Eigen::VectorXd::Random(model.nq()));
    model::Data data(model);
    model::forwardKinematics(model, data, q);
    Eigen::VectorXd e(6), dq_eq11(15), dq_one(15), dq_three(15);
    Eigen::MatrixXd j(6, 15);
    task.evaluate(data, target, e, j);
    eq11.step(task, target, q, dq_eq11);
    one.step(task, target, q, dq_one);
    three.step(task, target, q, dq_three);
    ASSERT_LE((dq_one - dq_eq11).norm(), 1e-14 * dq_eq11.norm()) << "problem " << problem;
    const auto linearised_v = [&](const Eigen::VectorXd& dq) {
      return 0.5 * (e - j * dq).dot(weights.cwiseProduct(e - j * dq));
    };
    ASSERT_LE(linearised_v(dq_three), linearised_v(dq_eq11) * (1 + 1e-12)) << "problem " << problem;
    strictly_lower += linearised_v(dq_three) < 0.5 * linearised_v(dq_eq11);
  }
  EXPECT_GE(strictly_lower, 45);  // and mostly by half or more

  const Model puma = Model::fromUrdfFile(robotPath("puma560.urdf"));
  PoseTask flange(puma, "flange");
  JacobianTranspose newton(puma, 6, withGain(JacobianTransposeOptions::Gain::kMatrix, 6, false));
  const Eigen::VectorXd q = (Eigen::VectorXd(6) << 0.3, -0.4, 0.2, 0.5, -0.6, 0.7).finished();
  const Target target = fkTarget(puma, "flange", q + Eigen::VectorXd::Constant(6, 0.01));
  model::Data data(puma);
  model::forwardKinematics(puma, data, q);
  Eigen::VectorXd e(6), dq(6);
  Eigen::MatrixXd j(6, 6);
  flange.evaluate(data, target, e, j);
  newton.step(flange, target, q, dq);
  const Eigen::VectorXd expected = j.fullPivLu().solve(e);
  EXPECT_LE((dq - expected).norm(), 1e-8 * expected.norm());
}

// Memo §7's claim for the matrix gain where the forward kinematics mixes metres and radians: on Puma pose targets
// from starts within 0.2 rad of an answer (bench_ik's matrix_gain/near, here 200 of them), one descent each, the
// median iterations to 1e-6 on the targets both gains reach fall by at least kFewerIterations with three
// directions (13.9x on the benchmark's 2,000); two directions are not enough for it.
TEST(JacobianTranspose, TheMatrixGainReachesPumaPosesInAtLeastTenTimesFewerIterations) {
  constexpr double kFewerIterations = 10;
  const Model model = Model::fromUrdfFile(robotPath("puma560.urdf"));
  PoseTask task(model, "flange");
  std::mt19937 rng(14);
  std::vector<std::pair<Target, Eigen::VectorXd>> problems;
  for (int i = 0; i < 200; ++i) {
    const Eigen::VectorXd answer = randomConfiguration(model, rng);
    const Eigen::VectorXd start =
        (answer + 0.2 * Eigen::VectorXd::Random(6)).cwiseMax(model.lowerLimits()).cwiseMin(model.upperLimits());
    problems.emplace_back(fkTarget(model, "flange", answer), start);
  }
  SolveOptions options;
  options.restarts = 0;
  options.max_iterations = 20000;
  options.time_budget_us = std::numeric_limits<double>::infinity();
  const auto iterations = [&](const std::string& name, int directions) {
    SolverSettings settings;
    settings.jacobian_transpose.directions = directions;
    auto solver = makeSolver(name, model, 6, settings);
    std::vector<int> counts;  // -1: not converged
    for (const auto& [target, start] : problems) {
      Eigen::VectorXd q = start;
      const SolveResult result = solver->solve(task, target, q, options);
      counts.push_back(result.status == Status::kConverged ? result.iterations : -1);
    }
    return counts;
  };
  const std::vector<int> scalar = iterations("jt", 1);
  const auto fewer = [&](int directions) {
    const std::vector<int> matrix = iterations("jt-matrix", directions);
    std::vector<double> theirs, ours;
    for (size_t i = 0; i < problems.size(); ++i) {
      if (scalar[i] < 0 || matrix[i] < 0) continue;
      theirs.push_back(scalar[i]);
      ours.push_back(matrix[i]);
    }
    EXPECT_GE(std::count_if(matrix.begin(), matrix.end(), [](int n) { return n >= 0; }),
              std::count_if(scalar.begin(), scalar.end(), [](int n) { return n >= 0; }))
        << directions << " directions converge on fewer targets than eq. 11";
    std::nth_element(theirs.begin(), theirs.begin() + theirs.size() / 2, theirs.end());
    std::nth_element(ours.begin(), ours.begin() + ours.size() / 2, ours.end());
    std::cout << directions << " directions: median " << ours[ours.size() / 2] << " iterations against eq. 11's "
              << theirs[theirs.size() / 2] << " on " << ours.size() << " targets\n";
    return theirs[theirs.size() / 2] / ours[ours.size() / 2];
  };
  EXPECT_GE(fewer(3), kFewerIterations);
  EXPECT_LT(fewer(2), kFewerIterations);
}

// The finger paper's singular starts on the Shadow index finger (limits ignored, as in the paper).
class FingerPaperStarts : public ::testing::TestWithParam<std::tuple<const char*, int>> {};

Eigen::Vector4d fingerStart(int which) { return which == 0 ? Eigen::Vector4d::Zero() : Eigen::Vector4d(-3, 0, 0, 0); }

TEST_P(FingerPaperStarts, JacobianTransposeBasedSolversConvergeFromTheSingularStarts) {
  const auto [name, which] = GetParam();
  const Model model = Model::fromUrdfFile(robotPath("shadow_index.urdf"));
  PositionTask task(model, "fftip");
  const Target target = fkTarget(model, "fftip", Eigen::Vector4d(0.2, -0.6, -0.8, -0.4));
  auto solver = makeSolver(name, model, 3);
  Eigen::VectorXd q = fingerStart(which);
  SolveOptions options;
  options.respect_position_limits = false;
  options.position_tolerance = 8e-5;  // the paper's ε = 0.08 mm
  options.max_iterations = 5000;
  options.time_budget_us = std::numeric_limits<double>::infinity();
  const SolveResult result = solver->solve(task, target, q, options);
  EXPECT_EQ(result.status, Status::kConverged)
      << name << " from start " << which << ": " << statusName(result.status) << " error " << result.position_error;
  EXPECT_LE(result.position_error, 8e-5);
}

INSTANTIATE_TEST_SUITE_P(Solvers, FingerPaperStarts,
                         ::testing::Combine(::testing::Values("jt", "jt-optimal", "jt-msdls", "switched", "msdls"),
                                            ::testing::Values(0, 1)));

// The finger paper's claim, measured: from q = (−3, 0, 0, 0) the plain (untruncated) pseudoinverse
// divides by the zero singular values of the outstretched finger and its joint values blow up, where the
// JT-based solvers converge (FingerPaperStarts). From q = 0 it converges in a few Newton steps, and
// with the usual truncation of tiny singular values it converges from both starts, to a q far outside
// the finger's joint ranges.
TEST(Pseudoinverse, UntruncatedPseudoinverseDivergesFromTheFingerPapersStart) {
  const Model model = Model::fromUrdfFile(robotPath("shadow_index.urdf"));
  PositionTask task(model, "fftip");
  const Target target = fkTarget(model, "fftip", Eigen::Vector4d(0.2, -0.6, -0.8, -0.4));
  PseudoinverseOptions untruncated;
  untruncated.singular_threshold = 0.0;
  Pseudoinverse pinv(model, 3, untruncated);
  SolveOptions options;
  options.respect_position_limits = false;
  options.position_tolerance = 8e-5;
  options.max_iterations = 5000;
  options.max_escapes = 0;
  options.restarts = 0;  // the one descent the paper describes
  Eigen::VectorXd q = fingerStart(1);
  const SolveResult result = pinv.solve(task, target, q, options);
  EXPECT_NE(result.status, Status::kConverged) << "error " << result.position_error;
  EXPECT_GT(q.cwiseAbs().maxCoeff(), 1e6) << q.transpose();
}

// Finger paper eq. 7: Δx_max = κ Δq_max / ‖q‖ · ‖x‖ with κ = σ_1 / σ_r over the nonzero singular values
// (r = rank J), clamped to Δx_allowable; evaluated every step, or once per descent (Algorithm 1 lines 1-5).
TEST(Msdls, OptimalIncrementIsEquation7OverTheNonzeroSingularValues) {
  const Eigen::VectorXd sigma = Eigen::Vector3d(2.0, 0.5, 0.0);  // rank 2: κ = 4, not infinite
  EXPECT_DOUBLE_EQ(optimalIncrement(sigma, 1e-12, 0.01, 2.0, 0.1, 1.0), 4 * 0.01 / 2.0 * 0.1);
  EXPECT_DOUBLE_EQ(optimalIncrement(sigma, 1e-12, 0.01, 2.0, 0.1, 1e-3), 1e-3);  // Δx_allowable wins
  EXPECT_DOUBLE_EQ(optimalIncrement(sigma, 1e-12, 0.01, 0.0, 0.1, 1e-3), 1e-3);  // ‖q‖ = 0: unbounded

  OptimalIncrement every(3, 4, 0.01, 1.0, IncrementEvaluation::kEveryIteration, 1e-12);
  OptimalIncrement once(3, 4, 0.01, 1.0, IncrementEvaluation::kOnce, 1e-12);
  EXPECT_DOUBLE_EQ(every.fromSingularValues(sigma, 2.0, 0.1), 0.002);
  EXPECT_DOUBLE_EQ(once.fromSingularValues(sigma, 2.0, 0.1), 0.002);
  EXPECT_DOUBLE_EQ(every.fromSingularValues(sigma, 1.0, 0.1), 0.004);  // ‖q‖ halved: twice the increment
  EXPECT_DOUBLE_EQ(once.fromSingularValues(sigma, 1.0, 0.1), 0.002);   // still the first step's
  once.reset();
  EXPECT_DOUBLE_EQ(once.fromSingularValues(sigma, 1.0, 0.1), 0.004);

  // From J: the same value, the SVD skipped only where κ = 1 already exceeds Δx_allowable.
  Eigen::MatrixXd j(3, 4);
  j << 0.1, 0.02, 0.0, 0.03, -0.05, 0.04, 0.01, 0.0, 0.0, 0.06, 0.02, 0.01;
  const Eigen::VectorXd values = Eigen::JacobiSVD<Eigen::MatrixXd>(j).singularValues();
  OptimalIncrement from_j(3, 4, 0.01, 1.0, IncrementEvaluation::kEveryIteration, 1e-12);
  EXPECT_DOUBLE_EQ(from_j.fromJacobian(j, 2.0, 0.1), values[0] / values[2] * 0.01 / 2.0 * 0.1);
  OptimalIncrement capped(3, 4, 0.01, 1e-4, IncrementEvaluation::kEveryIteration, 1e-12);
  EXPECT_DOUBLE_EQ(capped.fromJacobian(j, 2.0, 0.1), 1e-4);
}

// The solve of the finger paper's Figs. 2-3 (Δx_allowable = 1 mm, ε = 0.08 mm) on the singular arc, for a
// Δq_max and a reading of eq. 7: its iterations.
int arcIterations(const std::string& name, double max_joint_step, IncrementEvaluation evaluation,
                  const Eigen::Vector4d& start = Eigen::Vector4d(-3, 0, 0, 0)) {
  const Model model = Model::fromUrdfFile(robotPath("shadow_index.urdf"));
  PositionTask task(model, "fftip");
  SolverSettings settings;
  settings.setMaxStep(1e-3);
  settings.setMaxJointStep(max_joint_step);
  settings.setIncrementEvaluation(evaluation);
  auto solver = makeSolver(name, model, 3, settings);
  SolveOptions options;
  options.respect_position_limits = false;
  options.position_tolerance = 8e-5;
  options.max_iterations = 100000;
  options.restarts = 0;
  options.time_budget_us = std::numeric_limits<double>::infinity();
  options.stall_iterations = 0;
  Eigen::VectorXd q = start;
  const SolveResult result =
      solver->solve(task, fkTarget(model, "fftip", Eigen::Vector4d(-0.38467, 0, 0, 0)), q, options);
  EXPECT_EQ(result.status, Status::kConverged) << name << " " << max_joint_step;
  return result.iterations;
}

// With the default Δq_max = π/4 eq. 7 allows ≈ 28 mm and the 1 mm Δx_allowable decides (381 steps on the
// arc, both methods); with Δq_max = 0.01 rad eq. 7 limits the step and the count nears the paper's 700.
TEST(Msdls, Equation7LimitsTheStepOfBothFingerMethodsWithASmallMaxJointStep) {
  for (const char* name : {"msdls", "switched"}) {
    EXPECT_EQ(arcIterations(name, M_PI / 4, IncrementEvaluation::kEveryIteration), 381) << name;
    const int every = arcIterations(name, 0.01, IncrementEvaluation::kEveryIteration);
    EXPECT_GT(every, 600) << name;
    EXPECT_LT(every, 800) << name;
    // Once per descent: the start's Δx_max (the largest ‖q‖ of the arc, so the smallest increment) throughout.
    EXPECT_GT(arcIterations(name, 0.01, IncrementEvaluation::kOnce), every) << name;
  }
}

// Evaluated once, eq. 7 is evaluated again at every descent: a second solve from another start takes
// what a fresh solver takes, not the first solve's increment.
TEST(Msdls, EvaluatedOnceEquation7IsEvaluatedAgainForEachSolve) {
  for (const char* name : {"msdls", "jt-msdls", "switched"}) {
    const Model model = Model::fromUrdfFile(robotPath("shadow_index.urdf"));
    PositionTask task(model, "fftip");
    SolverSettings settings;
    settings.setMaxJointStep(0.01);
    settings.setIncrementEvaluation(IncrementEvaluation::kOnce);
    SolveOptions options;
    options.respect_position_limits = false;
    options.position_tolerance = 8e-5;
    options.max_iterations = 100000;
    options.restarts = 0;
    options.time_budget_us = std::numeric_limits<double>::infinity();
    const Target target = fkTarget(model, "fftip", Eigen::Vector4d(-0.38467, 0, 0, 0));
    auto used = makeSolver(name, model, 3, settings), fresh = makeSolver(name, model, 3, settings);
    Eigen::VectorXd q = Eigen::Vector4d(-3, 0, 0, 0);
    used->solve(task, target, q, options);
    q = Eigen::Vector4d(-1.5, 0, 0, 0);
    const int again = used->solve(task, target, q, options).iterations;
    q = Eigen::Vector4d(-1.5, 0, 0, 0);
    EXPECT_EQ(again, fresh->solve(task, target, q, options).iterations) << name;
  }
}

TEST(Solve, StuckCaseIsDetectedAndEscaped) {
  // The outstretched finger (q = 0) with the goal on its own axis: every joint moves the tip across the
  // axis, so K_E e ∈ Null(Jᵀ) and the Jacobian transpose gives q̇ = 0 while e ≠ 0 (memo §3).
  const Model model = Model::fromUrdfFile(robotPath("shadow_index.urdf"));
  PositionTask task(model, "fftip");
  const Target target = positionTarget(Eigen::Vector3d(0.07, 0, 0));
  JacobianTranspose jt(model, 3);
  SolveOptions options;
  options.respect_position_limits = false;
  options.position_tolerance = 1e-5;
  options.max_escapes = 0;
  options.restarts = 0;  // the escape, not a restart, is what is tested
  Eigen::VectorXd q = Eigen::Vector4d::Zero();
  EXPECT_EQ(jt.solve(task, target, q, options).status, Status::kStuck);
  options.max_escapes = 3;
  q.setZero();
  const SolveResult escaped = jt.solve(task, target, q, options);
  EXPECT_EQ(escaped.status, Status::kConverged) << statusName(escaped.status);
}

TEST(Solve, Puma6dRandomTargetsAreAllSolvedWithinTheJointLimitsFromThreeStarts) {
  const Model model = Model::fromUrdfFile(robotPath("puma560.urdf"));
  PoseTask task(model, "flange");
  DampedLeastSquares dls(model, 6);
  SolveOptions options;
  options.position_tolerance = 1e-5;
  options.orientation_tolerance = 1e-5;
  options.max_iterations = 100;
  options.restarts = 200;
  options.time_budget_us = std::numeric_limits<double>::infinity();  // a count of restarts, not wall time
  std::mt19937 rng(2000);
  const Eigen::VectorXd nominal = (Eigen::VectorXd(6) << 0, M_PI / 4, M_PI, 0, M_PI / 4, 0).finished();
  const Eigen::VectorXd nominal_clamped = nominal.cwiseMax(model.lowerLimits()).cwiseMin(model.upperLimits());
  int solved = 0, total = 0;
  for (int sample = 0; sample < 2000; ++sample) {
    const Target target = fkTarget(model, "flange", randomConfiguration(model, rng));
    for (int start = 0; start < 3; ++start) {
      Eigen::VectorXd q = start == 0   ? Eigen::VectorXd::Zero(6)
                          : start == 1 ? nominal_clamped
                                       : randomConfiguration(model, rng);
      options.seed = static_cast<std::uint64_t>(sample * 3 + start + 1);
      const SolveResult result = dls.solve(task, target, q, options);
      ++total;
      const bool ok = result.status == Status::kConverged && model.withinLimits(q) && result.position_error <= 1e-5 &&
                      result.orientation_error <= 1e-5;
      solved += ok;
    }
  }
  EXPECT_EQ(solved, total) << "solve rate " << 100.0 * solved / total << " %";
}

// The default call's outcome is converged unless its wall-time budget ran out, which on a busy machine a
// preemption alone can do: that case is not counted against the solver.
bool solvedOrOutOfTime(const SolveResult& result, const Model& model, const Eigen::VectorXd& q) {
  if (result.status == Status::kIterationLimit && result.time_us >= SolveOptions{}.time_budget_us) return true;
  return result.status == Status::kConverged && model.withinLimits(q) &&
         result.position_error <= SolveOptions{}.position_tolerance &&
         result.orientation_error <= SolveOptions{}.orientation_tolerance;
}

// What a user gets who passes nothing: solve(task, target, q) from q = 0 (the stretched, singular arm)
// solves every pose of a fixed random set within the joint limits and the default tolerance (1e-6). With
// one 1000-iteration descent and no restarts (the defaults before) 56 % of such poses were solved.
TEST(Solve, TheDefaultCallSolvesEveryRandomPumaPoseWithinTheLimits) {
  const Model model = Model::fromUrdfFile(robotPath("puma560.urdf"));
  PoseTask task(model, "flange");
  DampedLeastSquares dls(model, 6);
  std::mt19937 rng(16);
  int solved = 0;
  const int total = 200;
  for (int sample = 0; sample < total; ++sample) {
    const Target target = fkTarget(model, "flange", randomConfiguration(model, rng));
    Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
    const SolveResult result = dls.solve(task, target, q);
    const bool ok = solvedOrOutOfTime(result, model, q);
    EXPECT_TRUE(ok) << "target " << sample << ": " << statusName(result.status) << " |dp| " << result.position_error
                    << " angle " << result.orientation_error << " after " << result.restarts << " restarts";
    solved += ok;
  }
  EXPECT_EQ(solved, total);
}

// Restarts from the points of a Halton sequence over the joint box (shifted by the seed) instead of independent
// uniform draws, which clump and leave parts of the joint space unvisited for many restarts: on 2,000 random Puma
// poses from q = 0 the default call needs fewer restarts in all and far fewer for the hardest pose (counted
// without the wall-time budget, so that the counts do not depend on the machine's load). Independent draws:
// 1.96 restarts per pose, 224 for the hardest.
TEST(Solve, RestartsSpreadOverTheJointSpaceSoThatFewAreNeeded) {
  const Model model = Model::fromUrdfFile(robotPath("puma560.urdf"));
  PoseTask task(model, "flange");
  DampedLeastSquares dls(model, 6);
  SolveOptions options;
  options.time_budget_us = std::numeric_limits<double>::infinity();
  std::mt19937 rng(16);
  const int total = 2000;
  long long restarts = 0;
  int hardest = 0;
  for (int sample = 0; sample < total; ++sample) {
    const Target target = fkTarget(model, "flange", randomConfiguration(model, rng));
    Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
    const SolveResult result = dls.solve(task, target, q, options);
    ASSERT_EQ(result.status, Status::kConverged) << "target " << sample;
    ASSERT_TRUE(model.withinLimits(q)) << "target " << sample;
    restarts += result.restarts;
    hardest = std::max(hardest, result.restarts);
  }
  const double per_pose = static_cast<double>(restarts) / total;
  EXPECT_LE(per_pose, 1.8);
  EXPECT_LE(hardest, 100);
}

// A gripper finger: a 4 cm prismatic joint on the Puma's flange, the pose of its tip the goal (as on the Panda's and
// Baxter's fingers). A descent starts with the finger at its closed limit, and steps push it further closed about
// as often as open; clamped back every time, it crawled to the iteration cap while the arm moved as if the finger
// had gone (4 of 100 single descents solved; on the Panda the default call needed a median of 37 restarts). Held
// out of the step (Solver::holdJointsAtLimits), the arm does its share: 65 of 100.
TEST(Solve, AJointHeldAtItsLimitDoesNotStallTheDescent) {
  std::ifstream puma(robotPath("puma560.urdf"));
  std::string urdf((std::istreambuf_iterator<char>(puma)), std::istreambuf_iterator<char>());
  urdf.insert(urdf.rfind("</robot>"), R"(
  <joint name="finger_joint" type="prismatic">
    <parent link="flange"/><child link="finger"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.2"/>
  </joint>
  <link name="finger"/>
  <joint name="finger_tip_joint" type="fixed">
    <parent link="finger"/><child link="finger_tip"/><origin xyz="0 0 0.05"/>
  </joint>
  <link name="finger_tip"/>
)");
  const Model model = Model::fromUrdfString(urdf);
  PoseTask task(model, "finger_tip");
  DampedLeastSquares dls(model, 6);
  SolveOptions one_descent;
  one_descent.restarts = 0;
  one_descent.time_budget_us = std::numeric_limits<double>::infinity();
  std::mt19937 rng(25);
  int solved = 0;
  const int total = 100;
  for (int sample = 0; sample < total; ++sample) {
    const Target target = fkTarget(model, "finger_tip", randomConfiguration(model, rng));
    Eigen::VectorXd q = Eigen::VectorXd::Zero(model.nq());
    solved += dls.solve(task, target, q, one_descent).status == Status::kConverged && model.withinLimits(q);
  }
  std::cout << solved << " of " << total << " single descents solved\n";
  EXPECT_GE(solved, 50);
}

// Near-singular targets: the wrist nearly straight (q5 = −0.054, the case of issue 16, and 5e-4), where q4
// and q6 almost align. The default call solves every one, and a descent started 0.05 rad from the answer
// converges in a few iterations: the adaptive damping λ² = λ_min² + w‖e‖² vanishes with the error (with
// λ_min = 1e-3, the floor before, the q5 = 5e-4 targets took 15 iterations on average, up to the cap).
TEST(Solve, NearSingularWristTargetsConvergeInAFewIterations) {
  const Model model = Model::fromUrdfFile(robotPath("puma560.urdf"));
  PoseTask task(model, "flange");
  DampedLeastSquares dls(model, 6);
  std::mt19937 rng(54);
  for (const double q5 : {-0.054, 5e-4}) {
    int solved = 0, local_iterations = 0;
    const int total = 50;
    for (int sample = 0; sample < total; ++sample) {
      Eigen::VectorXd goal = randomConfiguration(model, rng);
      goal[4] = q5;
      const Target target = fkTarget(model, "flange", goal);
      Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
      solved += solvedOrOutOfTime(dls.solve(task, target, q), model, q);
      Eigen::VectorXd near = goal + 0.05 * Eigen::VectorXd::Ones(6);
      SolveOptions one_descent;
      one_descent.restarts = 0;
      one_descent.respect_position_limits = false;  // the start may lie just past a limit
      const SolveResult local = dls.solve(task, target, near, one_descent);
      EXPECT_EQ(local.status, Status::kConverged) << "q5 " << q5 << ", target " << sample;
      EXPECT_LE(local.iterations, 6) << "q5 " << q5 << ", target " << sample << ": " << statusName(local.status)
                                     << " |dp| " << local.position_error << " angle " << local.orientation_error;
      local_iterations += local.iterations;
    }
    EXPECT_EQ(solved, total) << "q5 " << q5;
    EXPECT_LE(local_iterations, 4 * total) << "q5 " << q5;
  }
}

TEST(Solve, UnreachableGoalReturnsAtOnceWithoutNaN) {
  const Model model = Model::fromUrdfFile(robotPath("puma560.urdf"));
  PositionTask task(model, "flange");
  for (const std::string& name : solverNames()) {
    auto solver = makeSolver(name, model, 3);
    Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
    const SolveResult result = solver->solve(task, positionTarget(Eigen::Vector3d(3, 0, 1)), q);
    EXPECT_EQ(result.status, Status::kUnreachable) << name;
    EXPECT_EQ(result.iterations, 0) << name;
    EXPECT_TRUE(q.allFinite()) << name;
    EXPECT_TRUE(std::isfinite(result.position_error)) << name;
    EXPECT_NE(result.message.find("beyond the chain's reach"), std::string::npos) << result.message;
  }
}

// The finger paper's goal lies on the outstretched finger's circle, exactly at the reach: the reach check
// tolerates the round-off of the goal's forward kinematics (1e-9 of the reach) and the solve's position
// tolerance, not a micrometre more.
TEST(Solve, GoalOnTheOutstretchedCircleIsWithinReachAndJustBeyondItIsNot) {
  const Model model = Model::fromUrdfFile(robotPath("shadow_index.urdf"));
  const PositionTask task(model, "fftip");
  std::string why;
  for (const double q1 : {-0.38467, -3.0, 0.1, 1.0}) {
    const Eigen::Vector3d on_circle = fkTarget(model, "fftip", Eigen::Vector4d(q1, 0, 0, 0)).pose.translation();
    EXPECT_TRUE(task.withinReach(positionTarget(on_circle), 0.0, why)) << q1 << ": " << why;
    EXPECT_TRUE(task.withinReach(positionTarget(on_circle * (1 + 1e-12)), 0.0, why)) << q1 << ": " << why;
    EXPECT_FALSE(task.withinReach(positionTarget(on_circle * (1 + 1e-6)), 0.0, why)) << q1;
    EXPECT_NE(why.find("beyond the chain's reach"), std::string::npos) << why;
    // Within the solve's tolerance of the reach: a goal rounded to whole micrometres (docs/figures.md's).
    EXPECT_TRUE(task.withinReach(positionTarget(on_circle * (1 + 1e-6)), 1e-6, why)) << q1 << ": " << why;
    EXPECT_FALSE(task.withinReach(positionTarget(on_circle * (1 + 1e-3)), 1e-6, why)) << q1;
  }
}

TEST(Solve, GoalInsideTheReachSphereButOutsideTheWorkspaceEndsInBoundedTime) {
  // Just inside the Puma's reach bound but not reachable with the joint limits: the solve must end,
  // with the best q it found, no NaN.
  const Model model = Model::fromUrdfFile(robotPath("puma560.urdf"));
  PoseTask task(model, "flange");
  Target target = positionTarget(Eigen::Vector3d(0, 0, -0.2));  // under the pedestal
  for (const std::string& name : solverNames()) {
    auto solver = makeSolver(name, model, 6);
    Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
    SolveOptions options;
    options.max_iterations = 300;
    options.restarts = 3;
    const SolveResult result = solver->solve(task, target, q, options);
    EXPECT_NE(result.status, Status::kConverged) << name;
    EXPECT_TRUE(q.allFinite() && model.withinLimits(q)) << name;
    EXPECT_LE(result.iterations, 4 * 300) << name;
  }
}

TEST(Solve, InvalidInputIsReportedNotThrown) {
  const Model model = Model::fromUrdfFile(robotPath("puma560.urdf"));
  PositionTask task(model, "flange");
  DampedLeastSquares dls(model, 3);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  q[2] = std::nan("");
  EXPECT_EQ(dls.solve(task, positionTarget(Eigen::Vector3d(0.5, 0, 1)), q).status, Status::kInvalidInput);
  Eigen::VectorXd short_q = Eigen::VectorXd::Zero(5);
  EXPECT_EQ(dls.solve(task, positionTarget(Eigen::Vector3d(0.5, 0, 1)), short_q).status, Status::kInvalidInput);
  q.setZero();
  EXPECT_EQ(dls.solve(task, positionTarget(Eigen::Vector3d(NAN, 0, 1)), q).status, Status::kInvalidInput);
  DampedLeastSquares six(model, 6);
  EXPECT_EQ(six.solve(task, positionTarget(Eigen::Vector3d(0.5, 0, 1)), q).status, Status::kInvalidInput);
}

TEST(Solve, EverySolverReachesAPumaPositionGoalWithinTheLimits) {
  const Model model = Model::fromUrdfFile(robotPath("puma560.urdf"));
  PositionTask task(model, "flange");
  std::mt19937 rng(3);
  const Target target = fkTarget(model, "flange", randomConfiguration(model, rng));
  for (const std::string& name : solverNames()) {
    auto solver = makeSolver(name, model, 3);
    Eigen::VectorXd q = (Eigen::VectorXd(6) << 0, 0.5, -0.5, 0, 0.5, 0).finished();
    SolveOptions options;
    options.position_tolerance = 1e-4;
    options.max_iterations = 20000;
    options.restarts = 5;
    options.time_budget_us = std::numeric_limits<double>::infinity();
    const SolveResult result = solver->solve(task, target, q, options);
    EXPECT_EQ(result.status, Status::kConverged)
        << name << ": " << statusName(result.status) << " error " << result.position_error;
    EXPECT_TRUE(model.withinLimits(q)) << name;
  }
}

TEST(Solve, StepsAndSolvesAllocateNothing) {
  const Model model = Model::fromUrdfFile(robotPath("puma560_salisbury.urdf"));
  PoseTask task(model, "f1_tip");
  std::mt19937 rng(9);
  const Target target = fkTarget(model, "f1_tip", randomConfiguration(model, rng));
  for (const std::string& name : solverNames()) {
    auto solver = makeSolver(name, model, 6);
    Eigen::VectorXd q = randomConfiguration(model, rng);
    Eigen::VectorXd dq(model.nq());
    SolveOptions options;
    options.max_iterations = 50;
    solver->solve(task, target, q, options);  // warm up
    const std::size_t before = test::allocationCount();
    solver->step(task, target, q, dq);
    solver->solve(task, target, q, options);
    EXPECT_EQ(test::allocationCount() - before, 0u) << name;
  }
}

}  // namespace
}  // namespace handarm::ik
