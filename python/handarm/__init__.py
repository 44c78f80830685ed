"""handarm from Python: robot models, forward kinematics, Jacobians and every IK solver of both papers.

    import handarm, numpy as np
    robot = handarm.Model.from_urdf("configs/robots/puma560.urdf")   # or a robot description .yaml
    T = robot.fk(np.zeros(robot.nq), "link6")                      # 4 x 4 pose in the base frame
    J = robot.jacobian(np.zeros(robot.nq), "link6")                # 6 x nq, linear rows first
    res = handarm.ik(robot, "link6", target=T, solver="dls")       # res.status, res.q, res.iterations

Errors are Python exceptions with the CLI's messages: handarm.ModelError (unknown frame, wrong size, NaN),
handarm.ConfigError (a robot description), ValueError for a bad argument; all derive from ValueError.
handarm.read_run(folder) reads any run folder (run.json and every table, docs/data.md) into numpy arrays.
"""
from ._handarm import (  # noqa: F401
    ConfigError,
    IkResult,
    InvalidArgument,
    Model,
    ModelError,
    ik,
    ik_batch,
    solvers,
)
from .runs import Run, RunError, read_run, read_table  # noqa: F401

__all__ = [
    "ConfigError", "IkResult", "InvalidArgument", "Model", "ModelError", "Run", "RunError", "ik", "ik_batch",
    "read_run", "read_table", "solvers",
]
