from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

Array = npt.NDArray[np.float64]

Overrides = Union[None, Mapping[str, Any], Sequence[str]]
Frame = Union[str, int]  # a frame name, or its Model.frame_index

__version__: str  # the project's version, as handarm-run --version says it
_built_for: Tuple[str, str]  # the Python the module was built for, and its version

class ModelError(ValueError): ...

class ConfigError(ValueError):
    """A config or robot description error; str() is the CLI's message (FILE:LINE:COL: KEY: message)."""
    file: Optional[str]
    line: Optional[int]
    column: Optional[int]
    key: Optional[str]
    message: str

class InvalidArgument(ValueError): ...

class Model:
    @staticmethod
    def from_urdf(path: str) -> "Model": ...
    @staticmethod
    def from_urdf_string(xml: str) -> "Model": ...
    @property
    def name(self) -> str: ...
    @property
    def nq(self) -> int: ...
    @property
    def joint_names(self) -> List[str]: ...
    @property
    def frame_names(self) -> List[str]: ...
    @property
    def groups(self) -> Dict[str, List[int]]: ...
    @property
    def lower(self) -> Array: ...
    @property
    def upper(self) -> Array: ...
    def frame_index(self, name: str) -> int:
        """The index of a frame, which fk, jacobian and fk_jacobian take in place of its name."""
        ...
    def fk(self, q: npt.ArrayLike, frame: Frame, out: Optional[Array] = None) -> Array:
        """The frame's pose in the base frame at q (4 x 4); written into `out` and returned if given."""
        ...
    def jacobian(self, q: npt.ArrayLike, frame: Frame, point: npt.ArrayLike | None = None,
                 out: Optional[Array] = None) -> Array:
        """The geometric Jacobian (6 x nq, linear rows first, base frame); into `out` if given."""
        ...
    def fk_jacobian(self, q: npt.ArrayLike, frame: Frame, point: npt.ArrayLike | None = None,
                    out: Optional[Tuple[Array, Array]] = None) -> Tuple[Array, Array]:
        """(T 4 x 4, J 6 x nq) from one forward kinematics; written into out = (T, J) and returned if given
        (float64, C or Fortran order, contiguous, writeable): the fastest FK + Jacobian call."""
        ...

class SolveOptions:
    """ik::SolveOptions: tolerances, limits, restarts and time budget of a solve; keyword-only, C++ defaults."""
    position_tolerance: float
    orientation_tolerance: float
    max_iterations: Optional[int]
    respect_position_limits: bool
    max_backtracks: int
    stuck_step: float
    escape_perturbation: float
    max_escapes: int
    stall_decrease: float
    stall_iterations: Optional[int]
    restarts: int
    time_budget_us: float
    seed: int
    def __init__(
        self,
        *,
        position_tolerance: float = 1e-6,
        orientation_tolerance: float = 1e-6,
        max_iterations: Optional[int] = None,
        respect_position_limits: bool = True,
        max_backtracks: int = 0,
        stuck_step: float = 1e-12,
        escape_perturbation: float = 0.1,
        max_escapes: int = 3,
        stall_decrease: float = 0.1,
        stall_iterations: Optional[int] = None,
        restarts: int = 2147483647,
        time_budget_us: float = 20000.0,
        seed: int = 1,
    ) -> None: ...

class SolverSettings:
    """The solver parameters of handarm-kin ik's flags and a config's controller keys (ik::SolverSettings)."""
    max_step: Optional[float]
    max_joint_step: float
    increment_evaluation: str
    switch_distance: float
    gain_directions: int
    def __init__(self, *, max_step: Optional[float] = None, max_joint_step: float = 0.7853981633974483,
                 increment_evaluation: str = "every_iteration", switch_distance: float = 0.005,
                 gain_directions: int = 3) -> None: ...

class Task:
    """What a solve drives to its target: a point fixed in a frame (ik::Task); weights are K_E."""
    @property
    def dimension(self) -> int: ...
    @property
    def frame(self) -> str: ...
    @property
    def point(self) -> Array: ...
    weights: Array

class PositionTask(Task):
    def __init__(self, robot: Model, frame: Frame, point: Optional[npt.ArrayLike] = None,
                 weights: Optional[npt.ArrayLike] = None) -> None: ...

class PoseTask(Task):
    def __init__(self, robot: Model, frame: Frame, point: Optional[npt.ArrayLike] = None,
                 weights: Optional[npt.ArrayLike] = None) -> None: ...

class IkResult(Tuple[str, Array, int, int, float, float, float, str, Optional[Dict[str, Array]]]):
    """A named tuple (a struct sequence, as os.stat_result)."""
    @property
    def status(self) -> str: ...
    @property
    def q(self) -> Array: ...
    @property
    def iterations(self) -> int: ...
    @property
    def restarts(self) -> int: ...
    @property
    def position_error(self) -> float: ...
    @property
    def orientation_error(self) -> float: ...
    @property
    def time_us(self) -> float: ...
    @property
    def message(self) -> str: ...
    @property
    def trace(self) -> Optional[Dict[str, Array]]:
        """With ik(..., trace=True): iteration, q, error, position_error, orientation_error per iterate."""
        ...

def solvers() -> List[str]: ...
def ik(
    robot: Model,
    frame: Union[Frame, Task],
    target: npt.ArrayLike,
    solver: str = "dls",
    q0: Optional[npt.ArrayLike] = None,
    position_only: bool = False,
    max_step: Optional[float] = None,
    switch_distance: Optional[float] = None,
    point: Optional[npt.ArrayLike] = None,
    *,
    options: Optional[SolveOptions] = None,
    settings: Optional[SolverSettings] = None,
    trace: bool = False,
    position_tolerance: float = ...,
    orientation_tolerance: float = ...,
    max_iterations: Optional[int] = ...,
    respect_position_limits: bool = ...,
    max_backtracks: int = ...,
    stuck_step: float = ...,
    escape_perturbation: float = ...,
    max_escapes: int = ...,
    stall_decrease: float = ...,
    stall_iterations: Optional[int] = ...,
    restarts: int = ...,
    time_budget_us: float = ...,
    seed: int = ...,
    max_joint_step: float = ...,
    increment_evaluation: str = ...,
) -> IkResult: ...
class IkSolver:
    """ik() prepared for one frame (or Task) and its options; solve() per target."""
    def __init__(
        self,
        robot: Model,
        frame: Union[Frame, Task],
        solver: str = "dls",
        position_only: bool = False,
        max_step: Optional[float] = None,
        switch_distance: Optional[float] = None,
        point: Optional[npt.ArrayLike] = None,
        *,
        options: Optional[SolveOptions] = None,
        settings: Optional[SolverSettings] = None,
        **keywords: Any,
    ) -> None: ...
    def solve(self, target: npt.ArrayLike, q0: Optional[npt.ArrayLike] = None) -> IkResult: ...
    @property
    def solver(self) -> str: ...
    @property
    def pose(self) -> bool: ...

def ik_batch(
    robot: Model,
    frame: Union[Frame, Task],
    targets: npt.ArrayLike,
    seeds: Optional[npt.ArrayLike] = None,
    solver: str = "dls",
    position_only: bool = False,
    max_step: Optional[float] = None,
    switch_distance: Optional[float] = None,
    point: Optional[npt.ArrayLike] = None,
    *,
    options: Optional[SolveOptions] = None,
    settings: Optional[SolverSettings] = None,
    **keywords: Any,
) -> Dict[str, Any]: ...

class ControlStatus:
    """What one HandArmController.step did."""
    @property
    def phase(self) -> str: ...
    @property
    def alpha1(self) -> float: ...
    @property
    def alpha2(self) -> float: ...
    @property
    def alpha3(self) -> float: ...
    @property
    def alphas(self) -> Tuple[float, float, float]: ...

class HandArmController:
    """The velocity-level controller of a run config, as its IK node runs it."""
    def __init__(self, config: str, overrides: Overrides = None) -> None: ...
    @staticmethod
    def from_config(config: str, overrides: Overrides = None) -> "HandArmController": ...
    def step(self, t: float, q: npt.ArrayLike) -> Tuple[Array, ControlStatus]: ...
    def goal(self, t: float) -> Array: ...
    def reset(self) -> None: ...
    @property
    def period(self) -> float: ...
    @property
    def behaviour(self) -> str: ...
    @property
    def task_dimension(self) -> int: ...
    @property
    def nq(self) -> int: ...
    @property
    def joint_names(self) -> List[str]: ...
    @property
    def initial_q(self) -> Array: ...
    @property
    def duration(self) -> float: ...

def check(config: str, overrides: Overrides = None, allow_network: bool = False) -> str: ...
def run(config: str, overrides: Overrides = None, output: str = "", run_id: str = "", lcmlog: bool = False,
        quiet: bool = False) -> Any:
    """A handarm.Run (handarm.runs.Run) of the folder the run wrote; quiet: nothing printed."""
    ...
