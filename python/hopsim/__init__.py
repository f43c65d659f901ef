"""hopsim from Python: flywheel-actuated hopping rovers on low-gravity bodies.

The calls go through the Rust library (not the CLI) and give the same keys and columns as the
CLI: a run's ``summary`` is the dict of ``hopsim run --json``, its ``trajectory`` and ``events``
have the columns of ``trajectory.csv`` and ``events.csv``, a sweep's table is ``results.csv``.
Tables are pandas DataFrames when pandas is importable, else dicts of numpy arrays.

>>> import hopsim
>>> scene = hopsim.load_scene("scenes/hedgehog_phobos.ron", {"maneuver.flywheel_rpm": 3000.0})
>>> hop = hopsim.run(scene, model="reduced")
>>> hop.summary["hop_speed_mps"]  # doctest: +SKIP
"""

from __future__ import annotations

import io
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence, Union

import numpy as np

from . import _hopsim
from ._hopsim import Scene, SceneError, SimulationError

__all__ = [
    "Scene",
    "SceneError",
    "SimulationError",
    "RunResult",
    "Plan",
    "MonteCarloResult",
    "StudyFailedError",
    "load_scene",
    "run",
    "plan",
    "traverse",
    "sweep",
    "montecarlo",
    "merge",
    "MODELS",
]

MODELS = ("analytic", "reduced", "engine")
"""The model names ``run`` and ``plan`` take."""

PathLike = Union[str, "os.PathLike[str]"]
Overrides = Mapping[str, Any]


def _ron_value(path: str, value: Any) -> str:
    """A Python value as the RON text of ``--set PATH=RON``: a str is taken as RON already."""
    if isinstance(value, str):
        return value
    if value is None:
        return "None"
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        v = float(value)
        if math.isnan(v):
            return "NaN"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    raise TypeError(
        f"override {path!r}: {type(value).__name__} is not a number, bool or None; "
        "give other values as RON text, e.g. 'Constant(torque: 2.0)'"
    )


def _override_pairs(overrides: Overrides | None) -> list[tuple[str, str]]:
    if overrides is None:
        return []
    if not isinstance(overrides, Mapping):
        raise TypeError("overrides must be a dict of PATH -> value, e.g. {'environment.slope_deg': 15}")
    return [(str(k), _ron_value(str(k), v)) for k, v in overrides.items()]


def _looks_like_ron(text: str) -> bool:
    return "(" in text and "\n" in text or text.lstrip().startswith(("Scene(", "("))


def load_scene(path_or_ron: PathLike, overrides: Overrides | None = None) -> Scene:
    """Load and validate a scene, from a RON file or from RON text.

    ``path_or_ron`` is a path (``str`` or ``os.PathLike``) to a ``.ron`` scene, or the RON text
    of a scene itself (a string that starts with ``Scene(`` or ``(``, or spans several lines and
    holds a parenthesis); terrain files of a text scene are read relative to the working folder.
    ``overrides`` maps ``--set`` paths to values, e.g. ``{"maneuver.flywheel_rpm": 3000.0}``:
    numbers, bools and None are converted, a string is taken as RON text
    (``{"maneuver.brake": "Impulsive"}``).

    Raises ``SceneError`` (a ``ValueError``) with the CLI's message: the file, line and column
    of a parse error, or the field, its value and the allowed range.
    """
    pairs = _override_pairs(overrides)
    if isinstance(path_or_ron, str) and _looks_like_ron(path_or_ron):
        return _hopsim.scene_from_ron(path_or_ron, "<text>", pairs)
    return _hopsim.load_scene_file(os.fspath(path_or_ron), pairs)


def _with_overrides(scene: Scene, overrides: Overrides) -> Scene:
    """A copy of ``scene`` with ``overrides`` applied and validated again."""
    return scene._with_overrides(_override_pairs(overrides))


def _scene_to_dict(scene: Scene) -> dict:
    """The scene's fields as a dict (enums as ``{"Variant": {...}}``, as ``--set`` paths see them)."""
    return json.loads(scene._to_json())


Scene.with_overrides = _with_overrides  # type: ignore[attr-defined]
Scene.to_dict = _scene_to_dict  # type: ignore[attr-defined]


def _pandas():
    try:
        import pandas
    except ImportError:
        return None
    return pandas


def _table_from_csv(data: bytes | str) -> Any:
    """A CSV of the library as a DataFrame (numbers parsed round-trip exact) or, without
    pandas, a dict of column -> numpy array (float where every cell is a number or empty)."""
    if isinstance(data, str):
        data = data.encode()
    pd = _pandas()
    if pd is not None:
        # pandas 3 parses floats round-trip exact by default and deprecates the option.
        exact = {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}
        return pd.read_csv(io.BytesIO(data), keep_default_na=False, na_values=[""], **exact)
    import csv

    rows = list(csv.reader(io.StringIO(data.decode())))
    header, body = rows[0], rows[1:]
    table = {}
    for j, name in enumerate(header):
        cells = [r[j] for r in body]
        try:
            table[name] = np.array([float(c) if c != "" else np.nan for c in cells])
        except ValueError:
            table[name] = np.array(cells, dtype=object)
    return table


@dataclass(frozen=True)
class RunResult:
    """One run of one model on a scene.

    ``summary``: the dict of ``hopsim run --json`` (the contract's keys; non-finite numbers
    are None). ``trajectory``: the samples with ``trajectory_columns`` (``t_s``, ``x_m``, …, as
    ``trajectory.csv``), a DataFrame with pandas, else a 2-D float array; empty for the analytic
    model. ``events``: ``time_s``, ``kind``, ``detail`` as ``events.csv``, a DataFrame with
    pandas, else a numpy structured array.
    """

    model: str
    summary: dict
    trajectory_columns: list[str]
    trajectory_array: np.ndarray = field(repr=False)
    events_list: list[tuple[float, str, str]] = field(repr=False)

    @property
    def trajectory(self) -> Any:
        """The trajectory: a DataFrame with ``trajectory_columns`` when pandas is importable,
        else the 2-D float array ``trajectory_array`` (one row per sample)."""
        pd = _pandas()
        if pd is None:
            return self.trajectory_array
        return pd.DataFrame(self.trajectory_array, columns=self.trajectory_columns)

    @property
    def events(self) -> Any:
        """The events (``time_s``, ``kind``, ``detail``, as ``events.csv``): a DataFrame when
        pandas is importable, else a numpy structured array."""
        pd = _pandas()
        if pd is None:
            width = max([len(k) for _, k, _ in self.events_list] + [1])
            dtype = [("time_s", "f8"), ("kind", f"U{width}"), ("detail", object)]
            return np.array(self.events_list, dtype=dtype)
        return pd.DataFrame(self.events_list, columns=["time_s", "kind", "detail"])


def run(scene: Scene, model: str = "reduced") -> RunResult:
    """Run one model (``"analytic"``, ``"reduced"`` or ``"engine"``) on a scene.

    Releases the GIL while the model runs. Raises ``SimulationError`` if the simulation cannot
    go on or the model does not apply, ``ValueError`` for an unknown model.
    """
    summary_json, columns, data, events = _hopsim.run(scene, model)
    array = np.frombuffer(data, dtype="<f8").reshape(-1, len(columns)) if columns else np.empty((0, 0))
    return RunResult(
        model=model,
        summary=json.loads(summary_json),
        trajectory_columns=list(columns),
        trajectory_array=array,
        events_list=list(events),
    )


@dataclass(frozen=True)
class Plan:
    """The flywheel speed for a hop: ``flywheel_rpm``, and ``summary``, the dict of
    ``hopsim plan --json`` (``flywheel_rpm`` and the summary keys of the hop at that speed,
    with the plan's notes first)."""

    flywheel_rpm: float
    summary: dict

    @property
    def notes(self) -> list[str]:
        """The plan's notes: where an assumption of the plan (Eq 30's hop angle, say) fails."""
        return list(self.summary.get("notes", []))


def plan(scene: Scene, distance: float, model: str = "analytic") -> Plan:
    """The flywheel speed (rpm) for which ``model`` hops ``distance`` m back to launch height.

    ``"analytic"``: Eq 30; ``"reduced"`` and ``"engine"``: root finding on the model. Raises
    ``SceneError`` for a distance that is not finite and positive, ``SimulationError`` where
    Eq 30 does not apply or no speed brackets the distance.
    """
    summary = json.loads(_hopsim.plan(scene, float(distance), model))
    return Plan(flywheel_rpm=summary["flywheel_rpm"], summary=summary)


def traverse(
    scene: Scene,
    goal: float,
    tolerance: float | None = None,
    max_hops: int = 10,
    aim: str = "predicted",
    travel_ratio: float | None = None,
    out: PathLike | None = None,
) -> dict:
    """Hop, self-right and tumble in the engine from the scene's start towards ``goal`` (m, the
    centre of mass's x), as ``hopsim traverse --json``: the dict with ``reached``, ``hops``,
    ``tumbles``, ``self_rights``, ``time_s``, ``motor_energy_J``, ``final_x_m``,
    ``final_distance_m`` and ``primitives``. ``aim``: ``"predicted"``, ``"ballistic"`` or
    ``"dispersion"`` (with ``travel_ratio``). With ``out``, also writes the CLI's files there.
    Raises ``SceneError`` for bad options, ``SimulationError`` for a numerical failure.
    """
    return json.loads(
        _hopsim.traverse(
            scene, float(goal), tolerance, int(max_hops), aim, travel_ratio,
            None if out is None else os.fspath(out),
        )
    )


def sweep(path: PathLike, jobs: int | None = None, out: PathLike | None = None) -> Any:
    """Run a sweep file and return its ``results.csv`` as a table (DataFrame with pandas).

    Columns: the varied paths, ``model``, ``flywheel_rpm`` for a plan sweep, the summary keys,
    ``error``. ``jobs``: worker threads (None: every core); the results do not depend on it.
    ``out``: also write ``results.csv`` and the sweep's SVG plots there, as ``hopsim sweep``.
    Releases the GIL; Ctrl-C raises ``KeyboardInterrupt`` once the running sweep returns.
    """
    csv_bytes = _hopsim.sweep(os.fspath(path), jobs, None if out is None else os.fspath(out))
    return _table_from_csv(csv_bytes)


@dataclass(frozen=True)
class MonteCarloResult:
    """A Monte Carlo study: ``samples_csv``, ``statistics_json`` and ``convergence_csv`` as
    the CLI writes them; ``samples`` (a table of ``samples.csv``), ``statistics`` (the dict of
    ``statistics.json``) and ``convergence`` (a table of ``convergence.csv``)."""

    samples_csv: str = field(repr=False)
    statistics_json: str = field(repr=False)
    convergence_csv: str = field(repr=False, default="")

    @property
    def samples(self) -> Any:
        """``samples.csv`` as a table: a DataFrame with pandas, else a dict of column -> array."""
        return _table_from_csv(self.samples_csv)

    @property
    def statistics(self) -> dict:
        """``statistics.json`` as a dict: ``samples``, ``failed``, ``keys``, ``targets``, …"""
        return json.loads(self.statistics_json)

    @property
    def convergence(self) -> Any:
        """``convergence.csv`` as a table (columns ``output``, ``statistic``, ``n``,
        ``estimate``, ``low``, ``high``): each statistic with an interval over the first n
        samples; its rows at the largest n are ``statistics``' values."""
        return _table_from_csv(self.convergence_csv)


class StudyFailedError(Exception):
    """More of a study's samples failed than its ``max_failed_share`` (the CLI exits 1 then).
    Every file was written; ``result`` is the study's :class:`MonteCarloResult`."""

    def __init__(self, message: str, result: "MonteCarloResult"):
        super().__init__(message)
        self.result = result


def _checked(result: "MonteCarloResult", check: bool) -> "MonteCarloResult":
    failures = result.statistics.get("failures", {})
    if check and failures.get("exceeded"):
        raise StudyFailedError(
            f"{failures['failed']} of {result.statistics['samples']} samples failed (share "
            f"{failures['share']:.3g}), more than max_failed_share = "
            f"{failures['max_failed_share']:.3g}; every file was written",
            result,
        )
    return result


def _shard(shard: Any) -> tuple[int, int] | None:
    if shard is None:
        return None
    if isinstance(shard, str):
        k, sep, n = shard.partition("/")
        if not sep:
            raise ValueError(f"shard {shard!r}: expected K/N, e.g. '2/4'")
        shard = (k, n)
    k, n = (int(x) for x in shard)
    return (k, n)


def montecarlo(
    path: PathLike,
    samples: int | None = None,
    seed: int | None = None,
    jobs: int | None = None,
    shard: tuple[int, int] | str | None = None,
    out: PathLike | None = None,
    resume: bool = False,
    overrides: Overrides | None = None,
    fail_fast: bool = False,
    check: bool = True,
) -> MonteCarloResult:
    """Run a Monte Carlo study file (``hopsim montecarlo``).

    ``samples`` and ``seed`` override the study's; sample i's draws depend on (seed, i) only, so
    ``jobs`` (worker threads, None: every core) does not change a byte. ``shard=(k, n)`` (or
    ``"k/n"``, k from 1) runs the k-th of n contiguous blocks of samples; ``out`` writes
    ``samples.csv``, ``statistics.json``, ``manifest.json`` and the plots there, journalling each
    sample as it finishes (in a journal beside ``out`` until the run is whole: ``out`` holds
    one whole run, or the earlier one); ``resume`` keeps the samples an interrupted run
    journalled.
    ``overrides`` apply to the base scene as ``--set``. Releases the GIL; Ctrl-C stops starting
    samples, lets the running ones finish (journalled with ``out``: call again with
    ``resume=True``) and raises ``KeyboardInterrupt``. Raises ``SceneError`` for an invalid
    study, scene or option, ``OSError`` for the journal and the outputs.

    ``fail_fast`` stops at the first failed sample and raises ``SimulationError`` (the finished
    samples stay journalled with ``out``). With ``check`` (the default), a study where more
    samples failed than its ``max_failed_share`` raises :class:`StudyFailedError` after
    writing everything (a shard is judged by its merge); its ``result`` holds the outputs.
    ``statistics["failures"]`` counts the failures by kind and tests each input.

    The study file's ``stop`` rule and ``keep`` rules apply as on the command line: the study
    stops at the first batch whose interval is narrow enough (``statistics["stop"]`` says why
    it stopped), and with ``out`` the kept samples are run again into ``out/kept/``. The
    result's ``convergence`` is ``convergence.csv``.
    """
    samples_csv, statistics_json, convergence_csv = _hopsim.montecarlo(
        os.fspath(path),
        _override_pairs(overrides),
        samples,
        seed,
        jobs,
        _shard(shard),
        None if out is None else os.fspath(out),
        bool(resume),
        bool(fail_fast),
    )
    result = MonteCarloResult(samples_csv, statistics_json, convergence_csv)
    return result if shard is not None else _checked(result, check)


def merge(out: PathLike, shard_dirs: Sequence[PathLike], check: bool = True) -> MonteCarloResult:
    """Merge the output folders of a study's shards into ``out`` (``hopsim merge``): the same
    bytes as the study run in one process. ``check`` as for :func:`montecarlo`."""
    samples_csv, statistics_json, convergence_csv = _hopsim.merge(
        os.fspath(out), [os.fspath(d) for d in shard_dirs]
    )
    return _checked(MonteCarloResult(samples_csv, statistics_json, convergence_csv), check)
