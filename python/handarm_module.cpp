// `import handarm`: the robot model, forward kinematics, Jacobians and every IK solver of both papers from
// Python, on the same C++ objects the CLI uses (the package's __init__.py re-exports this module, _handarm).
// numpy in and out: configurations are float64 vectors, poses 4 x 4 homogeneous matrices, Jacobians
// 6 x nq (linear rows first, base frame, as model::frameJacobian). Solves and batches release the GIL.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "handarm/config/robot_config.hpp"
#include "handarm/ik/solver_factory.hpp"
#include "handarm/ik/task.hpp"
#include "handarm/model/chain_values.hpp"
#include "handarm/model/compose.hpp"
#include "handarm/model/kinematics.hpp"
#include "handarm/model/model.hpp"

namespace py = pybind11;

namespace handarm::python {
namespace {

using RowMatrix4d = Eigen::Matrix<double, 4, 4, Eigen::RowMajor>;

class IkProblem;

// A model with the kinematics workspace of its Python object (one per object: not shared between threads).
struct Robot {
  explicit Robot(model::Model built) : model(std::move(built)), data(model), jacobian(6, model.nq()) {}
  ~Robot();
  model::Model model;
  model::Data data;
  model::Matrix6Xd jacobian;  // where a Jacobian bound for an out= array that is not column-major is computed
  // ik()'s last task and solver, for the next call that asks for the same ones: building them costs more than a
  // solve from a close seed. One solve at a time uses them (it runs without the GIL); another builds its own.
  std::mutex ik_mutex;
  std::unique_ptr<IkProblem> ik_problem;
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

std::string typeNameOf(py::handle value) { return py::str(py::type::handle_of(value).attr("__name__")); }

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
                       typeNameOf(frame));
}

// A caller's array that a result of `rows` x `cols` is written into: float64, C- or Fortran-contiguous, aligned and
// writeable. Wrong type or dtype: TypeError; wrong shape or layout: ValueError.
py::array outputArray(py::handle out, py::ssize_t rows, py::ssize_t cols, const char* name) {
  const auto refused = [&](const std::string& got) {
    return std::string(name) + ": expected a writeable, C- or Fortran-contiguous float64 array of shape (" +
           std::to_string(rows) + ", " + std::to_string(cols) + "), got " + got;
  };
  if (!py::isinstance<py::array>(out)) {
    throw py::type_error(refused("a " + typeNameOf(out)));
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

// Model.fk_jacobian as a METH_FASTCALL method of its own, without pybind11's dispatcher, which took about
// a third of a call, more with a keyword argument (out=, as a loop passes it; the times: docs/benchmarks.md).
// The arguments are fkJacobian's, parsed as Python parses a def's; exceptions are translated as pybind11
// translates them.
// A METH_FASTCALL | METH_KEYWORDS call's arguments into `values` (holding the defaults; the first `required`
// null), parsed as Python parses a def's: TypeError for too many, unknown, repeated or missing ones.
template <size_t N>
void parseFastcall(const char* function, const char* const (&names)[N], size_t required, PyObject* const* args,
                   Py_ssize_t nargs, PyObject* kwnames, PyObject* (&values)[N]) {
  const std::string called = std::string(function) + "()";
  if (nargs > static_cast<Py_ssize_t>(N)) {
    throw py::type_error(called + " takes at most " + std::to_string(N) + " arguments (" + std::to_string(nargs) +
                         " given)");
  }
  std::copy(args, args + nargs, values);
  const Py_ssize_t keywords = kwnames ? PyTuple_GET_SIZE(kwnames) : 0;
  for (Py_ssize_t k = 0; k < keywords; ++k) {
    PyObject* key = PyTuple_GET_ITEM(kwnames, k);
    const auto known = std::find_if(std::begin(names), std::end(names), [key](const char* name) {
      return PyUnicode_CompareWithASCIIString(key, name) == 0;
    });
    if (known == std::end(names)) {
      throw py::type_error(called + " got an unexpected keyword argument '" + std::string(py::str(key)) + "'");
    }
    const auto position = known - std::begin(names);
    if (position < nargs) throw py::type_error(called + " got multiple values for argument '" + *known + "'");
    values[position] = args[nargs + k];
  }
  for (size_t i = 0; i < required; ++i) {
    if (!values[i]) throw py::type_error(called + " missing required argument '" + names[i] + "'");
  }
}

// The exception in flight as the Python error of a METH_FASTCALL function, translated as pybind11 translates it.
void raiseInPython(const char* function) {
  try {
    throw;
  } catch (py::error_already_set& e) {
    e.restore();
  } catch (...) {
    if (!py::detail::apply_exception_translators(py::detail::get_local_internals().registered_exception_translators) &&
        !py::detail::apply_exception_translators(py::detail::get_internals().registered_exception_translators)) {
      PyErr_SetString(PyExc_SystemError,
                      (std::string(function) + ": an exception escaped the exception translators").c_str());
    }
  }
}

PyObject* fkJacobianCall(PyObject* self, PyObject* const* args, Py_ssize_t nargs, PyObject* kwnames) {
  static const char* const names[] = {"q", "frame", "point", "out"};
  PyObject* values[] = {nullptr, nullptr, Py_None, Py_None};
  try {
    parseFastcall("fk_jacobian", names, 2, args, nargs, kwnames, values);
    Robot& robot = py::cast<Robot&>(py::handle(self));
    const auto q = Configuration::ensure(values[0]);
    if (!q) throw py::error_already_set();
    std::optional<Eigen::Vector3d> point;
    if (values[2] != Py_None) {
      py::detail::make_caster<Eigen::Vector3d> caster;
      if (!caster.load(values[2], true)) throw py::type_error("point: expected 3 numbers (m, in the frame) or None");
      point = py::detail::cast_op<Eigen::Vector3d>(caster);
    }
    return fkJacobian(robot, q, values[1], point, values[3]).release().ptr();
  } catch (...) {
    raiseInPython("fk_jacobian");
  }
  return nullptr;
}

// Ctrl-C in a solve or a batch that may be long: they run without the GIL, and Python's SIGINT handler only notes
// the signal for the interpreter to raise KeyboardInterrupt at its next bytecode, after the call. Such a call looks
// for a noted signal every kInterruptPoll of its wall time (from the solver's observer, after an iteration; between
// a batch's solves), with the GIL, and unwinds with the KeyboardInterrupt (through the solver, which holds no
// resource but its own vectors). Only in the main thread: Python runs its signal handlers nowhere else, and taking
// the GIL in another thread would make the solve wait for the thread that holds it.
class Interruption {
 public:
  static constexpr std::chrono::milliseconds kInterruptPoll{10};
  // A solve whose budget is longer than this (us) may be interrupted in it; a shorter one ends soon enough.
  static constexpr double kLongSolveUs = 1e5;

  // One for a call from the main thread (the GIL held) that may be long, else none.
  static std::optional<Interruption> ifLong(bool long_call) {
    if (!long_call) return std::nullopt;
    const auto main_thread = py::module_::import("threading").attr("main_thread")().attr("ident");
    if (PyThread_get_thread_ident() != main_thread.cast<unsigned long>()) return std::nullopt;
    return Interruption();
  }

  // Throws the KeyboardInterrupt (py::error_already_set) of a noted SIGINT; called without the GIL.
  void poll() {
    const auto now = std::chrono::steady_clock::now();
    if (now < next_poll_) return;
    next_poll_ = now + kInterruptPoll;
    const py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
  }

 private:
  Interruption() = default;
  std::chrono::steady_clock::time_point next_poll_ = std::chrono::steady_clock::now() + kInterruptPoll;
};

// The solver parameters that handarm-kin ik's flags and a config's controller keys set (ik::SolverSettings through
// its setters), with their C++ defaults; max_step unset: each solver's own.
struct SolverArgs {
  std::optional<double> max_step;                                   // Δx_max (m)
  double max_joint_step = ik::MsdlsOptions{}.max_joint_step;        // Δq_max (rad) of eq. 7
  std::string increment_evaluation = "every_iteration";             // or "once" (Algorithm 1 lines 1-5)
  double switch_distance = ik::SwitchedOptions{}.switch_distance;   // m, the switched solver's switch
  int gain_directions = ik::JacobianTransposeOptions{}.directions;  // jt-matrix's (memo §7)
};

// A task of the Python API: the C++ task and the model it refers to, kept alive with it.
struct TaskHandle {
  std::shared_ptr<Robot> robot;
  std::shared_ptr<ik::PointTask> task;
};
struct PositionTaskHandle : TaskHandle {};
struct PoseTaskHandle : TaskHandle {};

// Every option of a solve, with the C++ API's names and defaults (ik::SolveOptions, ik::SolverSettings).
struct IkOptions {
  std::string solver = "dls";
  bool position_only = false;
  ik::SolveOptions solve;
  SolverArgs settings;
  std::optional<Eigen::Vector3d> point;  // unset: the frame's origin
  bool trace = false;
};

// Every iterate of a traced solve (ik::SolveOptions::observer): the first row is the start of the solve.
struct Trace {
  std::vector<int> iteration;
  std::vector<Eigen::VectorXd> q, error;
  std::vector<double> position_error, orientation_error;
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
  std::optional<Trace> trace;
};

double positive(const std::optional<double>& value, const char* name) {
  if (value && !(std::isfinite(*value) && *value > 0)) {
    throw py::value_error(std::string(name) + " is " + std::to_string(*value) + "; it must be a positive number");
  }
  return value.value_or(0);
}

// An option's value from Python, or a TypeError naming the option: pybind11's cast says only "Unable to cast
// Python instance to C++ type".
template <typename T>
T valueOf(py::handle value, const char* name, const char* expected) {
  try {
    return value.cast<T>();
  } catch (const py::cast_error&) {
    throw py::type_error(std::string(name) + ": expected " + expected + ", got " + typeNameOf(value));
  }
}

// An integer option within [least, the C++ type's largest], else a ValueError that says the range.
template <typename Integer>
Integer integerOf(py::handle value, const char* name, Integer least, const char* expected = "an integer") {
  if (!PyIndex_Check(value.ptr())) {
    throw py::type_error(std::string(name) + ": expected " + expected + ", got " + typeNameOf(value));
  }
  const auto number = py::reinterpret_steal<py::int_>(PyNumber_Index(value.ptr()));
  if (!number) throw py::error_already_set();
  const Integer greatest = std::numeric_limits<Integer>::max();
  if (number < py::int_(least) || number > py::int_(greatest)) {
    throw py::value_error(std::string(name) + " is " + std::string(py::repr(number)) + "; it must be an integer from " +
                          std::to_string(least) + " to " + std::to_string(greatest));
  }
  return number.cast<Integer>();
}

std::optional<int> optionalIntegerOf(py::handle value, const char* name, int least) {
  if (value.is_none()) return std::nullopt;
  return integerOf(value, name, least, "an integer or None");
}

// The limits handarm-kin ik puts on the same options (the integers' are setSolveOption's).
void checkSolveOptions(const ik::SolveOptions& o) {
  // A tolerance of 0 is never met: the solve runs to its limits (a test of the GIL's release does so).
  for (const auto& [value, name] :
       {std::pair{o.position_tolerance, "position_tolerance"},
        std::pair{o.orientation_tolerance, "orientation_tolerance"}, std::pair{o.stuck_step, "stuck_step"},
        std::pair{o.escape_perturbation, "escape_perturbation"}}) {
    if (!(std::isfinite(value) && value >= 0)) {
      throw py::value_error(std::string(name) + " is " + std::to_string(value) + "; it must be a number >= 0");
    }
  }
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  // The solver's deadline is start + budget on the steady clock, whose nanoseconds would overflow past 292 years.
  constexpr double kMaxBudgetUs = 1e15;
  if (o.time_budget_us != kInfinity && positive(o.time_budget_us, "time_budget_us") > kMaxBudgetUs) {
    throw py::value_error("time_budget_us is " + floatRepr(o.time_budget_us) +
                          "; it must be at most 1e15 (31 years), or inf for none");
  }
  // A solve that never converges (a target out of reach within the limits) ends when its restarts or its time run
  // out: one of them must.
  if (o.time_budget_us == kInfinity && o.restarts == std::numeric_limits<int>::max()) {
    throw py::value_error(
        "time_budget_us is inf and restarts unlimited (2147483647, the default): a solve that does "
        "not converge would never end; give restarts a number, or time_budget_us a finite budget");
  }
  if (!(o.stall_decrease > 0 && o.stall_decrease < 1)) {
    throw py::value_error("stall_decrease is " + std::to_string(o.stall_decrease) + "; it must lie in (0, 1)");
  }
}

ik::SolverSettings solverSettings(const SolverArgs& args) {
  ik::SolverSettings settings;
  if (args.max_step) settings.setMaxStep(positive(args.max_step, "max_step"));
  settings.setMaxJointStep(positive(args.max_joint_step, "max_joint_step"));
  settings.setIncrementEvaluation(ik::parseIncrementEvaluation(args.increment_evaluation, "increment_evaluation"));
  settings.switched.switch_distance = positive(args.switch_distance, "switch_distance");
  if (args.gain_directions < 1) {
    throw py::value_error("gain_directions is " + std::to_string(args.gain_directions) + "; it must be at least 1");
  }
  settings.jacobian_transpose.directions = args.gain_directions;
  return settings;
}

// The task a solve runs: the given Task, or a pose task of the frame (a position task for a position target or
// position_only), of the point.
std::shared_ptr<const ik::PointTask> taskFor(const std::shared_ptr<Robot>& robot, py::handle frame,
                                             const IkOptions& options, bool pose_target) {
  if (py::isinstance<TaskHandle>(frame)) {
    const auto& handle = frame.cast<const TaskHandle&>();
    if (handle.robot != robot) throw py::value_error("task: made for another Model than `robot`");
    const bool pose_task = handle.task->dimension() == 6;
    if (options.point) throw py::value_error("point: a task has its own point (Task.point); give it to the task");
    if (pose_task && options.position_only) throw py::value_error("position_only: the task is a PoseTask");
    if (pose_task && !pose_target) throw py::value_error("target: a PoseTask needs a 4 x 4 pose");
    return handle.task;
  }
  const std::string& name = robot->model.frame(frameOf(*robot, frame)).name;
  const Eigen::Vector3d point = options.point.value_or(Eigen::Vector3d::Zero());
  if (pose_target && !options.position_only) return std::make_shared<ik::PoseTask>(robot->model, name, point);
  return std::make_shared<ik::PositionTask>(robot->model, name, point);
}

// What a task and a solver are built from: the frame (its index, or the Task given in its place), the point,
// the kind of target and the solver's name and settings. The SolveOptions are each solve's own.
struct ProblemKey {
  int frame = -1;
  const void* task = nullptr;
  bool position_only = false;
  bool pose_target = false;
  std::optional<Eigen::Vector3d> point;
  std::string solver;
  SolverArgs settings;

  bool operator==(const ProblemKey& o) const {
    const auto fields = [](const ProblemKey& k) {
      return std::tie(k.frame, k.task, k.position_only, k.pose_target, k.point, k.solver, k.settings.max_step,
                      k.settings.max_joint_step, k.settings.increment_evaluation, k.settings.switch_distance,
                      k.settings.gain_directions);
    };
    return fields(*this) == fields(o);
  }
};

ProblemKey problemKey(const Robot& robot, py::handle frame, const IkOptions& options, bool pose_target) {
  ProblemKey key;
  if (py::isinstance<TaskHandle>(frame)) {
    key.task = frame.cast<const TaskHandle&>().task.get();
  } else {
    key.frame = frameOf(robot, frame);
  }
  key.position_only = options.position_only;
  key.pose_target = pose_target;
  key.point = options.point;
  key.solver = options.solver;
  key.settings = options.settings;
  return key;
}

// The chain of a named frame on a tree whose other branches hold joints (model::chainTo), so that a solve costs what
// the chain costs; none on a chain or for a Task given (made for the whole robot).
std::optional<model::Chain> chainFor(const Robot& robot, py::handle frame) {
  if (py::isinstance<TaskHandle>(frame)) return std::nullopt;
  return model::properChainTo(robot.model, robot.model.frame(frameOf(robot, frame)).name);
}

// One solver and task for a robot, a frame (or task) and options: what ik() and ik_batch() run. The robot
// outlives it (the caller holds it, or it is the robot's own ik_problem).
class IkProblem {
 public:
  // key: problemKey(*robot, frame, options, pose_target).
  IkProblem(const std::shared_ptr<Robot>& robot, py::handle frame, const IkOptions& options, ProblemKey key)
      : key_(std::move(key)), robot_(robot.get()), chain_(chainFor(*robot, frame)) {
    if (chain_) {
      const std::string& name = robot->model.frame(frameOf(*robot, frame)).name;
      const Eigen::Vector3d point = options.point.value_or(Eigen::Vector3d::Zero());
      if (key_.pose_target && !options.position_only) {
        task_ = std::make_shared<ik::PoseTask>(chain_->model, name, point);
      } else {
        task_ = std::make_shared<ik::PositionTask>(chain_->model, name, point);
      }
    } else {
      task_ = taskFor(robot, frame, options, key_.pose_target);
    }
    solver_ = ik::makeSolver(options.solver, chain_ ? chain_->model : robot->model, task_->dimension(),
                             solverSettings(options.settings));
  }

  bool isFor(const ProblemKey& key) const { return key == key_; }
  int taskDimension() const { return task_->dimension(); }

  // target: a 4 x 4 pose (its position alone for a position task) or a 3-vector position. interruption: polled
  // after every iteration, unless null.
  IkResult solve(const Eigen::Ref<const Eigen::MatrixXd>& target, Eigen::VectorXd q, const IkOptions& with,
                 Interruption* interruption) const {
    ik::Target goal;
    goal.pose.matrix() = target.rows() == 4 ? Eigen::Matrix4d(target) : Eigen::Matrix4d::Identity();
    if (target.rows() == 3) goal.pose.translation() = target.col(0);
    ik::SolveOptions options = with.solve;
    std::optional<Trace> trace;
    // On a chain the solve runs on the chain's joints; every other joint keeps q's value.
    const bool on_chain = chain_ && q.size() == robot_->model.nq();
    Eigen::VectorXd chain_q;
    if (on_chain) model::gatherChain(*chain_, q, chain_q);
    const auto whole = [&](const Eigen::VectorXd& at) {
      if (!on_chain) return at;
      Eigen::VectorXd full = q;
      model::scatterChain(*chain_, at, full);
      return full;
    };
    std::function<void(int, const Eigen::VectorXd&, const Eigen::VectorXd&)> observe;
    if (with.trace || interruption) {
      if (with.trace) trace.emplace();
      observe = [&](int iteration, const Eigen::VectorXd& at, const Eigen::VectorXd& error) {
        if (trace) {
          trace->iteration.push_back(iteration);
          trace->q.push_back(whole(at));
          trace->error.push_back(error);
          trace->position_error.push_back(task_->positionError(error));
          trace->orientation_error.push_back(task_->orientationError(error));
        }
        if (interruption) interruption->poll();
      };
      options.observer = &observe;
    }
    ik::SolveResult result;
    if (chain_ && !on_chain) {  // as the whole robot's solver reports a q of the wrong size
      result.message = "q has " + std::to_string(q.size()) + " values but model '" + robot_->model.name() + "' has " +
                       std::to_string(robot_->model.nq()) + " moving joints";
    } else if (on_chain) {
      result = solver_->solve(*task_, goal, chain_q, options);
      q = whole(chain_q);
    } else {
      result = solver_->solve(*task_, goal, q, options);
    }
    return {ik::statusName(result.status),
            q,
            result.iterations,
            result.restarts,
            result.position_error,
            result.orientation_error,
            result.time_us,
            result.message,
            std::move(trace)};
  }

 private:
  ProblemKey key_;
  const Robot* robot_;
  std::optional<model::Chain> chain_;  // the task and solver are built on it, where there is one
  std::shared_ptr<const ik::PointTask> task_;
  std::unique_ptr<ik::Solver> solver_;
};

Robot::~Robot() = default;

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

// One option of ik::SolveOptions by its name; false for a name it does not have.
bool setSolveOption(ik::SolveOptions& o, const std::string& name, py::handle value) {
  const char* const option = name.c_str();
  const auto number = [&] { return valueOf<double>(value, option, "a number"); };
  if (name == "position_tolerance")
    o.position_tolerance = number();
  else if (name == "orientation_tolerance")
    o.orientation_tolerance = number();
  else if (name == "max_iterations")
    o.max_iterations = optionalIntegerOf(value, option, 1);
  else if (name == "respect_position_limits")
    o.respect_position_limits = valueOf<bool>(value, option, "True or False");
  else if (name == "max_backtracks")
    o.max_backtracks = integerOf(value, option, 0);
  else if (name == "stuck_step")
    o.stuck_step = number();
  else if (name == "escape_perturbation")
    o.escape_perturbation = number();
  else if (name == "max_escapes")
    o.max_escapes = integerOf(value, option, 0);
  else if (name == "stall_decrease")
    o.stall_decrease = number();
  else if (name == "stall_iterations")
    o.stall_iterations = optionalIntegerOf(value, option, 0);
  else if (name == "restarts")
    o.restarts = integerOf(value, option, 0);
  else if (name == "time_budget_us")
    o.time_budget_us = number();
  else if (name == "seed")
    o.seed = integerOf<std::uint64_t>(value, option, 0);
  else
    return false;
  return true;
}

const char* const kSolveOptionNames[] = {"position_tolerance",
                                         "orientation_tolerance",
                                         "max_iterations",
                                         "respect_position_limits",
                                         "max_backtracks",
                                         "stuck_step",
                                         "escape_perturbation",
                                         "max_escapes",
                                         "stall_decrease",
                                         "stall_iterations",
                                         "restarts",
                                         "time_budget_us",
                                         "seed"};
const char* const kSolverSettingNames[] = {"max_step", "max_joint_step", "increment_evaluation", "switch_distance",
                                           "gain_directions"};

// ik()'s and ik_batch()'s arguments: the options and settings objects, overridden by the keywords given beside.
IkOptions ikOptions(const std::string& solver, bool position_only, const std::optional<double>& max_step,
                    const std::optional<double>& switch_distance, const std::optional<Eigen::Vector3d>& point,
                    const std::optional<ik::SolveOptions>& solve, const std::optional<SolverArgs>& settings,
                    const py::kwargs& keywords) {
  IkOptions options;
  options.solver = solver;
  options.position_only = position_only;
  options.point = point;
  if (solve) options.solve = *solve;
  if (settings) options.settings = *settings;
  if (max_step) options.settings.max_step = max_step;
  if (switch_distance) options.settings.switch_distance = *switch_distance;
  for (const auto& [key, value] : keywords) {
    const std::string name = py::str(key);
    if (name == "max_joint_step")
      options.settings.max_joint_step = valueOf<double>(value, "max_joint_step", "a number");
    else if (name == "increment_evaluation")
      options.settings.increment_evaluation = valueOf<std::string>(value, "increment_evaluation", "a str");
    else if (name == "gain_directions")
      options.settings.gain_directions = integerOf(value, "gain_directions", 1);
    else if (!setSolveOption(options.solve, name, value))
      throw py::type_error("ik: unknown option '" + name + "'");
  }
  checkSolveOptions(options.solve);
  return options;
}

// "Name(field=value, ...)" of an options object, each value as Python writes it.
template <size_t N>
std::string reprOf(const char* name, py::handle self, const char* const (&fields)[N]) {
  std::string text = std::string(name) + "(";
  for (size_t i = 0; i < N; ++i) {
    text += (i ? ", " : "") + std::string(fields[i]) + "=" + std::string(py::repr(self.attr(fields[i])));
  }
  return text + ")";
}

py::object traceOf(const IkResult& result) {
  if (!result.trace) return py::none();
  const Trace& trace = *result.trace;
  const auto rows = [](const std::vector<Eigen::VectorXd>& vectors) {
    Eigen::MatrixXd matrix(static_cast<Eigen::Index>(vectors.size()), vectors.empty() ? 0 : vectors[0].size());
    for (size_t i = 0; i < vectors.size(); ++i) matrix.row(static_cast<Eigen::Index>(i)) = vectors[i].transpose();
    return matrix;
  };
  py::dict dict;
  dict["iteration"] = py::array_t<int>(static_cast<py::ssize_t>(trace.iteration.size()), trace.iteration.data());
  dict["q"] = rows(trace.q);
  dict["error"] = rows(trace.error);
  dict["position_error"] =
      py::array_t<double>(static_cast<py::ssize_t>(trace.position_error.size()), trace.position_error.data());
  dict["orientation_error"] =
      py::array_t<double>(static_cast<py::ssize_t>(trace.orientation_error.size()), trace.orientation_error.data());
  return std::move(dict);
}

// IkResult is a struct sequence (a named tuple of C, as os.stat_result): made in C and read as a tuple's items,
// where the attributes of a pybind11 class each cost a call through its dispatcher (0.4 us; 1 us for q), as much
// as a short solve.
PyStructSequence_Field kIkResultFields[] = {
    {"status", "converged, iteration_limit, stuck, unreachable or invalid_input"},
    {"q", "The answer (the best iterate unless converged): a float64 vector of the model's joints"},
    {"iterations", "Iterations over all attempts"},
    {"restarts", "Random restarts taken"},
    {"position_error", "m"},
    {"orientation_error", "rad"},
    {"time_us", "The solve's wall time (us)"},
    {"message", "Why the solve ended so, where it says more than the status"},
    {"trace",
     "With ik(..., trace=True): a dict of arrays, one row per iterate from the start (iterations + 1 rows): "
     "iteration, q, error (the task error e), position_error, orientation_error. Else None."},
    {nullptr, nullptr}};
PyStructSequence_Desc kIkResultDescription = {"handarm.IkResult", "The outcome of one solve (ik, IkSolver.solve).",
                                              kIkResultFields, 9};
PyTypeObject* ik_result_type = nullptr;

// The short repr (its status and errors in full precision, not q's array nor the trace).
PyObject* ikResultRepr(PyObject* self) {
  try {
    const auto item = [self](Py_ssize_t k) { return py::handle(PyStructSequence_GetItem(self, k)); };
    return py::str("IkResult(status=" + std::string(py::repr(item(0))) +
                   ", iterations=" + std::string(py::repr(item(2))) + ", restarts=" + std::string(py::repr(item(3))) +
                   ", position_error=" + std::string(py::repr(item(4))) +
                   ", orientation_error=" + std::string(py::repr(item(5))) + ")")
        .release()
        .ptr();
  } catch (...) {
    raiseInPython("IkResult.__repr__");
  }
  return nullptr;
}

py::object resultObject(const IkResult& result) {
  auto object = py::reinterpret_steal<py::object>(PyStructSequence_New(ik_result_type));
  if (!object) throw py::error_already_set();
  py::array_t<double> q(result.q.size());
  std::copy(result.q.data(), result.q.data() + result.q.size(), q.mutable_data());
  py::object items[] = {py::str(result.status),
                        std::move(q),
                        py::int_(result.iterations),
                        py::int_(result.restarts),
                        py::float_(result.position_error),
                        py::float_(result.orientation_error),
                        py::float_(result.time_us),
                        py::str(result.message),
                        traceOf(result)};
  for (Py_ssize_t k = 0; k < 9; ++k) PyStructSequence_SetItem(object.ptr(), k, items[k].release().ptr());
  return object;
}

// ik()'s target and q0 are read through views of numpy arrays, as fk's q: pybind11's Eigen casters convert
// through numpy calls of their own, which cost a call from Python more than the rest of its arguments together.
Configuration numbersOf(py::handle value, const char* where, const char* expected) {
  // numpy casts complex numbers to float64 without their imaginary parts (a ComplexWarning at most): refused.
  const py::array given =
      py::isinstance<py::array>(value) ? py::reinterpret_borrow<py::array>(value) : py::array::ensure(value);
  if (given && given.dtype().kind() == 'c') {
    throw py::type_error(std::string(where) + ": complex numbers; expected real numbers");
  }
  Configuration array = Configuration::ensure(given ? py::handle(given) : value);
  if (!array) throw py::type_error(std::string(where) + ": expected " + expected + " (numbers)");
  return array;
}

// A 4 x 4 pose, or a position of 3 as (3,), (3, 1) or (1, 3), checked.
Eigen::MatrixXd targetOf(py::handle target, const char* where) {
  const Configuration array = numbersOf(target, where, "a 4 x 4 pose or a position of 3");
  if (array.ndim() == 0 || array.ndim() > 2) {
    throw py::value_error(std::string(where) + ": expected a 4 x 4 pose or a position of 3, got an array of " +
                          std::to_string(array.ndim()) + " dimensions");
  }
  using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  return checkedTarget(
      Eigen::Map<const RowMajorMatrix>(array.data(), array.shape(0), array.ndim() == 2 ? array.shape(1) : 1), where);
}

// None (zeros) or the joint values, as a vector (or a single row or column), checked.
Eigen::VectorXd seedOf(const Robot& robot, py::handle q0, const char* where) {
  if (q0.is_none()) return Eigen::VectorXd::Zero(robot.model.nq());
  const Configuration array = numbersOf(q0, where, "a vector of joint values");
  if (array.ndim() > 2 || (array.ndim() == 2 && array.shape(0) != 1 && array.shape(1) != 1)) {
    throw py::value_error(std::string(where) + ": expected a vector of joint values, got an array of " +
                          std::to_string(array.ndim()) + " dimensions");
  }
  Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(array.data(), array.size());
  robot.model.checkConfiguration(q, where);
  return q;
}

// One solve of `problem` from Python from q0, without the GIL: ik()'s and IkSolver.solve's. one_at_a_time, unless
// null: locked once the GIL is released (a solve that holds it may need the GIL to look for Ctrl-C).
py::object solveFromPython(const Robot& robot, const IkProblem& problem, const IkOptions& options,
                           const Eigen::MatrixXd& goal, py::handle q0, std::mutex* one_at_a_time) {
  Eigen::VectorXd q = seedOf(robot, q0, "q0");
  std::optional<Interruption> interruption =
      Interruption::ifLong(options.solve.time_budget_us > Interruption::kLongSolveUs);
  IkResult result;
  {
    py::gil_scoped_release release;
    std::unique_lock<std::mutex> lock;
    if (one_at_a_time) lock = std::unique_lock<std::mutex>(*one_at_a_time);
    result = problem.solve(goal, std::move(q), options, interruption ? &*interruption : nullptr);
  }
  return resultObject(result);
}

// ik() prepared once for a frame (or task) and options, solving one target per call: a loop of solves from Python
// pays for the target and q0 alone, not for ik()'s options, lookups and cache key (about half of a short solve's
// call, docs/benchmarks.md). A pose solver unless position_only or a PositionTask. One solve at a time: a call
// from another thread waits for the running one, without the GIL.
class IkSolver {
 public:
  IkSolver(const std::shared_ptr<Robot>& robot, py::handle frame, IkOptions options)
      : robot_(robot),
        options_(std::move(options)),
        problem_(robot, frame, options_, problemKey(*robot, frame, options_, !options_.position_only)) {}

  py::object solve(py::handle target, py::handle q0) const {
    const Eigen::MatrixXd goal = targetOf(target, "target");
    if (pose() && goal.rows() != 4) {
      throw py::value_error(
          "target: this IkSolver solves 4 x 4 poses; for a position of 3 make it with position_only=True");
    }
    return solveFromPython(*robot_, problem_, options_, goal, q0, &solving_);
  }

  bool pose() const { return problem_.taskDimension() == 6; }
  const IkOptions& options() const { return options_; }

 private:
  std::shared_ptr<Robot> robot_;
  IkOptions options_;
  IkProblem problem_;
  mutable std::mutex solving_;
};

// IkSolver.solve as a METH_FASTCALL method, as Model.fk_jacobian: pybind11's dispatcher took about half of the call
// to a short solve.
PyObject* ikSolverSolveCall(PyObject* self, PyObject* const* args, Py_ssize_t nargs, PyObject* kwnames) {
  static const char* const names[] = {"target", "q0"};
  PyObject* values[] = {nullptr, Py_None};
  try {
    parseFastcall("solve", names, 1, args, nargs, kwnames, values);
    return py::cast<const IkSolver&>(py::handle(self)).solve(values[0], values[1]).release().ptr();
  } catch (...) {
    raiseInPython("solve");
  }
  return nullptr;
}

// A METH_FASTCALL | METH_KEYWORDS function as a method of a pybind11 class.
void addFastcallMethod(py::object& type, PyMethodDef& definition) {
  PyObject* method = PyDescr_NewMethod(reinterpret_cast<PyTypeObject*>(type.ptr()), &definition);
  if (method == nullptr) throw py::error_already_set();
  type.attr(definition.ml_name) = py::reinterpret_steal<py::object>(method);
}

}  // namespace

const std::string& pathOf(const std::string& path, const char* name) {
  if (path.find('\0') != std::string::npos) {
    const auto text = py::reinterpret_steal<py::str>(
        PyUnicode_DecodeUTF8(path.data(), static_cast<Py_ssize_t>(path.size()), "backslashreplace"));
    if (!text) throw py::error_already_set();
    throw py::value_error(std::string(name) + ": " + std::string(py::repr(text)) + ": the path contains a NUL byte");
  }
  return path;
}

std::string floatRepr(double value) { return py::repr(py::float_(value)); }

}  // namespace handarm::python

PYBIND11_MODULE(_handarm, module) {
  using namespace handarm;
  using namespace handarm::python;
  module.doc() = "handarm: kinematics and the IK solvers of Melchiorri & Salisbury (AI Memo 1261) and Bensalah et al.";
  module.attr("__version__") = HANDARM_VERSION;
  // For `import handarm` in a Python that cannot run it (python/handarm/__init__.py): the one to run it in.
  module.attr("_built_for") = py::make_tuple(HANDARM_PYTHON, HANDARM_PYTHON_VERSION);
  py::register_exception<model::ModelError>(module, "ModelError", PyExc_ValueError);
  py::register_exception<config::ConfigError>(module, "ConfigError", PyExc_ValueError);
  py::register_exception<std::invalid_argument>(module, "InvalidArgument", PyExc_ValueError);

  py::class_<Robot, std::shared_ptr<Robot>>(module, "Model", "A robot: joints, limits, frames and groups, from a URDF.")
      .def_static(
          "from_urdf",
          [](const std::string& path, const std::vector<std::string>& package_paths) {
            for (size_t i = 0; i < package_paths.size(); ++i) {
              pathOf(package_paths[i], ("package_paths[" + std::to_string(i) + "]").c_str());
            }
            return std::make_shared<Robot>(config::loadRobotOrUrdf(pathOf(path, "path"), package_paths));
          },
          py::arg("path"), py::arg("package_paths") = std::vector<std::string>{},
          "A URDF file, or a robot description (.yaml: a URDF and its joint groups). package:// URIs are found "
          "in package_paths (folders: a package, or one holding packages), then HANDARM_PACKAGE_PATH, the "
          "description's package_paths:, ROS_PACKAGE_PATH and AMENT_PREFIX_PATH.")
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
      .def("__repr__",
           [](const Robot& r) {
             return "Model(name=" + std::string(py::repr(py::str(r.model.name()))) +
                    ", nq=" + std::to_string(r.model.nq()) + ", frames=" + std::to_string(r.model.nframes()) + ")";
           })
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
           "frame: a name or a frame_index. out: a 6 x nq float64 array written and returned instead of a new one.");

  static PyMethodDef fk_jacobian = {
      "fk_jacobian", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)()>(&fkJacobianCall)),
      METH_FASTCALL | METH_KEYWORDS,
      "fk_jacobian($self, q, frame, point=None, out=None)\n--\n\n"
      "(T, J): fk(q, frame) and jacobian(q, frame, point) from one forward kinematics, in one call.\n"
      "frame: a name or, faster, a frame_index. out: a tuple (T, J) of a 4 x 4 and a 6 x nq float64 array\n"
      "(C or Fortran order, contiguous, writeable) that is written and returned, so that a loop allocates\n"
      "nothing:\n"
      "    frame = robot.frame_index('link6'); out = (np.empty((4, 4)), np.empty((6, robot.nq)))\n"
      "    for q in qs: T, J = robot.fk_jacobian(q, frame, out=out)\n"
      "Errors: ModelError (unknown frame or index, q of the wrong size or not finite), ValueError (q not a\n"
      "vector; out of the wrong shape, not contiguous or read-only), TypeError (out not a tuple of float64\n"
      "arrays, frame neither str nor int)."};
  py::object model_class = module.attr("Model");
  addFastcallMethod(model_class, fk_jacobian);

  py::class_<ik::SolveOptions> solve_options(module, "SolveOptions",
                                             "ik::SolveOptions: the tolerances, limits, restarts and time budget of a "
                                             "solve.\nSolveOptions(**fields): every field keyword-only, its default "
                                             "as in C++; max_iterations and\nstall_iterations None: the solver's own.");
  solve_options.def(py::init([](const py::kwargs& fields) {
    ik::SolveOptions options;
    for (const auto& [key, value] : fields) {
      const std::string name = py::str(key);
      if (!setSolveOption(options, name, value)) throw py::type_error("SolveOptions: unknown option '" + name + "'");
    }
    return options;
  }));
  // Each field is set as ik()'s keyword of its name is (setSolveOption): the same types and ranges.
  const auto field = [&solve_options](const char* name, auto member, const char* doc) {
    solve_options.def_property(
        name, [member](const ik::SolveOptions& o) { return o.*member; },
        [name](ik::SolveOptions& o, py::handle value) { setSolveOption(o, name, value); }, doc);
  };
  field("position_tolerance", &ik::SolveOptions::position_tolerance, "m (default 1e-6)");
  field("orientation_tolerance", &ik::SolveOptions::orientation_tolerance, "rad (default 1e-6)");
  field("max_iterations", &ik::SolveOptions::max_iterations,
        "Per attempt; None: the solver's own (dls 20, the others 1000)");
  field("respect_position_limits", &ik::SolveOptions::respect_position_limits,
        "Every iterate clamped into the joint limits (default True)");
  field("max_backtracks", &ik::SolveOptions::max_backtracks, "Halvings of a step that increases V (default 0: none)");
  field("stuck_step", &ik::SolveOptions::stuck_step, "Stuck below this |dq| (default 1e-12)");
  field("escape_perturbation", &ik::SolveOptions::escape_perturbation,
        "Random joint perturbation out of a stuck point (rad or m, default 0.1)");
  field("max_escapes", &ik::SolveOptions::max_escapes, "default 3");
  field("stall_decrease", &ik::SolveOptions::stall_decrease,
        "Fraction of V a step must remove to count as progress (default 0.1)");
  field("stall_iterations", &ik::SolveOptions::stall_iterations,
        "Restart after this many stalled steps; 0: never; None: the solver's own (dls 2, others 0)");
  field("restarts", &ik::SolveOptions::restarts,
        "Random restarts within the limits (default 2147483647: as many as the time budget allows)");
  field("time_budget_us", &ik::SolveOptions::time_budget_us,
        "Wall time for all attempts (us, default 20000; inf: none, with restarts a number)");
  field("seed", &ik::SolveOptions::seed, "Of the restarts' random configurations (default 1)");
  solve_options.def("__repr__", [](py::handle self) { return reprOf("SolveOptions", self, kSolveOptionNames); });

  py::class_<SolverArgs>(module, "SolverSettings",
                         "The solver parameters of handarm-kin ik's flags and a config's controller keys "
                         "(ik::SolverSettings).")
      .def(py::init([](const std::optional<double>& max_step, double max_joint_step,
                       const std::string& increment_evaluation, double switch_distance, int gain_directions) {
             return SolverArgs{max_step, max_joint_step, increment_evaluation, switch_distance, gain_directions};
           }),
           py::kw_only(), py::arg("max_step") = py::none(), py::arg("max_joint_step") = SolverArgs{}.max_joint_step,
           py::arg("increment_evaluation") = SolverArgs{}.increment_evaluation,
           py::arg("switch_distance") = SolverArgs{}.switch_distance,
           py::arg("gain_directions") = SolverArgs{}.gain_directions)
      .def_readwrite("max_step", &SolverArgs::max_step,
                     "Dx_max (m): the task-error clamp of jt*, sdls; Dx_allowable of msdls, jt-msdls, switched. "
                     "None: each solver's own")
      .def_readwrite("max_joint_step", &SolverArgs::max_joint_step,
                     "Dq_max (rad) of eq. 7: msdls, jt-msdls, switched (default pi/4)")
      .def_readwrite("increment_evaluation", &SolverArgs::increment_evaluation,
                     "When msdls, jt-msdls, switched evaluate eq. 7: 'every_iteration' (default) or 'once'")
      .def_readwrite("switch_distance", &SolverArgs::switch_distance,
                     "switched: JT-MSDLS instead of JT within this distance of the goal (m, default 0.005)")
      .def_readwrite("gain_directions", &SolverArgs::gain_directions,
                     "jt-matrix: eq. 11's optimal step over this many conjugate directions (memo section 7, "
                     "default 3)")
      .def("__repr__", [](py::handle self) { return reprOf("SolverSettings", self, kSolverSettingNames); });

  const auto makeTask = [](auto handle, const std::shared_ptr<Robot>& robot, py::handle frame,
                           const std::optional<Eigen::Vector3d>& point, const std::optional<Eigen::VectorXd>& weights) {
    using Task = std::conditional_t<std::is_same_v<decltype(handle), PoseTaskHandle>, ik::PoseTask, ik::PositionTask>;
    handle.robot = robot;
    handle.task = std::make_shared<Task>(robot->model, robot->model.frame(frameOf(*robot, frame)).name,
                                         point.value_or(Eigen::Vector3d::Zero()));
    if (weights) handle.task->setWeights(*weights);
    return handle;
  };
  py::class_<TaskHandle>(module, "Task", "What a solve drives to its target: a point fixed in a frame (ik::Task).")
      .def_property_readonly(
          "dimension", [](const TaskHandle& t) { return t.task->dimension(); }, "3 (position) or 6 (pose)")
      .def_property_readonly(
          "frame", [](const TaskHandle& t) { return t.robot->model.frame(t.task->frame()).name; }, "The frame's name")
      .def_property_readonly(
          "point", [](const TaskHandle& t) { return t.task->point(); }, "The point in the frame's coordinates (m)")
      .def_property(
          "weights", [](const TaskHandle& t) { return t.task->weights(); },
          [](TaskHandle& t, const Eigen::VectorXd& weights) { t.task->setWeights(weights); },
          "K_E: one non-negative weight per task component (default ones)")
      .def("__repr__", [](const TaskHandle& t) {
        const Eigen::Vector3d& p = t.task->point();
        return std::string(t.task->dimension() == 6 ? "PoseTask" : "PositionTask") + "(frame='" +
               t.robot->model.frame(t.task->frame()).name + "', point=[" + floatRepr(p[0]) + ", " + floatRepr(p[1]) +
               ", " + floatRepr(p[2]) + "])";
      });
  py::class_<PositionTaskHandle, TaskHandle>(module, "PositionTask", "x = the point's position (3): ik::PositionTask.")
      .def(py::init([makeTask](const std::shared_ptr<Robot>& robot, py::handle frame,
                               const std::optional<Eigen::Vector3d>& point,
                               const std::optional<Eigen::VectorXd>& weights) {
             return makeTask(PositionTaskHandle{}, robot, frame, point, weights);
           }),
           py::arg("robot"), py::arg("frame"), py::arg("point") = py::none(), py::arg("weights") = py::none());
  py::class_<PoseTaskHandle, TaskHandle>(module, "PoseTask",
                                         "x = the point's pose (6: position, then rotation vector): ik::PoseTask.")
      .def(py::init([makeTask](const std::shared_ptr<Robot>& robot, py::handle frame,
                               const std::optional<Eigen::Vector3d>& point,
                               const std::optional<Eigen::VectorXd>& weights) {
             return makeTask(PoseTaskHandle{}, robot, frame, point, weights);
           }),
           py::arg("robot"), py::arg("frame"), py::arg("point") = py::none(), py::arg("weights") = py::none());

  ik_result_type = PyStructSequence_NewType(&kIkResultDescription);
  if (ik_result_type == nullptr) throw py::error_already_set();
  ik_result_type->tp_repr = &ikResultRepr;
  PyType_Modified(ik_result_type);
  module.add_object("IkResult", py::handle(reinterpret_cast<PyObject*>(ik_result_type)));

  module.def("solvers", &ik::solverNames, "The solvers' names, as handarm-kin --solver takes them.");

  module.def(
      "ik",
      [](const std::shared_ptr<Robot>& robot, py::handle frame, py::handle target, const std::string& solver,
         py::handle q0, bool position_only, std::optional<double> max_step, std::optional<double> switch_distance,
         const std::optional<Eigen::Vector3d>& point, const std::optional<ik::SolveOptions>& options,
         const std::optional<SolverArgs>& settings, bool trace, const py::kwargs& keywords) {
        const Eigen::MatrixXd goal = targetOf(target, "target");
        IkOptions ik_options =
            ikOptions(solver, position_only, max_step, switch_distance, point, options, settings, keywords);
        ik_options.trace = trace;
        ProblemKey key = problemKey(*robot, frame, ik_options, goal.rows() == 4);
        // The robot's last problem when this call asks for the same one and no other solve is using it.
        std::unique_lock<std::mutex> reuse(robot->ik_mutex, std::try_to_lock);
        std::unique_ptr<IkProblem> own;
        std::unique_ptr<IkProblem>& problem = reuse.owns_lock() ? robot->ik_problem : own;
        if (!problem || !problem->isFor(key))
          problem = std::make_unique<IkProblem>(robot, frame, ik_options, std::move(key));
        return solveFromPython(*robot, *problem, ik_options, goal, q0, nullptr);
      },
      py::arg("robot"), py::arg("frame"), py::arg("target"), py::arg("solver") = "dls", py::arg("q0") = py::none(),
      py::arg("position_only") = false, py::arg("max_step") = py::none(), py::arg("switch_distance") = py::none(),
      py::arg("point") = py::none(), py::kw_only(), py::arg("options") = py::none(), py::arg("settings") = py::none(),
      py::arg("trace") = false,
      "Solves for `frame` (its `point`) to reach `target` (4 x 4 pose, or a position of 3) from q0 (default zeros).\n"
      "frame: a frame name or index, or a Task (PositionTask, PoseTask: its frame, point and weights K_E).\n"
      "options: a SolveOptions; settings: a SolverSettings; the keywords beside them override their fields:\n"
      "position_tolerance, orientation_tolerance, max_iterations, respect_position_limits, max_backtracks,\n"
      "stuck_step, escape_perturbation, max_escapes, stall_decrease, stall_iterations, restarts, time_budget_us,\n"
      "seed (SolveOptions), max_step, max_joint_step, increment_evaluation, switch_distance, gain_directions\n"
      "(SolverSettings).\n"
      "trace: record every iterate in the result's trace.");

  py::class_<IkSolver>(module, "IkSolver",
                       "ik() prepared for one frame (or Task) and its options: solve(target, q0) per target, for a\n"
                       "loop of solves from Python (each call pays for its target and q0 alone). Arguments as ik()'s;\n"
                       "a pose solver (4 x 4 targets) unless position_only or a PositionTask.")
      .def(py::init([](const std::shared_ptr<Robot>& robot, py::handle frame, const std::string& solver,
                       bool position_only, std::optional<double> max_step, std::optional<double> switch_distance,
                       const std::optional<Eigen::Vector3d>& point, const std::optional<ik::SolveOptions>& options,
                       const std::optional<SolverArgs>& settings, const py::kwargs& keywords) {
             return std::make_unique<IkSolver>(
                 robot, frame,
                 ikOptions(solver, position_only, max_step, switch_distance, point, options, settings, keywords));
           }),
           py::arg("robot"), py::arg("frame"), py::arg("solver") = "dls", py::arg("position_only") = false,
           py::arg("max_step") = py::none(), py::arg("switch_distance") = py::none(), py::arg("point") = py::none(),
           py::kw_only(), py::arg("options") = py::none(), py::arg("settings") = py::none())
      .def_property_readonly(
          "solver", [](const IkSolver& s) { return s.options().solver; }, "The solver's name")
      .def_property_readonly("pose", &IkSolver::pose,
                             "True: solves 4 x 4 poses; False: positions (a 4 x 4 target's position)")
      .def("__repr__", [](const IkSolver& s) {
        return "IkSolver(solver='" + s.options().solver + "', " + (s.pose() ? "pose" : "position") + " targets)";
      });
  static PyMethodDef ik_solver_solve = {
      "solve", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)()>(&ikSolverSolveCall)),
      METH_FASTCALL | METH_KEYWORDS,
      "solve($self, target, q0=None)\n--\n\n"
      "As ik(robot, frame, target, q0=q0, ...) with this solver's frame and options: an IkResult. target: a 4 x 4\n"
      "pose (a position of 3 for a position solver); q0: the start (default zeros)."};
  py::object ik_solver_class = module.attr("IkSolver");
  addFastcallMethod(ik_solver_class, ik_solver_solve);

  module.def(
      "ik_batch",
      [](const std::shared_ptr<Robot>& robot, py::handle frame, const py::array_t<double>& targets,
         const std::optional<Eigen::MatrixXd>& seeds, const std::string& solver, bool position_only,
         std::optional<double> max_step, std::optional<double> switch_distance,
         const std::optional<Eigen::Vector3d>& point, const std::optional<ik::SolveOptions>& options,
         const std::optional<SolverArgs>& settings, const py::kwargs& keywords) {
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
        const IkOptions ik_options =
            ikOptions(solver, position_only, max_step, switch_distance, point, options, settings, keywords);
        const IkProblem problem(robot, frame, ik_options, problemKey(*robot, frame, ik_options, pose));
        Eigen::MatrixXd q(n, nq);
        Eigen::VectorXd position_error(n), orientation_error(n), time_us(n);
        Eigen::VectorXi iterations(n);
        std::vector<std::string> status(static_cast<size_t>(n));
        for (py::ssize_t i = 0; i < n; ++i) {
          q.row(i) = seeds ? Eigen::VectorXd(seeds->row(i).transpose()) : Eigen::VectorXd::Zero(nq);
          robot->model.checkConfiguration(q.row(i).transpose(), ("seeds[" + std::to_string(i) + "]").c_str());
        }
        std::optional<Interruption> interruption = Interruption::ifLong(true);  // N solves, each up to its budget
        Interruption* const in_solves =
            ik_options.solve.time_budget_us > Interruption::kLongSolveUs && interruption ? &*interruption : nullptr;
        {
          py::gil_scoped_release release;
          for (py::ssize_t i = 0; i < n; ++i) {
            if (interruption) interruption->poll();
            const IkResult result =
                problem.solve(goals[static_cast<size_t>(i)], q.row(i).transpose(), ik_options, in_solves);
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
      py::arg("point") = py::none(), py::kw_only(), py::arg("options") = py::none(), py::arg("settings") = py::none(),
      "ik() for N targets ((N, 4, 4) poses or (N, 3) positions) in one call, without Python in the loop; frame,\n"
      "options, settings and the keywords as ik()'s.\n"
      "Returns a dict of arrays: status (list), q (N x nq), iterations, position_error, orientation_error, time_us.");

  bindController(module);
  bindRuns(module);
}
