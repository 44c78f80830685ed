// `import handarm`: the robot model, forward kinematics, Jacobians and every IK solver of both papers from
// Python, on the same C++ objects the CLI uses (the package's __init__.py re-exports this module, _handarm).
// numpy in and out: configurations are float64 vectors, poses 4 x 4 homogeneous matrices, Jacobians
// 6 x nq (linear rows first, base frame, as model::frameJacobian). Solves and batches release the GIL.
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "handarm/config/robot_config.hpp"
#include "handarm/ik/solver_factory.hpp"
#include "handarm/ik/task.hpp"
#include "handarm/model/kinematics.hpp"
#include "handarm/model/model.hpp"

namespace py = pybind11;

namespace handarm::python {
namespace {

using RowMatrix4d = Eigen::Matrix<double, 4, 4, Eigen::RowMajor>;

// A model with the kinematics workspace of its Python object (one per object: not shared between threads).
struct Robot {
  explicit Robot(model::Model built) : model(std::move(built)), data(model), jacobian(6, model.nq()) {}
  model::Model model;
  model::Data data;
  model::Matrix6Xd jacobian;  // where a Jacobian bound for an out= array that is not column-major is computed
};

// fk, jacobian and fk_jacobian take q as a numpy array viewed in place and write their numpy results in place
// (pybind11's Eigen casters convert through numpy calls of their own, and an Eigen return value is handed over
// in a capsule of its own allocation), into new arrays or the caller's `out`; the point defaults to None, not to
// an array converted on every call; a frame is a name or the index Model.frame_index gave. Per call from Python
// that is most of the cost (bench/python_peers.py).
using Configuration = py::array_t<double, py::array::c_style | py::array::forcecast>;

Eigen::Map<const Eigen::VectorXd> vectorOf(const Configuration& q) {
  if (q.ndim() != 1) {
    throw py::value_error("q: expected a vector of joint values, got an array of " + std::to_string(q.ndim()) +
                          " dimensions");
  }
  return {q.data(), q.shape(0)};
}

// A frame name, or an index as Model.frame_index gives it (resolved once, outside a loop).
int frameOf(const Robot& robot, py::handle frame) {
  if (PyLong_Check(frame.ptr()) && !PyBool_Check(frame.ptr())) {
    const long long index = PyLong_AsLongLong(frame.ptr());
    if (index == -1 && PyErr_Occurred()) throw py::error_already_set();
    if (index < 0 || index >= robot.model.nframes()) {
      throw model::ModelError(model::ModelError::Code::kUnknownFrame,
                              robot.model.source() + ": frame index " + std::to_string(index) + " is out of range (" +
                                  std::to_string(robot.model.nframes()) + " frames: 0 to " +
                                  std::to_string(robot.model.nframes() - 1) + ")");
    }
    return static_cast<int>(index);
  }
  if (PyUnicode_Check(frame.ptr())) {
    Py_ssize_t size = 0;
    const char* name = PyUnicode_AsUTF8AndSize(frame.ptr(), &size);
    if (name == nullptr) throw py::error_already_set();
    return robot.model.frameIndex(std::string(name, static_cast<size_t>(size)));
  }
  throw py::type_error("frame: expected a frame name (str) or index (int, from Model.frame_index), got " +
                       std::string(py::str(py::type::handle_of(frame).attr("__name__"))));
}

// A caller's array that a result of `rows` x `cols` is written into: float64, C- or Fortran-contiguous, aligned and
// writeable. Wrong type or dtype: TypeError; wrong shape or layout: ValueError.
py::array outputArray(py::handle out, py::ssize_t rows, py::ssize_t cols, const char* name) {
  const auto refused = [&](const std::string& got) {
    return std::string(name) + ": expected a writeable, C- or Fortran-contiguous float64 array of shape (" +
           std::to_string(rows) + ", " + std::to_string(cols) + "), got " + got;
  };
  if (!py::isinstance<py::array>(out)) {
    throw py::type_error(refused("a " + std::string(py::str(py::type::handle_of(out).attr("__name__")))));
  }
  auto array = py::reinterpret_borrow<py::array>(out);
  if (!py::array_t<double>::check_(array))
    throw py::type_error(refused("dtype " + std::string(py::str(array.dtype()))));
  if (array.ndim() != 2 || array.shape(0) != rows || array.shape(1) != cols) {
    std::string shape;
    for (py::ssize_t d = 0; d < array.ndim(); ++d) shape += (d ? ", " : "") + std::to_string(array.shape(d));
    throw py::value_error(refused("shape (" + shape + (array.ndim() == 1 ? ",)" : ")")));
  }
  if (!py::detail::check_flags(array.ptr(), py::detail::npy_api::NPY_ARRAY_C_CONTIGUOUS_) &&
      !py::detail::check_flags(array.ptr(), py::detail::npy_api::NPY_ARRAY_F_CONTIGUOUS_)) {
    throw py::value_error(refused("a non-contiguous array"));
  }
  if (!py::detail::check_flags(array.ptr(), py::detail::npy_api::NPY_ARRAY_ALIGNED_)) {
    throw py::value_error(refused("an unaligned array"));
  }
  if (!array.writeable()) throw py::value_error(refused("a read-only array"));
  return array;
}

// An output array as an Eigen matrix, whatever its (contiguous) layout.
template <int Rows>
Eigen::Map<Eigen::Matrix<double, Rows, Eigen::Dynamic>, Eigen::Unaligned, Eigen::Stride<Eigen::Dynamic, Eigen::Dynamic>>
matrixOf(py::array& array) {
  constexpr auto size = static_cast<py::ssize_t>(sizeof(double));
  return {static_cast<double*>(array.mutable_data()), Rows, array.shape(1),
          Eigen::Stride<Eigen::Dynamic, Eigen::Dynamic>(array.strides(1) / size, array.strides(0) / size)};
}

// `out` or a new C-order 4 x 4 array; the frame's pose from the last forward kinematics written into it.
py::array writePose(const Robot& robot, int frame, py::handle out) {
  if (out.is_none()) {
    py::array_t<double> pose({4, 4});
    Eigen::Map<RowMatrix4d>(pose.mutable_data()) = robot.data.oMf[static_cast<size_t>(frame)].matrix();
    return std::move(pose);
  }
  py::array pose = outputArray(out, 4, 4, "out (T)");
  matrixOf<4>(pose) = robot.data.oMf[static_cast<size_t>(frame)].matrix();
  return pose;
}

// `out` or a new Fortran-order 6 x nq array; the point's Jacobian at the last forward kinematics written into it.
py::array writeJacobian(Robot& robot, int frame, const std::optional<Eigen::Vector3d>& point, py::handle out) {
  const int nq = robot.model.nq();
  const Eigen::Vector3d at = point.value_or(Eigen::Vector3d::Zero());
  py::array jacobian =
      out.is_none() ? py::array(py::array_t<double, py::array::f_style>({6, nq})) : outputArray(out, 6, nq, "out (J)");
  if (py::detail::check_flags(jacobian.ptr(), py::detail::npy_api::NPY_ARRAY_F_CONTIGUOUS_)) {
    Eigen::Map<model::Matrix6Xd> j(static_cast<double*>(jacobian.mutable_data()), 6, nq);
    model::frameJacobian(robot.model, robot.data, frame, at, j);
  } else {
    model::frameJacobian(robot.model, robot.data, frame, at, robot.jacobian);
    matrixOf<6>(jacobian) = robot.jacobian;
  }
  return jacobian;
}

py::array fk(Robot& robot, const Configuration& q, py::handle frame, py::handle out) {
  const int index = frameOf(robot, frame);
  model::forwardKinematics(robot.model, robot.data, vectorOf(q), index);
  return writePose(robot, index, out);
}

py::array jacobian(Robot& robot, const Configuration& q, py::handle frame, const std::optional<Eigen::Vector3d>& point,
                   py::handle out) {
  const int index = frameOf(robot, frame);
  model::forwardKinematics(robot.model, robot.data, vectorOf(q), index);
  return writeJacobian(robot, index, point, out);
}

// The pose and the Jacobian of one frame at one q, for one forward kinematics and one call from Python.
py::tuple fkJacobian(Robot& robot, const Configuration& q, py::handle frame,
                     const std::optional<Eigen::Vector3d>& point, py::handle out) {
  const int index = frameOf(robot, frame);
  if (!out.is_none() && !(PyTuple_Check(out.ptr()) && PyTuple_GET_SIZE(out.ptr()) == 2)) {
    throw py::type_error("out: expected a tuple (T, J) of a 4 x 4 and a 6 x nq float64 array");
  }
  model::forwardKinematics(robot.model, robot.data, vectorOf(q), index);
  if (out.is_none()) return py::make_tuple(writePose(robot, index, out), writeJacobian(robot, index, point, out));
  writePose(robot, index, PyTuple_GET_ITEM(out.ptr(), 0));
  writeJacobian(robot, index, point, PyTuple_GET_ITEM(out.ptr(), 1));
  return py::reinterpret_borrow<py::tuple>(out);
}

// Every option of a solve, with the C++ API's names and defaults (ik::SolveOptions, ik::SolverSettings).
struct IkOptions {
  std::string solver = "dls";
  bool position_only = false;
  ik::SolveOptions solve;
  std::optional<double> max_step;         // Δx_max of the solvers that clamp the task error (m)
  std::optional<double> switch_distance;  // the switched solver's switch (m)
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
};

struct IkResult {
  std::string status;
  Eigen::VectorXd q;
  int iterations = 0;
  int restarts = 0;
  double position_error = 0;
  double orientation_error = 0;
  double time_us = 0;
  std::string message;
};

double positive(const std::optional<double>& value, const char* name) {
  if (value && !(std::isfinite(*value) && *value > 0)) {
    throw py::value_error(std::string(name) + " is " + std::to_string(*value) + "; it must be a positive number");
  }
  return value.value_or(0);
}

// One solver and task for a robot, a frame and options: what ik() and ik_batch() run.
class IkProblem {
 public:
  IkProblem(const Robot& robot, const std::string& frame, const IkOptions& options, bool pose)
      : options_(options), pose_(pose && !options.position_only) {
    ik::SolverSettings settings;
    if (options.max_step) settings.setMaxStep(positive(options.max_step, "max_step"));
    if (options.switch_distance)
      settings.switched.switch_distance = positive(options.switch_distance, "switch_distance");
    if (pose_) {
      task_ = std::make_unique<ik::PoseTask>(robot.model, frame, options.point);
    } else {
      task_ = std::make_unique<ik::PositionTask>(robot.model, frame, options.point);
    }
    solver_ = ik::makeSolver(options.solver, robot.model, task_->dimension(), settings);
  }

  // target: a 4 x 4 pose (its position alone for a position task) or a 3-vector position.
  IkResult solve(const Eigen::Ref<const Eigen::MatrixXd>& target, Eigen::VectorXd q) const {
    ik::Target goal;
    goal.pose.matrix() = target.rows() == 4 ? Eigen::Matrix4d(target) : Eigen::Matrix4d::Identity();
    if (target.rows() == 3) goal.pose.translation() = target.col(0);
    const ik::SolveResult result = solver_->solve(*task_, goal, q, options_.solve);
    return {ik::statusName(result.status),
            q,
            result.iterations,
            result.restarts,
            result.position_error,
            result.orientation_error,
            result.time_us,
            result.message};
  }

 private:
  IkOptions options_;
  bool pose_;
  std::unique_ptr<ik::Task> task_;
  std::unique_ptr<ik::Solver> solver_;
};

// A 4 x 4 pose or a 3-vector position, checked: a rotation that is not one is refused, not solved for.
Eigen::MatrixXd checkedTarget(const Eigen::Ref<const Eigen::MatrixXd>& target, const char* where) {
  const bool pose = target.rows() == 4 && target.cols() == 4;
  const bool position = (target.rows() == 3 && target.cols() == 1) || (target.rows() == 1 && target.cols() == 3);
  if (!pose && !position) {
    throw py::value_error(std::string(where) + ": expected a 4 x 4 pose or a position of 3, got shape (" +
                          std::to_string(target.rows()) + ", " + std::to_string(target.cols()) + ")");
  }
  if (!target.allFinite()) throw py::value_error(std::string(where) + ": not finite (NaN or inf)");
  if (position) return target.rows() == 1 ? Eigen::MatrixXd(target.transpose()) : Eigen::MatrixXd(target);
  const Eigen::Matrix3d rotation = target.topLeftCorner<3, 3>();
  if ((rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).norm() > 1e-6 || rotation.determinant() < 0 ||
      (target.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 0) {
    throw py::value_error(std::string(where) + ": not a homogeneous transform (rotation not orthonormal, or last row " +
                          "not 0 0 0 1)");
  }
  return target;
}

IkOptions ikOptions(const std::string& solver, bool position_only, const std::optional<double>& max_step,
                    const std::optional<double>& switch_distance, const Eigen::Vector3d& point,
                    const py::kwargs& solve_options) {
  IkOptions options;
  options.solver = solver;
  options.position_only = position_only;
  options.max_step = max_step;
  options.switch_distance = switch_distance;
  options.point = point;
  ik::SolveOptions& o = options.solve;
  for (const auto& [key, value] : solve_options) {
    const std::string name = py::str(key);
    if (name == "position_tolerance")
      o.position_tolerance = value.cast<double>();
    else if (name == "orientation_tolerance")
      o.orientation_tolerance = value.cast<double>();
    else if (name == "max_iterations")
      o.max_iterations = value.cast<int>();
    else if (name == "respect_position_limits")
      o.respect_position_limits = value.cast<bool>();
    else if (name == "max_backtracks")
      o.max_backtracks = value.cast<int>();
    else if (name == "stuck_step")
      o.stuck_step = value.cast<double>();
    else if (name == "escape_perturbation")
      o.escape_perturbation = value.cast<double>();
    else if (name == "max_escapes")
      o.max_escapes = value.cast<int>();
    else if (name == "stall_decrease")
      o.stall_decrease = value.cast<double>();
    else if (name == "stall_iterations")
      o.stall_iterations = value.cast<int>();
    else if (name == "restarts")
      o.restarts = value.cast<int>();
    else if (name == "time_budget_us")
      o.time_budget_us = value.cast<double>();
    else if (name == "seed")
      o.seed = value.cast<std::uint64_t>();
    else
      throw py::type_error("ik: unknown option '" + name + "'");
  }
  return options;
}

Eigen::VectorXd seedOf(const Robot& robot, const std::optional<Eigen::VectorXd>& q0, const char* where) {
  Eigen::VectorXd q = q0 ? *q0 : Eigen::VectorXd::Zero(robot.model.nq());
  robot.model.checkConfiguration(q, where);
  return q;
}

}  // namespace
}  // namespace handarm::python

PYBIND11_MODULE(_handarm, module) {
  using namespace handarm;
  using namespace handarm::python;
  module.doc() = "handarm: kinematics and the IK solvers of Melchiorri & Salisbury (AI Memo 1261) and Bensalah et al.";
  py::register_exception<model::ModelError>(module, "ModelError", PyExc_ValueError);
  py::register_exception<config::ConfigError>(module, "ConfigError", PyExc_ValueError);
  py::register_exception<std::invalid_argument>(module, "InvalidArgument", PyExc_ValueError);

  py::class_<Robot, std::shared_ptr<Robot>>(module, "Model", "A robot: joints, limits, frames and groups, from a URDF.")
      .def_static(
          "from_urdf", [](const std::string& path) { return std::make_shared<Robot>(config::loadRobotOrUrdf(path)); },
          py::arg("path"), "A URDF file, or a robot description (.yaml: a URDF and its joint groups).")
      .def_static(
          "from_urdf_string",
          [](const std::string& xml) { return std::make_shared<Robot>(model::Model::fromUrdfString(xml)); },
          py::arg("xml"), "A URDF document.")
      .def_property_readonly("name", [](const Robot& r) { return r.model.name(); })
      .def_property_readonly(
          "nq", [](const Robot& r) { return r.model.nq(); }, "The number of moving joints.")
      .def_property_readonly(
          "joint_names",
          [](const Robot& r) {
            std::vector<std::string> names;
            for (int j = 0; j < r.model.nq(); ++j) names.push_back(r.model.jointName(j));
            return names;
          },
          "The moving joints in q's order.")
      .def_property_readonly(
          "frame_names",
          [](const Robot& r) {
            std::vector<std::string> names;
            for (int f = 0; f < r.model.nframes(); ++f) names.push_back(r.model.frame(f).name);
            return names;
          },
          "One frame per link, parents first.")
      .def_property_readonly(
          "groups", [](const Robot& r) { return r.model.groups(); }, "Named joint groups: q indices.")
      .def_property_readonly(
          "lower", [](const Robot& r) { return r.model.lowerLimits(); }, "Lower joint limits.")
      .def_property_readonly(
          "upper", [](const Robot& r) { return r.model.upperLimits(); }, "Upper joint limits.")
      .def(
          "frame_index", [](const Robot& r, const std::string& name) { return r.model.frameIndex(name); },
          py::arg("name"),
          "The index of a frame (in frame_names), which fk, jacobian and fk_jacobian take in place of its name\n"
          "without looking the name up on every call. Unknown name: ModelError.")
      .def("fk", &fk, py::arg("q"), py::arg("frame"), py::arg("out") = py::none(),
           "The frame's pose in the base frame at q: a 4 x 4 matrix.\n"
           "frame: a name or a frame_index. out: a 4 x 4 float64 array (C or Fortran order) written and returned\n"
           "instead of a new one.")
      .def("jacobian", &jacobian, py::arg("q"), py::arg("frame"), py::arg("point") = py::none(),
           py::arg("out") = py::none(),
           "The geometric Jacobian (6 x nq, linear rows first, base frame) of `point` fixed in `frame`.\n"
           "frame: a name or a frame_index. out: a 6 x nq float64 array written and returned instead of a new one.")
      .def("fk_jacobian", &fkJacobian, py::arg("q"), py::arg("frame"), py::arg("point") = py::none(),
           py::arg("out") = py::none(),
           "(T, J): fk(q, frame) and jacobian(q, frame, point) from one forward kinematics, in one call.\n"
           "frame: a name or, faster, a frame_index. out: a tuple (T, J) of a 4 x 4 and a 6 x nq float64 array\n"
           "(C or Fortran order, contiguous, writeable) that is written and returned, so that a loop allocates\n"
           "nothing:\n"
           "    frame = robot.frame_index('link6'); out = (np.empty((4, 4)), np.empty((6, robot.nq)))\n"
           "    for q in qs: T, J = robot.fk_jacobian(q, frame, out=out)\n"
           "Errors: ModelError (unknown frame or index, q of the wrong size or not finite), ValueError (q not a\n"
           "vector; out of the wrong shape, not contiguous or read-only), TypeError (out not a tuple of float64\n"
           "arrays, frame neither str nor int).");

  py::class_<IkResult>(module, "IkResult", "The outcome of one solve.")
      .def_readonly("status", &IkResult::status, "converged, iteration_limit, stuck, unreachable or invalid_input")
      .def_readonly("q", &IkResult::q)
      .def_readonly("iterations", &IkResult::iterations)
      .def_readonly("restarts", &IkResult::restarts)
      .def_readonly("position_error", &IkResult::position_error, "m")
      .def_readonly("orientation_error", &IkResult::orientation_error, "rad")
      .def_readonly("time_us", &IkResult::time_us)
      .def_readonly("message", &IkResult::message)
      .def("__repr__", [](const IkResult& r) {
        return "IkResult(status='" + r.status + "', iterations=" + std::to_string(r.iterations) +
               ", position_error=" + std::to_string(r.position_error) + ")";
      });

  module.def("solvers", &ik::solverNames, "The solvers' names, as handarm-kin --solver takes them.");

  module.def(
      "ik",
      [](const std::shared_ptr<Robot>& robot, const std::string& frame, const Eigen::MatrixXd& target,
         const std::string& solver, const std::optional<Eigen::VectorXd>& q0, bool position_only,
         std::optional<double> max_step, std::optional<double> switch_distance, const Eigen::Vector3d& point,
         const py::kwargs& options) {
        const Eigen::MatrixXd goal = checkedTarget(target, "target");
        const IkProblem problem(*robot, frame,
                                ikOptions(solver, position_only, max_step, switch_distance, point, options),
                                goal.rows() == 4);
        Eigen::VectorXd q = seedOf(*robot, q0, "q0");
        py::gil_scoped_release release;
        return problem.solve(goal, std::move(q));
      },
      py::arg("robot"), py::arg("frame"), py::arg("target"), py::arg("solver") = "dls", py::arg("q0") = py::none(),
      py::arg("position_only") = false, py::arg("max_step") = py::none(), py::arg("switch_distance") = py::none(),
      py::arg("point") = Eigen::Vector3d::Zero(),
      "Solves for `frame` (its `point`) to reach `target` (4 x 4 pose, or a position of 3) from q0 (default zeros).\n"
      "Options as ik::SolveOptions: position_tolerance, orientation_tolerance, max_iterations,\n"
      "respect_position_limits, max_backtracks, stuck_step, escape_perturbation, max_escapes, stall_decrease,\n"
      "stall_iterations, restarts, time_budget_us, seed.");

  module.def(
      "ik_batch",
      [](const std::shared_ptr<Robot>& robot, const std::string& frame, const py::array_t<double>& targets,
         const std::optional<Eigen::MatrixXd>& seeds, const std::string& solver, bool position_only,
         std::optional<double> max_step, std::optional<double> switch_distance, const Eigen::Vector3d& point,
         const py::kwargs& options) {
        const bool pose = targets.ndim() == 3 && targets.shape(1) == 4 && targets.shape(2) == 4;
        if (!pose && !(targets.ndim() == 2 && targets.shape(1) == 3)) {
          throw py::value_error("targets: expected shape (N, 4, 4) or (N, 3)");
        }
        const py::ssize_t n = targets.shape(0);
        const int nq = robot->model.nq();
        if (seeds && (seeds->rows() != n || seeds->cols() != nq)) {
          throw py::value_error("seeds: expected shape (" + std::to_string(n) + ", " + std::to_string(nq) + "), got (" +
                                std::to_string(seeds->rows()) + ", " + std::to_string(seeds->cols()) + ")");
        }
        std::vector<Eigen::MatrixXd> goals;
        goals.reserve(static_cast<size_t>(n));
        const auto view = targets.unchecked();
        for (py::ssize_t i = 0; i < n; ++i) {
          Eigen::MatrixXd goal(pose ? 4 : 3, pose ? 4 : 1);
          for (Eigen::Index r = 0; r < goal.rows(); ++r) {
            for (Eigen::Index c = 0; c < goal.cols(); ++c) {
              goal(r, c) = pose ? view.data(i, r, c)[0] : view.data(i, r)[0];
            }
          }
          goals.push_back(checkedTarget(goal, ("targets[" + std::to_string(i) + "]").c_str()));
        }
        const IkProblem problem(*robot, frame,
                                ikOptions(solver, position_only, max_step, switch_distance, point, options), pose);
        Eigen::MatrixXd q(n, nq);
        Eigen::VectorXd position_error(n), orientation_error(n), time_us(n);
        Eigen::VectorXi iterations(n);
        std::vector<std::string> status(static_cast<size_t>(n));
        for (py::ssize_t i = 0; i < n; ++i) {
          q.row(i) = seeds ? Eigen::VectorXd(seeds->row(i).transpose()) : Eigen::VectorXd::Zero(nq);
          robot->model.checkConfiguration(q.row(i).transpose(), ("seeds[" + std::to_string(i) + "]").c_str());
        }
        {
          py::gil_scoped_release release;
          for (py::ssize_t i = 0; i < n; ++i) {
            const IkResult result = problem.solve(goals[static_cast<size_t>(i)], q.row(i).transpose());
            q.row(i) = result.q.transpose();
            status[static_cast<size_t>(i)] = result.status;
            iterations[i] = result.iterations;
            position_error[i] = result.position_error;
            orientation_error[i] = result.orientation_error;
            time_us[i] = result.time_us;
          }
        }
        py::dict result;
        result["status"] = status;
        result["q"] = q;
        result["iterations"] = iterations;
        result["position_error"] = position_error;
        result["orientation_error"] = orientation_error;
        result["time_us"] = time_us;
        return result;
      },
      py::arg("robot"), py::arg("frame"), py::arg("targets"), py::arg("seeds") = py::none(), py::arg("solver") = "dls",
      py::arg("position_only") = false, py::arg("max_step") = py::none(), py::arg("switch_distance") = py::none(),
      py::arg("point") = Eigen::Vector3d::Zero(),
      "ik() for N targets ((N, 4, 4) poses or (N, 3) positions) in one call, without Python in the loop.\n"
      "Returns a dict of arrays: status (list), q (N x nq), iterations, position_error, orientation_error, time_us.");

  bindController(module);
  bindRuns(module);
}
