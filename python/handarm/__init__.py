"""handarm from Python: robot models, forward kinematics, Jacobians and every IK solver of both papers.

    import handarm, numpy as np
    robot = handarm.Model.from_urdf("configs/robots/puma560.urdf")   # or a robot description .yaml
    T = robot.fk(np.zeros(robot.nq), "link6")                      # 4 x 4 pose in the base frame
    J = robot.jacobian(np.zeros(robot.nq), "link6")                # 6 x nq, linear rows first
    T, J = robot.fk_jacobian(q, robot.frame_index("link6"), None, out)  # both in one call, into out = (T, J)
    res = handarm.ik(robot, "link6", target=T, solver="dls")       # res.status, res.q, res.iterations
    solver = handarm.IkSolver(robot, "link6"); res = solver.solve(T, q0)  # ik() prepared, for a loop of targets
    res = handarm.ik(robot, handarm.PoseTask(robot, "link6", weights=w), T, solver="switched",
                     options=handarm.SolveOptions(restarts=0), settings=handarm.SolverSettings(max_step=0.01),
                     trace=True)                                   # res.trace["q"]: every iterate

Errors are Python exceptions with the CLI's messages: handarm.ModelError (unknown frame, wrong size, NaN),
handarm.ConfigError (a robot description), ValueError for a bad argument; all derive from ValueError.
handarm.read_run(folder) reads any run folder (run.json and every table, docs/data.md) into numpy arrays.
handarm.authentication signs and checks a run's messages as its processes do (docs/plant-contract.md).

Runs and their configs, in this process:
    handarm.check("my.yaml")                        # as handarm-run check; raises ConfigError(file, line, key, ...)
    run = handarm.run("configs/planar_line.yaml")   # as handarm-run --inproc: a Run (run.figure, run.state, ...)
    ctl = handarm.HandArmController.from_config("configs/default.yaml")
    qdot, status = ctl.step(t, q)                   # the IK node's controller, one step; status.phase, .alphas
"""
import os
import sys


def _cannot_run_here(error):
    """Why `import handarm` failed in this Python (no numpy, or not the Python the module was built for), and
    the Python to run it in: the python3 first on the PATH is often another one (pyenv's, a venv's)."""
    module = sys.modules.get(__name__ + "._handarm")
    here = f"this Python, {sys.executable} (Python {sys.version.split()[0]})"
    if module is None:
        files = ", ".join(name for name in os.listdir(os.path.dirname(__file__))
                          if name.startswith("_handarm.") and not name.endswith(".pyi"))
        return f"handarm cannot be imported in {here}: {error} (its module: {files}, for the Python its name says)"
    python, version = module._built_for
    return (f"handarm cannot be imported in {here}: {error}. It was built for {python} (Python {version}), with "
            f"that Python's numpy: run it there (PYTHONPATH={os.path.dirname(os.path.dirname(__file__))} {python}), "
            "or install numpy and then handarm (pip install . in the source tree) into this Python")


try:
    from . import _handarm  # needs no numpy (pybind11 imports it at the first array): it says what it was built for
    import numpy  # noqa: F401  (every array of _handarm, and runs.py)
except ImportError as error:
    raise ImportError(_cannot_run_here(error)) from None

from ._handarm import (  # noqa: F401
    ConfigError,
    ControlStatus,
    HandArmController,
    IkResult,
    IkSolver,
    InvalidArgument,
    Model,
    ModelError,
    PoseTask,
    PositionTask,
    SolveOptions,
    SolverSettings,
    Task,
    check,
    ik,
    ik_batch,
    run,
    solvers,
)
from ._handarm import __version__  # noqa: F401  (CMake's project version, as handarm-run --version says it)
from .runs import Run, RunError, read_run, read_table  # noqa: F401

__all__ = [
    "ConfigError", "ControlStatus", "HandArmController", "IkResult", "IkSolver", "InvalidArgument", "Model",
    "ModelError", "PoseTask", "PositionTask", "Run", "RunError", "SolveOptions", "SolverSettings", "Task", "check",
    "ik", "ik_batch", "read_run", "read_table", "run", "solvers",
]
