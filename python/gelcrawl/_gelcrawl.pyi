"""Type stubs of the Rust extension gelcrawl._gelcrawl (python/src/lib.rs). The public API is
gelcrawl/__init__.py (and __init__.pyi); these functions are its building blocks."""

from os import PathLike
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

_Path = Union[str, PathLike[str]]

class SolverError(RuntimeError):
    """The time integration failed; the message is the CLI's (where and what to try)."""

    t_min: float
    t_s: float
    cycle: int
    phase: str
    method: str
    reason: str
    hint: str

class UnknownKeyError(KeyError, ValueError):
    """A scenario key the schema does not know; the message is the library's "did you mean"."""

# a typed value: a float or int (SI units), a str, or rows of numbers (SI units)
_Value = Union[float, int, str, Sequence[Sequence[float]]]

class Scenario:
    def __init__(self, path: Optional[_Path] = None, overrides: Sequence[str] = ()) -> None: ...
    @staticmethod
    def from_json(json: str, overrides: Sequence[str] = ()) -> Scenario: ...
    def with_overrides(self, overrides: Sequence[str]) -> Scenario: ...
    def with_values(self, values: Union[Mapping[str, _Value], Sequence[Tuple[str, _Value]]]) -> Scenario: ...
    def get(self, key: str) -> Union[float, int, str, List[List[float]], None]: ...
    @property
    def values(self) -> List[Tuple[str, Any]]: ...
    def set_args(self) -> List[str]: ...
    def state(self) -> Tuple[str, str, Optional[str], List[str], List[Tuple[str, Any]]]: ...
    @staticmethod
    def restore(text: str, source: str, path: Optional[_Path], overrides: Sequence[str], values: Sequence[Tuple[str, Any]]) -> Scenario: ...
    @property
    def name(self) -> str: ...
    @property
    def path(self) -> Optional[str]: ...
    @property
    def overrides(self) -> List[str]: ...
    @property
    def source_text(self) -> str: ...
    @property
    def source(self) -> str: ...
    @property
    def duration_s(self) -> float: ...
    @property
    def sample_interval_s(self) -> float: ...
    def to_toml(self) -> str: ...
    def check_json(self) -> str: ...
    def check_report(self) -> str: ...

def _run(
    scenario: Scenario,
    samples: bool = True,
    vtk: Optional[_Path] = None,
    progress: Optional[Callable[[float, float], Any]] = None,
) -> Dict[str, Any]: ...
def _read_recording(path: _Path) -> Dict[str, Any]: ...
def _sweep(
    file: _Path,
    output: _Path,
    jobs: Optional[int] = None,
    retry_failed: bool = False,
    progress: Optional[Callable[[int, Optional[int]], Any]] = None,
) -> Tuple[str, Optional[str]]: ...
# overrides: --set strings and (key, typed value) pairs, in order
def _compare(
    file: Optional[_Path] = None,
    overrides: Optional[Sequence[Union[str, Tuple[str, _Value]]]] = None,
    axes: Sequence[str] = (),
    optimum: bool = False,
    dynamic: bool = True,
    jobs: Optional[int] = None,
    reading: str = "corrected",
) -> Tuple[str, Optional[str]]: ...
def _periodic(scenario: Scenario) -> str: ...
def _error_estimate(scenario: Scenario) -> str: ...
def _fit(
    file: _Path,
    overrides: Optional[Sequence[Union[str, Tuple[str, _Value]]]] = None,
    check_gradient: bool = False,
    jobs: Optional[int] = None,
) -> str: ...
def _optimize(
    scenario: Scenario,
    vary: Sequence[str],
    goal: str = "step",
    steady: str = "lsq",
    grid: int = 5,
    xtol: float = 0.005,
    max_local: int = 40,
    jobs: Optional[int] = None,
) -> str: ...
def _validate(
    file: Optional[_Path] = None,
    overrides: Optional[Sequence[Union[str, Tuple[str, _Value]]]] = None,
    jobs: Optional[int] = None,
) -> str: ...
def version() -> str: ...
