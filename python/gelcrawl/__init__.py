"""gelcrawl: the hydrogel crawler simulator (Vernerey & Shen 2017) in-process from Python.

A PNIPAAm cylinder squeezed into a ratcheted channel swells when cooled and shrinks when
heated; asymmetric wall friction turns that breathing into forward steps. This package calls
the gelcrawl Rust library (the same code as the ``gelcrawl`` command line) in-process, with
the GIL released while it computes, and returns numpy arrays (pandas DataFrames when pandas is
installed). SI units throughout: metres, seconds, pascals, kelvin.

Example::

    import gelcrawl
    s = gelcrawl.Scenario()                          # the paper's c = 0.67, s/w = 0.5
    r = gelcrawl.run(s.with_overrides({"schedule.cycles": 2}))
    r.cycles                                         # one row per cycle: step_m, ...
    r.time_s, r.x_m                                  # samples, samples x nodes

Entry points: :class:`Scenario`, :func:`run`, :func:`read_recording`, :func:`sweep`,
:func:`compare`, :func:`periodic`, :func:`fit`, :func:`optimize`; errors: ``ValueError`` (bad input, the CLI's message naming the field) and
:class:`SolverError` (the integration failed; where: ``t_min``, ``cycle``, ``phase``); failed
points of a sweep or comparison are rows with their error and a :class:`PointsFailedWarning`.
Ctrl-C raises ``KeyboardInterrupt`` within a second in every call that simulates; for
:func:`sweep` and :func:`compare` its ``partial`` attribute is the table of the points that
finished.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
import warnings
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _gelcrawl
from ._gelcrawl import SolverError, UnknownKeyError

__all__ = [
    "Scenario",
    "RunResult",
    "SolverError",
    "UnknownKeyError",
    "PointsFailedWarning",
    "run",
    "read_recording",
    "sweep",
    "compare",
    "Comparison",
    "periodic",
    "fit",
    "optimize",
    "validate",
    "__version__",
]

__version__: str = _gelcrawl.version()

PathLike = Union[str, "os.PathLike[str]"]
Overrides = Union[Mapping[str, Any], Sequence[str], None]

try:  # optional: DataFrames
    import pandas as _pd
except ImportError:  # pragma: no cover - exercised without pandas
    _pd = None


class PointsFailedWarning(UserWarning):
    """Some points of a :func:`sweep` or :func:`compare` failed. The call still returns every
    row: a failed point's row carries its error (the sweep's ``status`` "failed" and
    ``message``; the comparison's ``dynamic_error``). The message is the CLI's (the failed
    points with their axis values and errors). ``warnings.simplefilter("error",
    gelcrawl.PointsFailedWarning)`` turns it into an exception."""


def _plain(v: Any, key: str) -> Any:
    """The Python value of the dict entry ``key``: a numpy scalar (int64, float32, bool_...) or
    0-d array as its Python number or bool; None, NaN and infinities are refused with a
    ValueError naming the key and the value."""
    if isinstance(v, np.ndarray) and v.ndim == 0:
        v = v.item()
    if isinstance(v, np.generic):
        v = v.item()
    if v is None:
        raise ValueError(
            f"{key} = None: expected a number, a bool or a string (a quantity may carry its unit, "
            'e.g. "3 min"); leave the key out for its default'
        )
    if isinstance(v, float) and not math.isfinite(v):
        raise ValueError(f"{key} = {v!r}: expected a finite number")
    return v


def _plain_tree(d: Any, key: str) -> Any:
    """A scenario dict (sections of keys, any depth) with every value made :func:`_plain`, for
    ``json.dumps``; ``key`` is the dotted path so far (for messages)."""
    if isinstance(d, Mapping):
        return {k: _plain_tree(v, f"{key}.{k}" if key else str(k)) for k, v in d.items()}
    if isinstance(d, (list, tuple)) or (isinstance(d, np.ndarray) and d.ndim > 0):
        return [_plain_tree(v, f"{key}[{i}]") for i, v in enumerate(d)]
    return _plain(d, key or "the scenario")


def _typed(values: Mapping[str, Any]) -> List[Tuple[str, Any]]:
    """A dict of dotted keys into the typed values of :meth:`Scenario.with_values`: ``(key,
    value)`` pairs in order, numpy scalars and arrays as Python numbers and lists; None, NaN
    and infinities refused with a ValueError naming the key and the value."""
    out = []
    for k, v in values.items():
        if isinstance(v, (list, tuple)) or (isinstance(v, np.ndarray) and v.ndim > 0):
            out.append((str(k), _plain_tree(v, str(k))))
        else:
            out.append((str(k), _plain(v, str(k))))
    return out


def _overrides(overrides: Overrides) -> List[Union[str, Tuple[str, Any]]]:
    """``{"friction.s_over_w": 0.3, "schedule.t_cold": "3 min"}`` into typed values (``(key,
    value)`` pairs, :func:`_typed`), ``["key=value", ...]`` (or one string) into the ``--set
    KEY=VALUE`` strings of the CLI, as given."""
    if overrides is None:
        return []
    if isinstance(overrides, str):
        return [overrides]
    if isinstance(overrides, Mapping):
        return list(_typed(overrides))
    return [str(o) for o in overrides]


def _apply(s: "_gelcrawl.Scenario", overrides: Overrides) -> "_gelcrawl.Scenario":
    """``s`` with ``overrides``: a dict as typed values (``Scenario::with``), strings as
    ``--set`` overrides."""
    if isinstance(overrides, Mapping):
        typed = _typed(overrides)
        return s.with_values(typed) if typed else s
    strings = [o for o in _overrides(overrides) if isinstance(o, str)]
    return s.with_overrides(strings) if strings else s


def _axes(axes: Union[Mapping[str, Any], Sequence[str], None]) -> List[Union[str, Tuple[str, Any]]]:
    """``{"geometry.confinement": [0.25, 0.5]}`` (a list, tuple or array of values; or the
    CLI's value text such as ``"0.25,0.5"`` or ``"0.1:1:10"``) into ``(key, values)`` pairs of
    Python numbers and strings, which the extension writes as the CLI's ``--axis KEY=VALUES``
    (numbers in the library's shortest exact form); ``["KEY=VALUES", ...]`` as given."""
    if axes is None:
        return []
    if isinstance(axes, str):
        return [axes]
    if isinstance(axes, Mapping):
        out: List[Union[str, Tuple[str, Any]]] = []
        for k, v in axes.items():
            if isinstance(v, (list, tuple)) or (isinstance(v, np.ndarray) and v.ndim > 0):
                if len(v) == 0:
                    raise ValueError(f"axes[{k!r}] is empty: expected at least one value")
                out.append((str(k), [_plain(x, f"axes[{k!r}][{i}]") for i, x in enumerate(v)]))
            else:
                out.append((str(k), _plain(v, f"axes[{k!r}]")))
        return out
    return [str(a) for a in axes]


def _table(columns: Dict[str, Any]) -> Any:
    """A DataFrame when pandas is installed, else the dict of numpy arrays itself."""
    if _pd is not None:
        return _pd.DataFrame(columns)
    return columns


def _columns(rows: Sequence[Mapping[str, Any]]) -> Dict[str, np.ndarray]:
    """Rows (dicts) to columns (numpy arrays; None becomes NaN in a float column)."""
    keys: List[str] = []
    for r in rows:
        for k in r:
            if k not in keys:
                keys.append(k)
    out: Dict[str, np.ndarray] = {}
    for k in keys:
        vals = [r.get(k) for r in rows]
        if all(isinstance(v, (int, float)) and not isinstance(v, bool) or v is None for v in vals) and any(
            isinstance(v, float) or v is None for v in vals
        ):
            out[k] = np.array([np.nan if v is None else float(v) for v in vals], dtype=float)
        else:
            out[k] = np.array(vals)
    return out


class Scenario:
    """A scenario: the embedded default, a TOML file, or a dict laid out like one, with
    ``--set`` overrides and typed values.

    ``Scenario()`` is the paper's experiment (c = 0.67, s/w = 0.5); ``Scenario("my.toml")``
    reads a file; ``Scenario({"friction": {"s_over_w": 0.3}})`` takes a dict (every key is
    optional, as in a file; quantities as SI numbers or unit strings like ``"3 min"``).
    ``overrides`` is a dict of dotted keys (``{"friction.s_over_w": 0.3, "schedule.t_cold":
    "3 min"}``: typed values, as :meth:`with_values` sets them) or a list of ``"key=value"``
    strings (the CLI's ``--set`` syntax). Bad input raises ``ValueError`` with the CLI's
    message, naming the field, the value and the valid range; an unknown key
    :class:`UnknownKeyError`.
    """

    def __init__(self, source: Union[PathLike, Mapping[str, Any], None] = None, overrides: Overrides = None):
        strings = [] if isinstance(overrides, Mapping) else _overrides(overrides)
        if isinstance(source, _gelcrawl.Scenario):
            s = source.with_overrides(strings)
        elif isinstance(source, Mapping):
            text = json.dumps(_plain_tree(source, ""), allow_nan=False)
            s = _gelcrawl.Scenario.from_json(text, strings)
        else:
            path = None if source is None else os.fspath(source)
            s = _gelcrawl.Scenario(path, strings)
        self._s = _apply(s, overrides) if isinstance(overrides, Mapping) else s

    @classmethod
    def default(cls) -> "Scenario":
        """The embedded default scenario (the paper's c = 0.67, s/w = 0.5 experiment)."""
        return cls()

    @classmethod
    def from_file(cls, path: PathLike, overrides: Overrides = None) -> "Scenario":
        """The scenario TOML file ``path``."""
        return cls(path, overrides)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], overrides: Overrides = None) -> "Scenario":
        """A scenario from a dict laid out like a scenario file."""
        return cls(d, overrides)

    def with_overrides(self, overrides: Overrides = None, **kwargs: Any) -> "Scenario":
        """A copy with more overrides: a dict of dotted keys (typed values, as
        :meth:`with_values`) or ``"key=value"`` strings (the CLI's ``--set``)."""
        new = object.__new__(Scenario)
        new._s = _apply(_apply(self._s, overrides), kwargs or None)
        return new

    def with_values(self, values: Optional[Mapping[str, Any]] = None, **kwargs: Any) -> "Scenario":
        """A copy with typed values set, in order, by the library's ``Scenario::with`` (no text
        in between): ``{"friction.s_over_w": 0.3, "schedule.t_cold": "3 min",
        "schedule.waveform": "sine"}``. A float or int is a number in SI units, a str a choice,
        a name or a quantity with its unit, a list of rows of numbers a table (e.g.
        ``schedule.table``, rows in SI units). The scenario, and the first error, are those of
        ``--set`` overrides of the same values: a value out of range is a ``ValueError`` naming
        the key, the value and the range; a bool or another type a ``TypeError`` naming the key;
        an unknown key :class:`UnknownKeyError` (with the library's "did you mean"). Typed values
        apply after the string overrides, whatever the order of the calls."""
        new = object.__new__(Scenario)
        new._s = self._s.with_values(_typed(dict(values or {}, **kwargs)))
        return new

    def get(self, key: str) -> Any:
        """The value of the dotted key ``key`` (``"friction.s_over_w"``) in the resolved
        scenario: a float in SI units (an int for a count such as ``schedule.cycles``), a str
        (a choice or a name), a list of rows (a table), or None when the scenario does not use
        the key (``friction.mu_plus`` under the ratchet law). An unknown key raises
        :class:`UnknownKeyError` (a ``KeyError`` and a ``ValueError``) with the library's "did
        you mean"."""
        return self._s.get(key)

    @property
    def values(self) -> Dict[str, Any]:
        """The typed values set (:meth:`with_values`, dict overrides), in order, as given to the
        library: numbers in SI units, texts, tables."""
        return dict(self._s.values)

    def set_args(self) -> List[str]:
        """The overrides and the typed values as the ``--set KEY=VALUE`` texts of ``gelcrawl run
        FILE --set ...`` that give exactly this scenario (numbers in their shortest exact form,
        texts as TOML strings)."""
        return list(self._s.set_args())

    @property
    def name(self) -> str:
        """The scenario's name."""
        return self._s.name

    @property
    def path(self) -> Optional[str]:
        """The file it was read from (None for the default or a dict)."""
        p = self._s.path
        return None if p is None else str(p)

    @property
    def overrides(self) -> List[str]:
        """The ``"key=value"`` string overrides applied, in order (dict overrides are typed
        values: :attr:`values`)."""
        return list(self._s.overrides)

    @property
    def duration_s(self) -> float:
        """Simulated duration of a run [s]."""
        return self._s.duration_s

    @property
    def sample_interval_s(self) -> float:
        """Time between the samples of the sampled fields [s] (``output.sample_interval``)."""
        return self._s.sample_interval_s

    def check(self) -> Dict[str, Any]:
        """The derived quantities (what ``gelcrawl check`` reports), SI units: confinement,
        phi0, phi_c, reference length L0, equilibrium strains, friction coefficients..."""
        return json.loads(self._s.check_json())

    def check_report(self) -> str:
        """The ``gelcrawl check`` report as text (cm, min, kPa)."""
        return self._s.check_report()

    def to_toml(self) -> str:
        """The scenario fully resolved (defaults filled in, overrides applied, SI units)."""
        return self._s.to_toml()

    def __repr__(self) -> str:
        return repr(self._s)

    def __reduce__(self):
        # pickling: the source text (not the file read again), the overrides and the typed values
        return (_restore_scenario, tuple(self._s.state()))


def _restore_scenario(text: str, source: str, path: Any, overrides: List[str], values: Any) -> Scenario:
    """The :class:`Scenario` of a pickled state (``Scenario.__reduce__``)."""
    new = object.__new__(Scenario)
    new._s = _gelcrawl.Scenario.restore(text, source, path, overrides, values)
    return new


@dataclass
class RunResult:
    """What a run (or a recording read back) gives.

    Per cycle: ``cycles`` (DataFrame, or dict of arrays without pandas; columns as in
    ``gelcrawl run --json``: index, step_m, centre_m, length_m, alpha_swell, ...).
    Summary: ``mean_step_m``, ``steady_step_m`` (fit over cycles 2..), ``speed_m_per_s``,
    ``locked`` and ``locking`` (the evidence), ``solver`` (statistics), ``derived``.
    Sampled every ``output.sample_interval`` (arrays; S samples, N elements, N + 1 nodes):
    ``time_s`` (S) [s], ``x_m`` node positions (S x N+1) [m], ``velocity_m_s`` (S x N+1)
    [m/s], ``stuck`` (S x N+1, bool: the locking verdict's test, ``velocity_m_s == 0`` under
    the exact stick law), ``wall_shear_pa`` (S x N+1) [Pa] (the wall's stress on the gel along
    +x; at a node at rest, the static reaction that balances it), ``strain`` lambda - 1
    (S x N), ``phi`` polymer fraction (S x N), ``axial_stress_pa`` and ``normal_pressure_pa``
    (S x N) [Pa], ``centre_m``, ``length_m``, ``bath_temperature_k``, ``gel_temperature_k``,
    ``cycle`` (1-based), ``phase`` (S), ``reference_x_m`` (N+1) and ``element_x_m`` (N) [m],
    and ``anchor_points`` (a table: sample, time_s, reference_m, position_m, alpha,
    extending). ``json`` is the document ``gelcrawl run --json`` prints (None for a
    recording); ``vtk`` says what ``run(..., vtk=DIR)`` wrote; ``error_estimate`` is
    ``run(..., error_estimate=True)``'s estimate (the CLI's ``error_estimate`` object), else
    None.
    """

    scenario: str
    cycles: Any
    mean_step_m: Optional[float]
    steady_step_m: Optional[float]
    speed_m_per_s: Optional[float]
    locked: Optional[bool]
    locking: Optional[Dict[str, Any]]
    solver: Optional[Dict[str, Any]]
    derived: Optional[Dict[str, Any]]
    summary: Optional[Dict[str, Any]]
    json: Optional[str]
    samples: Optional[Dict[str, Any]] = field(default=None, repr=False)
    anchor_points: Any = field(default=None, repr=False)
    vtk: Optional[Dict[str, Any]] = None
    error_estimate: Optional[Dict[str, Any]] = None

    def __getattr__(self, name: str) -> Any:
        # the sampled arrays as attributes: r.time_s, r.x_m, r.strain...
        samples = self.__dict__.get("samples")
        if samples is not None and name in samples:
            return samples[name]
        raise AttributeError(name)

    def __dir__(self) -> Iterable[str]:
        return list(super().__dir__()) + list((self.__dict__.get("samples") or {}).keys())

    def to_dict(self) -> Dict[str, Any]:
        """The summary as ``gelcrawl run --json`` gives it (None for a recording)."""
        return None if self.summary is None else json.loads(self.json)


def _progress_bar(progress: Union[bool, Callable[..., Any], None], total: float, unit: str):
    """(callback, close) for a progress option: False/None off, True a tqdm bar (if tqdm is
    installed; ``tqdm.auto`` picks the notebook widget), or a callable(done, total)."""
    if progress is None or progress is False:
        return None, lambda: None
    if callable(progress) and progress is not True:
        return progress, lambda: None
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return None, lambda: None
    bar = tqdm(total=total, unit=unit)

    def update(done, _total):
        bar.n = round(done, 1) if unit == "s" else done
        bar.refresh()

    return update, bar.close


def run(
    scenario: Union[Scenario, PathLike, Mapping[str, Any], None] = None,
    overrides: Overrides = None,
    *,
    samples: bool = True,
    vtk: Optional[PathLike] = None,
    progress: Union[bool, Callable[[float, float], Any], None] = False,
    error_estimate: bool = False,
) -> RunResult:
    """Simulate a scenario (a :class:`Scenario`, a path, a dict, or None for the default)
    with optional overrides; returns a :class:`RunResult`.

    ``error_estimate``: also estimate the discretisation error of the steady step, the
    settled step and the last cycle's eps_max, as ``gelcrawl run --error-estimate``
    (docs/model.md §11 "Error estimate"): ``RunResult.error_estimate`` is then the CLI's
    ``error_estimate`` object (a dict), computed from the unsampled run and re-runs at N/2
    elements and at a 10x looser tolerance (about 2.5 times the run's cost).

    ``samples``: also sample the fields every ``output.sample_interval`` (the recording's
    samples; False runs exactly what ``gelcrawl run`` runs, with no sampling). ``vtk``: write
    the ParaView series to this directory, as ``gelcrawl run --vtk DIR``. ``progress``: True
    for a tqdm bar (simulated seconds), a callable ``f(t_s, end_s)``, or False. The GIL is
    released while the library integrates; Ctrl-C raises KeyboardInterrupt. Raises
    ``ValueError`` for bad input and :class:`SolverError` when the integration fails.
    """
    s = scenario if isinstance(scenario, Scenario) else Scenario(scenario)
    if overrides:
        s = s.with_overrides(overrides)
    callback, close = _progress_bar(progress, s.duration_s, "s")
    try:
        out = _gelcrawl._run(s._s, samples, None if vtk is None else os.fspath(vtk), callback)
    finally:
        close()
    result = _result_of_run(out)
    if error_estimate:
        result.error_estimate = json.loads(_gelcrawl._error_estimate(s._s))
    return result


def _result_of_run(out: Dict[str, Any]) -> RunResult:
    summary = out["summary"]
    smp = out["samples"]
    return RunResult(
        scenario=summary["scenario"],
        cycles=_table(_columns(summary["cycles"])),
        mean_step_m=summary["mean_step_m"],
        steady_step_m=summary["mean_step_steady_m"],
        speed_m_per_s=summary["speed_m_per_s"],
        locked=summary["locked"],
        locking=summary["locking"],
        solver=summary["solver"],
        derived=summary["derived"],
        summary=summary,
        json=out["json"],
        samples=smp,
        anchor_points=None if smp is None else _table(smp["anchor_points"]),
        vtk=out["vtk"],
    )


def read_recording(path: PathLike) -> RunResult:
    """Read a recording written by ``gelcrawl run -o FILE.mcap`` into a :class:`RunResult`:
    the sampled fields (the same arrays as :func:`run`), the per-cycle table from the
    recorded cycle ends (index, t_s, centre_m, step_m) and the mean step. Fields a recording
    does not hold (solver statistics, locking evidence) are None."""
    out = _gelcrawl._read_recording(os.fspath(path))
    meta = dict(out["metadata"])
    smp = out["samples"]
    return RunResult(
        scenario=meta.get("scenario_name", ""),
        cycles=_table(out["cycles"]),
        mean_step_m=out["mean_step_m"],
        steady_step_m=None,
        speed_m_per_s=None,
        locked=None,
        locking=None,
        solver=None,
        derived=None,
        summary=None,
        json=None,
        samples=smp,
        anchor_points=_table(smp["anchor_points"]),
        vtk={"metadata": meta},
    )


def _read_csv(path: str) -> Any:
    if _pd is not None:
        return _pd.read_csv(path)
    import csv

    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    cols: Dict[str, np.ndarray] = {}
    for k in rows[0].keys() if rows else []:
        vals = [r[k] for r in rows]
        try:
            cols[k] = np.array([float(v) if v != "" else np.nan for v in vals])
        except ValueError:
            cols[k] = np.array(vals)
    return cols


def _by_point(table: Any) -> Any:
    """The rows of a sweep CSV in grid order (an interrupted sweep's CSV is in the order the
    points finished)."""
    if _pd is not None:
        return table.sort_values("point", ignore_index=True) if "point" in table else table
    if "point" not in table:
        return table
    order = np.argsort(table["point"], kind="stable")
    return {k: v[order] for k, v in table.items()}


def _partial_csv(path: str) -> Any:
    """The rows an interrupted sweep recorded in its CSV, in grid order (an empty table when
    it stopped before writing the CSV's header)."""
    try:
        return _by_point(_read_csv(path))
    except Exception:  # no CSV yet, or not even its header: nothing finished
        return _table({})


def _warn_failed(message: Optional[str]) -> None:
    if message is not None:
        # stacklevel 3: the user's call of sweep() / compare()
        warnings.warn(PointsFailedWarning(message), stacklevel=3)


def sweep(
    spec: PathLike,
    output: Optional[PathLike] = None,
    *,
    jobs: Optional[int] = None,
    retry_failed: bool = False,
    progress: Union[bool, Callable[[int, Optional[int]], Any], None] = False,
    summary: bool = False,
):
    """Run a design study: every point of the sweep file ``spec`` (a ``.sweep.toml``; see
    scenarios/paper-fig8b.sweep.toml) on ``jobs`` threads (None: all cores), exactly as
    ``gelcrawl sweep SPEC -o OUTPUT``; returns the CSV as a DataFrame (dict of arrays
    without pandas), and with ``summary=True`` also the summary dict. Without ``output`` the
    CSV goes to a temporary directory; with it, an existing CSV is resumed.

    A point that fails is a row like the others, with status "failed" and its error in
    ``message``: the call returns every row and warns with :class:`PointsFailedWarning` (the
    CLI's message: the failed points, their axis values and errors; the summary's
    ``failures`` list them too). Ctrl-C raises ``KeyboardInterrupt`` within a second (the
    running points stop at their next solver step), its ``partial`` attribute the table of the
    points recorded so far in grid order (the rows of the CSV, which a rerun with the same
    ``output`` resumes)."""
    with tempfile.TemporaryDirectory() as tmp:
        csv_path = os.fspath(output) if output is not None else os.path.join(tmp, "sweep.csv")
        user, close = None, lambda: None
        if progress is True:
            try:
                from tqdm.auto import tqdm

                bar = None

                def user(done, total):
                    nonlocal bar
                    if total is not None:
                        bar = tqdm(total=total, unit="point")
                    elif bar is not None:
                        bar.update(1)

                def close():
                    if bar is not None:
                        bar.close()
            except ImportError:
                pass
        elif callable(progress):
            user = progress
        try:
            text, failed = _gelcrawl._sweep(os.fspath(spec), csv_path, jobs, retry_failed, user)
        except KeyboardInterrupt as e:
            e.partial = _partial_csv(csv_path)
            head, sep, _ = str(e).partition(" are recorded in ")
            if output is None and sep:
                # the temporary CSV the library's message names is removed
                e.args = (f"{head} finished: they are in e.partial (with output= a rerun resumes)",)
            raise
        finally:
            close()
        table = _read_csv(csv_path)
    _warn_failed(failed)
    return (table, json.loads(text)) if summary else table


@dataclass
class Comparison:
    """What :func:`compare` gives: ``points`` (a DataFrame, or dict of arrays: one row per
    grid point, the axis values, the dynamic step, the closed form and quasi-static steps, the
    measurement) and ``optimum`` (the optimal confinement per ratchet, when asked), and the
    whole ``gelcrawl compare --json`` document as ``summary``."""

    points: Any
    optimum: Optional[List[Dict[str, Any]]]
    summary: Dict[str, Any]


def compare(
    scenario: Union[Scenario, PathLike, None] = None,
    axes: Union[Mapping[str, Any], Sequence[str], None] = None,
    overrides: Overrides = None,
    *,
    optimum: bool = False,
    dynamic: bool = True,
    jobs: Optional[int] = None,
    reading: str = "corrected",
) -> Comparison:
    """Compare the dynamic step with the paper's quasi-static theory and measurements, as
    ``gelcrawl compare``: ``axes`` as ``{"geometry.confinement": [0.25, 0.5], ...}`` (a list,
    tuple or numpy array of values, or the CLI's value text: ``"0.25,0.5"``, ``"0.1:1:10"``)
    or ``["KEY=VALUES", ...]`` (the CLI's --axis syntax), ``overrides`` at every point. The
    scenario is a file or the default (a :class:`Scenario` brings its file and overrides).

    A point whose simulation fails is a row with its error in ``dynamic_error``: the call
    returns every row and warns with :class:`PointsFailedWarning` (the CLI's message). Ctrl-C
    raises ``KeyboardInterrupt`` within a second, its ``partial`` attribute the table of the
    points that finished (the columns of ``points``, grid order).

    ``reading`` is the CLI's ``--reading``: ``"corrected"`` (the project's typo fixes) or
    ``"paper-literal"`` (the closed form and the quasi-static profile as printed where usable:
    appendix A's L0, the printed (3.5); docs/model.md §9); another value is a ``ValueError``."""
    file = None
    base: List[str] = []
    if isinstance(scenario, Scenario):
        if scenario._s.source == "<dict>":
            raise ValueError("compare takes a scenario file or the default, not a dict: write it to a TOML file")
        file, base = scenario.path, scenario.set_args()
    elif scenario is not None:
        file = os.fspath(scenario)
    try:
        text, failed = _gelcrawl._compare(
            file, base + _overrides(overrides), _axes(axes), optimum, dynamic, jobs, reading
        )
    except KeyboardInterrupt as e:
        partial = getattr(e, "partial_json", None)
        e.partial = _points_table(json.loads(partial)) if partial is not None else _table({})
        raise
    doc = json.loads(text)
    _warn_failed(failed)
    return Comparison(points=_points_table(doc), optimum=doc.get("optimum"), summary=doc)


def _points_table(doc: Mapping[str, Any]) -> Any:
    """The table of a ``gelcrawl compare --json`` document's points: the axis values, then the
    scalar fields of each row."""
    rows = []
    for p in doc["points"]:
        row = dict(p.get("axes", {}))
        row.update({k: v for k, v in p.items() if k != "axes" and not isinstance(v, (dict, list))})
        rows.append(row)
    return _table(_columns(rows))


def periodic(
    scenario: Union[Scenario, PathLike, Mapping[str, Any], None] = None,
    overrides: Overrides = None,
) -> Dict[str, Any]:
    """Solve the periodic steady state directly, as ``gelcrawl run --periodic --json``
    (Newton-Krylov shooting on the period map of the stretches, docs/periodic.md). Returns the
    CLI's JSON document as a dict: the orbit's step [m] and speed [m/s], its cycle ``period_s``
    and phase durations ``cold_s``, ``hot_s`` [s] (under ``schedule.mode = "protocol"`` set by
    the events, docs/model.md §13), the cycle residual, the dominant Floquet multipliers, the period integrations spent, whether it converged (and the
    fallback to integration with its reason when it did not). The GIL is released while it
    integrates; Ctrl-C raises KeyboardInterrupt. Raises ``ValueError`` for bad input and
    :class:`SolverError` when an integration fails.
    """
    s = scenario if isinstance(scenario, Scenario) else Scenario(scenario)
    if overrides:
        s = s.with_overrides(overrides)
    return json.loads(_gelcrawl._periodic(s._s))


def fit(
    calibration: PathLike,
    overrides: Overrides = None,
    *,
    check_gradient: bool = False,
    jobs: Optional[int] = None,
) -> Dict[str, Any]:
    """Calibrate scenario parameters against measurements, as ``gelcrawl fit CALIBRATION
    --json`` (docs/fit.md): ``calibration`` is a calibration file (``*.fit.toml``: the
    parameters with bounds and start values, a base scenario, the observations), ``overrides``
    apply to every run after the file's ``[set]`` (as ``--set``). Weighted bounded
    Levenberg-Marquardt with a finite-difference Jacobian, its runs on ``jobs`` threads (None:
    all cores). Returns the CLI's JSON document as a dict (SI units): ``parameters`` (estimate,
    standard_error, bounds, at_bound), ``correlation``, ``observations`` (observed, sigma, model,
    normalised_residual), ``chi_square``, ``condition_number``, ``warnings``, ``iterations``,
    ``simulator_calls``, ``wall_time_s``; with ``check_gradient`` also ``gradient_check``
    (forward against central differences at the estimate). The GIL is released while it runs;
    Ctrl-C raises KeyboardInterrupt. Raises ``ValueError`` for bad input (the CLI's message,
    naming the file, key or observation) and :class:`SolverError` when a simulation fails.
    """
    return json.loads(
        _gelcrawl._fit(os.fspath(calibration), _overrides(overrides), check_gradient, jobs)
    )


def _vary(vary: Union[Mapping[str, Any], Sequence[str], str]) -> List[Union[str, Tuple[str, Any]]]:
    """``{"geometry.confinement": (0.05, 1), "schedule.t_cold": ("1 min", "4 min")}`` into
    ``(key, (min, max))`` pairs of Python numbers and strings, which the extension writes as the
    CLI's ``--vary KEY=MIN:MAX`` (numbers in the library's shortest exact form); ``["KEY=MIN:MAX",
    ...]`` as given."""
    if isinstance(vary, str):
        return [vary]
    if isinstance(vary, Mapping):
        out: List[Union[str, Tuple[str, Any]]] = []
        for k, v in vary.items():
            if isinstance(v, str) or len(v) != 2:
                raise ValueError(f"vary[{k!r}] = {v!r}: expected the bounds (min, max)")
            lo, hi = (_plain(b, f"vary[{k!r}][{i}]") for i, b in enumerate(v))
            out.append((str(k), (lo, hi)))
        return out
    return [str(v) for v in vary]


def optimize(
    vary: Union[Mapping[str, Any], Sequence[str], str],
    scenario: Union[Scenario, PathLike, Mapping[str, Any], None] = None,
    overrides: Overrides = None,
    *,
    goal: str = "step",
    steady: str = "lsq",
    grid: int = 5,
    xtol: float = 0.005,
    max_local: int = 40,
    jobs: Optional[int] = None,
) -> Dict[str, Any]:
    """Maximise the steady step (``goal="step"``) or speed (``"speed"``) over design variables,
    as ``gelcrawl optimize --vary KEY=MIN:MAX ... --json`` (docs/fit.md, "Optimisation"):
    ``vary`` maps each scenario key to its bounds (numbers in SI or unit strings), e.g.
    ``{"geometry.confinement": (0.05, 1)}``, or is a list of ``"KEY=MIN:MAX"`` strings; the rest
    of ``scenario`` (default: the paper's c = 0.67, s/w = 0.5) with ``overrides`` stays fixed.
    ``steady`` names the steady state, as ``--steady``: ``"lsq"`` (the least-squares step over
    cycles 2..n), ``"settled"`` (the step once the settle criterion holds) or ``"periodic"``
    (the periodic orbit's step). A coarse grid of ``grid`` points per variable, then Brent (one variable) or Nelder-Mead
    (several) to ``xtol`` of each range in at most ``max_local`` runs, on ``jobs`` threads.
    Returns the CLI's JSON document as a dict (SI units): ``optimum``, ``value``, ``run`` (the
    run at the optimum), ``fall_off`` (each variable moved by +-5 % and +-10 % of its range),
    ``evaluations``, the run counts and ``wall_time_s``. The GIL is released while it runs;
    Ctrl-C raises KeyboardInterrupt. Raises ``ValueError`` for bad input (the CLI's message)
    and :class:`SolverError` when every run of the coarse grid fails (its first message).
    """
    s = scenario if isinstance(scenario, Scenario) else Scenario(scenario)
    if overrides:
        s = s.with_overrides(overrides)
    return json.loads(
        _gelcrawl._optimize(s._s, _vary(vary), goal, steady, grid, xtol, max_local, jobs)
    )


def validate(
    scenario: Union[Scenario, PathLike, None] = None,
    overrides: Overrides = None,
    *,
    jobs: Optional[int] = None,
) -> List[Dict[str, Any]]:
    """The paper's checkable claims run on the model, as ``gelcrawl validate --json``
    (docs/validation.md): one dict per claim with ``id``, ``claim``, ``source`` (section,
    figure or equation), ``paper`` (its value or statement), ``model`` (a list: per schedule
    mode of the dynamic model, then the quasi-static theory where it applies, each with
    ``mode``, ``value`` as printed, ``quantities`` at full precision in SI units, ``verdict``
    and ``rule``), ``verdict`` (``"agrees"``, ``"disagrees"`` or ``"not_testable"``) and
    ``note``. The scenario is a file or the default (a :class:`Scenario` brings its file and
    overrides); each claim changes only its own design variables. Runs on ``jobs`` threads
    (None: all cores) with the GIL released; Ctrl-C raises KeyboardInterrupt. Raises
    ``ValueError`` for bad input (the CLI's message) and :class:`SolverError` when a
    simulation fails."""
    file = None
    base: List[str] = []
    if isinstance(scenario, Scenario):
        if scenario._s.source == "<dict>":
            raise ValueError("validate takes a scenario file or the default, not a dict: write it to a TOML file")
        file, base = scenario.path, scenario.set_args()
    elif scenario is not None:
        file = os.fspath(scenario)
    doc = json.loads(_gelcrawl._validate(file, base + _overrides(overrides), jobs))
    return doc["claims"]
