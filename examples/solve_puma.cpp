// Loads a URDF (the Puma 560 of configs/robots/ by default), moves its flange 5 cm along x from the
// zero configuration and solves that pose with damped least squares; prints the joints and the error.
//   solve_puma [ROBOT.urdf]
#include <iostream>

#include "handarm/ik/solver_factory.hpp"
#include "handarm/ik/task.hpp"
#include "handarm/model/kinematics.hpp"

int main(int argc, char** argv) {
  using namespace handarm;
  const std::string path = argc > 1 ? argv[1] : "puma560.urdf";
  try {
    const model::Model model = model::Model::fromUrdfFile(path);
    model::Data data(model);
    Eigen::VectorXd q = Eigen::VectorXd::Zero(model.nq());
    const int flange = model.frameIndex("flange");
    model::forwardKinematics(model, data, q);
    const ik::PoseTask task(model, "flange");
    ik::Target target;
    target.pose = data.oMf[flange];
    target.pose.translation().x() += 0.05;
    const auto solver = ik::makeSolver("dls", model, task.dimension());
    const ik::SolveResult result = solver->solve(task, target, q);
    std::cout << model.nq() << " joints: " << ik::statusName(result.status) << " after " << result.iterations
              << " iterations, position error " << result.position_error << " m\nq = " << q.transpose() << '\n';
    return result.status == ik::Status::kConverged ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "solve_puma: " << e.what() << '\n';
    return 2;
  }
}
