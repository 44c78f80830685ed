from typing import Any, Dict, List, Optional

import numpy as np
import numpy.typing as npt

Array = npt.NDArray[np.float64]

class ModelError(ValueError): ...
class ConfigError(ValueError): ...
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
    def fk(self, q: npt.ArrayLike, frame: str) -> Array: ...
    def jacobian(self, q: npt.ArrayLike, frame: str, point: npt.ArrayLike | None = None) -> Array: ...

class IkResult:
    status: str
    q: Array
    iterations: int
    restarts: int
    position_error: float
    orientation_error: float
    time_us: float
    message: str

def solvers() -> List[str]: ...
def ik(
    robot: Model,
    frame: str,
    target: npt.ArrayLike,
    solver: str = "dls",
    q0: Optional[npt.ArrayLike] = None,
    position_only: bool = False,
    max_step: Optional[float] = None,
    switch_distance: Optional[float] = None,
    point: npt.ArrayLike = ...,
    *,
    position_tolerance: float = ...,
    orientation_tolerance: float = ...,
    max_iterations: int = ...,
    respect_position_limits: bool = ...,
    max_backtracks: int = ...,
    stuck_step: float = ...,
    escape_perturbation: float = ...,
    max_escapes: int = ...,
    stall_decrease: float = ...,
    stall_iterations: int = ...,
    restarts: int = ...,
    time_budget_us: float = ...,
    seed: int = ...,
) -> IkResult: ...
def ik_batch(
    robot: Model,
    frame: str,
    targets: npt.ArrayLike,
    seeds: Optional[npt.ArrayLike] = None,
    solver: str = "dls",
    position_only: bool = False,
    max_step: Optional[float] = None,
    switch_distance: Optional[float] = None,
    point: npt.ArrayLike = ...,
    **options: Any,
) -> Dict[str, Any]: ...
