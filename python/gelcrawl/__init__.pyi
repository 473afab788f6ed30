"""Type stubs of the public gelcrawl API (gelcrawl/__init__.py has the docstrings)."""

from os import PathLike
from typing import Any, Callable, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union, overload

import numpy as np
import numpy.typing as npt

from ._gelcrawl import SolverError as SolverError
from ._gelcrawl import UnknownKeyError as UnknownKeyError

class PointsFailedWarning(UserWarning): ...

__version__: str
_Path = Union[str, PathLike[str]]
Overrides = Union[Mapping[str, Any], Sequence[str], None]
# a pandas.DataFrame when pandas is installed, else a dict of numpy arrays
Table = Any

class Scenario:
    def __init__(self, source: Union[_Path, Mapping[str, Any], None] = None, overrides: Overrides = None) -> None: ...
    @classmethod
    def default(cls) -> Scenario: ...
    @classmethod
    def from_file(cls, path: _Path, overrides: Overrides = None) -> Scenario: ...
    @classmethod
    def from_dict(cls, d: Mapping[str, Any], overrides: Overrides = None) -> Scenario: ...
    def with_overrides(self, overrides: Overrides = None, **kwargs: Any) -> Scenario: ...
    # a float or int (SI units), a str (a choice, a name, a quantity with a unit), rows of numbers
    def with_values(self, values: Optional[Mapping[str, Any]] = None, **kwargs: Any) -> Scenario: ...
    # float (SI units), int (a count), str, list of rows, or None when the scenario does not use the key
    def get(self, key: str) -> Union[float, int, str, List[List[float]], None]: ...
    @property
    def values(self) -> Dict[str, Any]: ...
    def set_args(self) -> List[str]: ...
    @property
    def name(self) -> str: ...
    @property
    def path(self) -> Optional[str]: ...
    @property
    def overrides(self) -> List[str]: ...
    @property
    def duration_s(self) -> float: ...
    @property
    def sample_interval_s(self) -> float: ...
    def check(self) -> Dict[str, Any]: ...
    def check_report(self) -> str: ...
    def to_toml(self) -> str: ...

class RunResult:
    scenario: str
    cycles: Table
    mean_step_m: Optional[float]
    steady_step_m: Optional[float]
    speed_m_per_s: Optional[float]
    locked: Optional[bool]
    locking: Optional[Dict[str, Any]]
    solver: Optional[Dict[str, Any]]
    derived: Optional[Dict[str, Any]]
    summary: Optional[Dict[str, Any]]
    json: Optional[str]
    samples: Optional[Dict[str, Any]]
    anchor_points: Table
    vtk: Optional[Dict[str, Any]]
    error_estimate: Optional[Dict[str, Any]]
    # sampled arrays (S samples, N elements, N + 1 nodes), SI units
    time_s: npt.NDArray[np.float64]  # (S,) s
    x_m: npt.NDArray[np.float64]  # (S, N+1) m
    velocity_m_s: npt.NDArray[np.float64]  # (S, N+1) m/s
    stuck: npt.NDArray[np.bool_]  # (S, N+1)
    wall_shear_pa: npt.NDArray[np.float64]  # (S, N+1) Pa
    strain: npt.NDArray[np.float64]  # (S, N)
    phi: npt.NDArray[np.float64]  # (S, N)
    axial_stress_pa: npt.NDArray[np.float64]  # (S, N) Pa
    normal_pressure_pa: npt.NDArray[np.float64]  # (S, N) Pa
    centre_m: npt.NDArray[np.float64]  # (S,) m
    length_m: npt.NDArray[np.float64]  # (S,) m
    bath_temperature_k: npt.NDArray[np.float64]  # (S,) K
    gel_temperature_k: npt.NDArray[np.float64]  # (S,) K
    cycle: npt.NDArray[np.uint32]  # (S,) 1-based
    phase: List[str]  # (S,) "swell" / "deswell"
    reference_x_m: npt.NDArray[np.float64]  # (N+1,) m
    element_x_m: npt.NDArray[np.float64]  # (N,) m
    def to_dict(self) -> Optional[Dict[str, Any]]: ...

def run(
    scenario: Union[Scenario, _Path, Mapping[str, Any], None] = None,
    overrides: Overrides = None,
    *,
    samples: bool = True,
    vtk: Optional[_Path] = None,
    progress: Union[bool, Callable[[float, float], Any], None] = False,
    error_estimate: bool = False,
) -> RunResult: ...
def read_recording(path: _Path) -> RunResult: ...
def sweep(
    spec: _Path,
    output: Optional[_Path] = None,
    *,
    jobs: Optional[int] = None,
    retry_failed: bool = False,
    progress: Union[bool, Callable[[int, Optional[int]], Any], None] = False,
    summary: bool = False,
) -> Any: ...

class Comparison:
    points: Table
    optimum: Optional[List[Dict[str, Any]]]
    summary: Dict[str, Any]

def compare(
    scenario: Union[Scenario, _Path, None] = None,
    axes: Union[Mapping[str, Any], Sequence[str], None] = None,
    overrides: Overrides = None,
    *,
    optimum: bool = False,
    dynamic: bool = True,
    jobs: Optional[int] = None,
    reading: str = "corrected",
) -> Comparison: ...

def periodic(
    scenario: Union[Scenario, _Path, Mapping[str, Any], None] = None,
    overrides: Overrides = None,
) -> Dict[str, Any]: ...

def fit(
    calibration: _Path,
    overrides: Overrides = None,
    *,
    check_gradient: bool = False,
    jobs: Optional[int] = None,
) -> Dict[str, Any]: ...

def optimize(
    vary: Union[Mapping[str, Any], Sequence[str], str],
    scenario: Union[Scenario, _Path, Mapping[str, Any], None] = None,
    overrides: Overrides = None,
    *,
    goal: str = "step",
    steady: str = "lsq",
    grid: int = 5,
    xtol: float = 0.005,
    max_local: int = 40,
    jobs: Optional[int] = None,
) -> Dict[str, Any]: ...

def validate(
    scenario: Union[Scenario, _Path, None] = None,
    overrides: Overrides = None,
    *,
    jobs: Optional[int] = None,
) -> List[Dict[str, Any]]: ...
