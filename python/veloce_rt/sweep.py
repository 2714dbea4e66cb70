"""Sweeps: a reference controller (the standard PD) against a candidate (Ex-Fast NMPC-PD) over a
grid or a Monte Carlo sample of plant mismatch, sensors and controller settings.

A parameter is ``NAMESPACE.NAME``:

==================  =====================================================================
``plant.X``         a ``PlantOptions`` field of the simulated robot: ``payload_mass``,
                    ``coulomb_friction``, ``viscous_friction``, ``encoder_counts_per_rev``,
                    ``velocity_filter_hz``, ``one_period_delay``, ...
``robot.X``         a ``VeloceParams`` field of the *true* robot (the controllers keep the
                    nominal model): a mismatch in absolute terms
``error.X``         the relative error of a ``VeloceParams`` field of the true robot against
                    the nominal one (0.1: 10 % more than the model assumes)
``controller.X``    a setting of the candidate, and of the reference too when it has that
                    setting (the PD gains ``kp``, ``kd``, ``torque_limit``)
``candidate.X``     (or ``exfast.X``) the candidate only: ``lambda_``, ``settling_time``,
                    ``delta_max``, ``horizon``, ...
``reference.X``     (or ``pd.X``) the reference only
``scenario.X``      ``move_time`` or ``dwell`` of the point-to-point motions
==================  =====================================================================

Values: a grid (``a,b,c`` or ``start:stop:count``) or, with ``samples > 0`` (Monte Carlo), a
distribution: ``uniform(lo,hi)``, ``loguniform(lo,hi)``, ``normal(mean,sd)``, ``choice(a,b,...)``
(a grid list is sampled as a choice). Samples are drawn in this process from
``numpy.random.default_rng(seed)`` before anything runs, and each run is deterministic, so
identical seeds give identical results on any executor.

Runs go to any ``concurrent.futures.Executor``: ``executor_for()`` makes a local process
pool, or a Dask cluster's executor (``dask.distributed.Client(address).get_executor()``).
Identical runs (e.g. the PD baseline when only the candidate's settings change) run once.
"""

from __future__ import annotations

import csv
import itertools
import json
import math
import multiprocessing
import os
import re
import tempfile
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from . import plots
from ._core import PlantOptions, VeloceParams
from .atomic import atomic_path
from .config import ControllerSpec, PlantSpec, ScenarioSpec, controller_from_table, parse_value, setting_names, split_top_level
from .jsonable import finite_or_none, plain
from .resultdir import prepare_out_dir, write_manifest, write_or_mark
from .runs import METRICS, SHORT, build_all, improvement_pct, run

NAMESPACES = ("plant", "robot", "error", "controller", "candidate", "reference", "scenario")
NAMESPACE_ALIASES = {"exfast": "candidate", "pd": "reference", "options": "plant"}
SCENARIO_FIELDS = ("move_time", "dwell")
DISTRIBUTIONS = ("uniform", "loguniform", "normal", "choice")


# --- parameters -------------------------------------------------------------------------


def _split_name(name: str) -> tuple[str, str]:
    ns, dot, field_name = name.partition(".")
    ns = NAMESPACE_ALIASES.get(ns, ns)
    if not dot or not field_name or ns not in NAMESPACES:
        raise ValueError(
            f"sweep parameter {name!r}: expected NAMESPACE.NAME with NAMESPACE one of {', '.join(NAMESPACES)} "
            "(e.g. plant.payload_mass, error.actuator_inertia, candidate.lambda_)"
        )
    return ns, field_name


def _number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _checked_distribution(kind: Any, args: Sequence[Any]) -> tuple[str, list[Any]]:
    """(kind, args) of a Monte Carlo axis, or ValueError saying what is wrong with them."""
    if kind not in DISTRIBUTIONS:
        raise ValueError(f"unknown distribution {kind!r}; expected one of {', '.join(DISTRIBUTIONS)}")
    if kind == "choice":
        if not args:
            raise ValueError("choice() needs values")
        return kind, list(args)
    if len(args) != 2 or not all(_number(a) for a in args):
        raise ValueError(f"{kind}() needs two numbers")
    lo, hi = float(args[0]), float(args[1])
    if kind in ("uniform", "loguniform") and not lo < hi:
        raise ValueError(f"{kind}(lo, hi) needs lo < hi")
    if kind == "loguniform" and lo <= 0.0:
        raise ValueError("loguniform() needs positive bounds")
    if kind == "normal" and hi < 0.0:
        raise ValueError("normal(mean, sd) needs sd >= 0")
    return kind, [lo, hi]


@dataclass
class Axis:
    """One swept parameter: grid values, or a distribution for Monte Carlo (checked by the
    axis model: the name's namespace, one of the two, the distribution's arguments)."""

    name: str
    values: list[Any] | None = None
    distribution: tuple[str, list[Any]] | None = None

    def __post_init__(self) -> None:
        _split_name(self.name)
        if (self.values is None) == (self.distribution is None):
            raise ValueError(f"sweep parameter {self.name}: give either grid values or a distribution")
        try:
            if self.values is not None:
                if not isinstance(self.values, (list, tuple)) or not self.values:
                    raise ValueError(f"values: expected a non-empty list, got {self.values!r}")
                self.values = [plain(v) for v in self.values]
            else:
                kind, args = self.distribution
                self.distribution = _checked_distribution(kind, [plain(a) for a in args])
        except ValueError as e:
            raise ValueError(f"sweep parameter {self.name}: {e}") from None

    def sample(self, rng: np.random.Generator) -> Any:
        kind, args = self.distribution if self.distribution else ("choice", self.values)
        if kind == "uniform":
            return float(rng.uniform(args[0], args[1]))
        if kind == "loguniform":
            return float(math.exp(rng.uniform(math.log(args[0]), math.log(args[1]))))
        if kind == "normal":
            return float(rng.normal(args[0], args[1]))
        return plain(args[int(rng.integers(len(args)))])

    def to_dict(self) -> dict[str, Any]:
        if self.values is not None:
            return {"name": self.name, "values": self.values}
        return {"name": self.name, "distribution": self.distribution[0], "args": self.distribution[1]}


def _linspace(name: str, text: str) -> list[Any]:
    parts = text.split(":")
    try:
        start, stop = parse_value(parts[0]), parse_value(parts[1])
        count = int(parts[2])
    except (ValueError, IndexError):
        raise ValueError(f"sweep parameter {name}: expected START:STOP:COUNT, got {text!r}") from None
    if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in (start, stop)) or count < 1:
        raise ValueError(f"sweep parameter {name}: expected START:STOP:COUNT with numbers and COUNT >= 1, got {text!r}")
    values = np.linspace(float(start), float(stop), count)
    if isinstance(start, int) and isinstance(stop, int) and np.allclose(values, np.round(values)):
        return [int(round(v)) for v in values]
    return [float(v) for v in values]


def parse_axis(text: str) -> Axis:
    """'NAME=a,b,c', 'NAME=start:stop:count' or 'NAME=uniform(lo,hi)' (normal, loguniform, choice)."""
    if "=" not in text:
        raise ValueError(f"sweep parameter {text!r}: expected NAME=VALUES (e.g. plant.payload_mass=0,0.05,0.1)")
    name, spec = (s.strip() for s in text.split("=", 1))
    _split_name(name)
    m = re.fullmatch(r"(\w+)\((.*)\)", spec)
    if m and m.group(1) in DISTRIBUTIONS:
        args = [parse_value(a) for a in split_top_level(m.group(2))]
        return Axis(name, distribution=(m.group(1), args))
    if m:
        raise ValueError(f"sweep parameter {name}: unknown distribution {m.group(1)!r}; expected one of {', '.join(DISTRIBUTIONS)}")
    if re.fullmatch(r"[^,\[\]]+:[^,\[\]]+:\s*\d+", spec):
        return Axis(name, values=_linspace(name, spec))
    try:
        values = [parse_value(v) for v in split_top_level(spec)]
    except ValueError as e:
        raise ValueError(f"sweep parameter {name}: {e}") from None
    return Axis(name, values=values)


def axis_from_toml(name: str, value: Any) -> Axis:
    """[sweep.params] entries: a list (grid), {linspace = [a, b, n]}, {uniform = [lo, hi]}, ..."""
    if isinstance(value, list):
        return Axis(name, values=value)
    if isinstance(value, dict) and len(value) == 1:
        (kind, args), = value.items()
        if kind == "linspace":
            if not isinstance(args, list) or len(args) != 3:
                raise ValueError(f"sweep parameter {name}: linspace = [start, stop, count]")
            return Axis(name, values=_linspace(name, ":".join(str(a) for a in args)))
        return Axis(name, distribution=(kind, args if isinstance(args, list) else [args]))
    raise ValueError(
        f"sweep parameter {name}: expected a list of values or a table like {{uniform = [lo, hi]}}, got {value!r}"
    )


# --- the sweep --------------------------------------------------------------------------


@dataclass
class SweepSpec:
    """What to sweep and what to compare (see the module's doc)."""

    axes: list[Axis]
    samples: int = 0
    seed: int = 0
    reference: ControllerSpec = field(default_factory=lambda: ControllerSpec("pd"))
    candidate: ControllerSpec = field(default_factory=lambda: ControllerSpec("exfast"))
    plant: PlantSpec = field(default_factory=PlantSpec)
    scenario: ScenarioSpec = field(default_factory=lambda: ScenarioSpec("short"))

    def __post_init__(self) -> None:
        if not self.axes:
            raise ValueError("sweep: no parameters (give at least one --param NAME=VALUES)")
        names = [a.name for a in self.axes]
        if len(set(names)) != len(names):
            raise ValueError(f"sweep: a parameter is given twice: {names}")
        if isinstance(self.samples, bool) or not isinstance(self.samples, (int, np.integer)) or self.samples < 0:
            raise ValueError(f"sweep: samples: expected an integer >= 0, got {self.samples!r}")
        if self.samples == 0 and (mc := [a.name for a in self.axes if a.distribution is not None]):
            raise ValueError(f"sweep: parameter {mc[0]}: a distribution needs Monte Carlo samples (--samples N)")
        # The one check of the swept names, before any point is made (the values are the C++
        # constructors' to check, when the points are built before anything runs).
        valid = {
            "plant": PlantOptions.field_names, "robot": VeloceParams.field_names, "error": VeloceParams.field_names,
            "candidate": setting_names(self.candidate.kind), "reference": setting_names(self.reference.kind),
            "controller": setting_names(self.candidate.kind), "scenario": SCENARIO_FIELDS,
        }  # fmt: skip
        for a in self.axes:
            ns, f = _split_name(a.name)
            if f not in valid[ns]:
                raise ValueError(f"sweep parameter {a.name}: unknown name {f!r}; valid names: {' '.join(valid[ns])}")

    def size(self) -> int:
        """The number of points: the grid's product, or the Monte Carlo samples (no point made)."""
        return math.prod(len(a.values) for a in self.axes) if self.samples == 0 else self.samples

    def iter_points(self) -> Iterator[dict[str, Any]]:
        """The parameter values of each point in turn (the same as ``points()``, one at a time):
        the grid's product, or Monte Carlo samples drawn in order from one generator."""
        names = [a.name for a in self.axes]
        if self.samples == 0:
            for combo in itertools.product(*(a.values for a in self.axes)):
                yield dict(zip(names, combo))
            return
        rng = np.random.default_rng(self.seed)
        for _ in range(self.samples):
            yield {a.name: a.sample(rng) for a in self.axes}

    def points(self) -> list[dict[str, Any]]:
        """The parameter values of every point: the grid's product, or Monte Carlo samples."""
        return list(self.iter_points())

    def to_dict(self) -> dict[str, Any]:
        return {
            "axes": [a.to_dict() for a in self.axes],
            "samples": self.samples,
            "seed": self.seed,
            "reference": self.reference.to_dict(),
            "candidate": self.candidate.to_dict(),
            "plant": self.plant.to_dict(),
            "scenario": self.scenario.to_dict(),
        }


#: Where a swept value goes, by namespace: the (spec, table) entries of apply_point's plain
#: dicts (table None: the spec itself). ``controller.X`` goes to the reference only when the
#: reference has that setting.
TARGETS = {
    "plant": (("plant", "options"),),
    "robot": (("plant", "robot"),),
    "error": (("plant", "robot_error"),),
    "candidate": (("candidate", "settings"),),
    "reference": (("reference", "settings"),),
    "controller": (("candidate", "settings"), ("reference", "settings")),
    "scenario": (("scenario", None),),
}


def apply_point(spec: SweepSpec, point: Mapping[str, Any]) -> tuple[ControllerSpec, ControllerSpec, PlantSpec, ScenarioSpec]:
    """The reference, candidate, plant and scenario of one point."""
    d = {"reference": spec.reference.to_dict(), "candidate": spec.candidate.to_dict(), "plant": spec.plant.to_dict(),
         "scenario": spec.scenario.to_dict()}  # fmt: skip
    reference_names = setting_names(spec.reference.kind)
    for name, value in point.items():
        ns, f = _split_name(name)
        for part, table in TARGETS[ns]:
            if ns == "controller" and part == "reference" and f not in reference_names:
                continue
            (d[part] if table is None else d[part][table])[f] = value
    return (ControllerSpec.from_dict(d["reference"]), ControllerSpec.from_dict(d["candidate"]), PlantSpec.from_dict(d["plant"]),
            ScenarioSpec.from_dict(d["scenario"]))  # fmt: skip


def _task(controller: ControllerSpec, plant: PlantSpec, scenario: ScenarioSpec) -> dict[str, Any]:
    return {"controller": controller.to_dict(), "plant": plant.to_dict(), "scenario": scenario.to_dict()}


def run_task(task: Mapping[str, Any]) -> dict[str, Any]:
    """One closed-loop run from plain dicts (what a worker process or a Dask worker executes)."""
    log = run(
        ControllerSpec.from_dict(task["controller"]),
        PlantSpec.from_dict(task["plant"]),
        ScenarioSpec.from_dict(task["scenario"]),
    )
    return {
        "metrics": log.metrics,
        "metrics_true": log.meta["metrics_true"],
        "error": log.meta["error"],
        "compute": log.meta["compute"],
        "mean_iterations": log.meta["mean_iterations"],
        "fault_steps": log.meta["fault_steps"],
    }


#: The most points a sweep runs unless forced (``--force``, ``force=True``): 10 000 points are
#: 20 000 closed-loop runs, hours on a few cores. Past it a sweep still runs, in chunks of this
#: many points, each checked before it is dispatched and its rows written out as they come
#: (``write_streamed``), so that memory stays flat whatever the grid's size (docs/experiments.md,
#: "Sweeps").
MAX_POINTS = 10_000


def check_size(spec: SweepSpec, force: bool = False) -> int:
    """The number of points of ``spec``; ValueError past MAX_POINTS unless ``force``."""
    n = spec.size()
    if n > MAX_POINTS and not force:
        what = " x ".join(str(len(a.values)) for a in spec.axes) + " grid" if spec.samples == 0 else "Monte Carlo samples"
        raise ValueError(f"sweep: {n} points ({what}) exceed the limit of {MAX_POINTS}; sweep fewer, or give --force "
                         "(force=True) to run them all (rows are written as they come, memory stays flat)")  # fmt: skip
    return n


@dataclass
class _Chunk:
    """Points first .. first + len(points) - 1 of a sweep, as distinct runs (``tasks``) and, per
    point, the (reference, candidate) indices into them."""

    first: int
    points: list[dict[str, Any]]
    tasks: list[dict[str, Any]]
    pairs: list[tuple[int, int]]


def _prepare(spec: SweepSpec, first: int, points: list[dict[str, Any]]) -> _Chunk:
    """The distinct runs of some points (identical runs, e.g. the PD baseline when only the
    candidate changes, run once), every spec built once: a bad name or value fails here,
    before anything is dispatched."""
    keys: dict[str, int] = {}
    tasks: list[dict[str, Any]] = []
    pairs: list[tuple[int, int]] = []
    for point in points:
        ref, cand, plant, sc = apply_point(spec, point)
        idx = []
        for c in (ref, cand):
            t = _task(c, plant, sc)
            k = json.dumps(t, sort_keys=True)
            if k not in keys:
                keys[k] = len(tasks)
                tasks.append(t)
            idx.append(keys[k])
        pairs.append((idx[0], idx[1]))
    build_all(spec for t in tasks for spec in (ControllerSpec.from_dict(t["controller"]), PlantSpec.from_dict(t["plant"]),
                                               ScenarioSpec.from_dict(t["scenario"])))  # fmt: skip
    return _Chunk(first, points, tasks, pairs)


def _rows(chunk: _Chunk, results: Sequence[Mapping[str, Any]]) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """The rows and timing rows of a chunk's points from its runs' results."""
    rows, timing = [], []
    for i, (point, (ri, ci)) in enumerate(zip(chunk.points, chunk.pairs), start=chunk.first):
        r, c = results[ri], results[ci]
        row: dict[str, Any] = {"point": i, **point}
        for k in METRICS:
            row[f"ref_{k}"] = r["metrics"][k]
        for k in METRICS:
            row[f"cand_{k}"] = c["metrics"][k]
        for k in METRICS:
            row[f"improvement_{SHORT[k]}_pct"] = finite_or_none(improvement_pct(r["metrics"][k], c["metrics"][k]))
        row["ref_max_abs_torque"] = r["metrics"].get("max_abs_torque")
        row["cand_max_abs_torque"] = c["metrics"].get("max_abs_torque")
        row["ref_error"] = r["error"]
        row["cand_error"] = c["error"]
        # Steps each controller spent in ControllerStatus.FAULT (zero torque): a point where one
        # faulted compares an uncontrolled robot.
        row["ref_faults"] = r["fault_steps"]
        row["cand_faults"] = c["fault_steps"]
        rows.append(row)
        timing.append(
            {
                "point": i,
                "ref_median_us": r["compute"]["median_us"],
                "cand_median_us": c["compute"]["median_us"],
                "cand_p99_us": c["compute"]["p99_us"],
                "cand_mean_iterations": c["mean_iterations"],
            }
        )
    return rows, timing


#: What a chunk of a sweep gives: its rows, its timing rows and how many runs it took.
Chunk = tuple[list[dict[str, Any]], list[dict[str, Any]], int]


def iter_sweep(
    spec: SweepSpec, executor: Executor | None = None, progress: bool = True, force: bool = False, chunk_points: int = MAX_POINTS
) -> Iterator[Chunk]:
    """The sweep chunk by chunk, in point order: (rows, timing rows, runs) of ``chunk_points``
    points at a time, run on the executor (in this process when None). Its size is checked
    (``check_size``) and its first chunk (the whole sweep up to MAX_POINTS points) built and
    checked when this is called, before anything runs; each later chunk before it is
    dispatched. Memory holds one chunk, whatever the number of points."""
    check_size(spec, force)
    points = spec.iter_points()
    first = _prepare(spec, 0, list(itertools.islice(points, chunk_points)))
    return _run_chunks(spec, first, points, executor, progress, chunk_points)


def _run_chunks(spec: SweepSpec, chunk: _Chunk, points: Iterator[dict[str, Any]], executor: Executor | None, progress: bool,
                chunk_points: int) -> Iterator[Chunk]:  # fmt: skip
    from tqdm.auto import tqdm  # lazily: tqdm.auto pulls in asyncio and ssl (6 MB) at import

    bar = tqdm(total=len(chunk.tasks), desc="sweep runs", unit="run", disable=not progress or None)
    try:
        while chunk.points:
            results: list[dict[str, Any] | None] = [None] * len(chunk.tasks)
            if executor is None:
                for i, t in enumerate(chunk.tasks):
                    results[i] = run_task(t)
                    bar.update(1)
            else:
                futures = {executor.submit(run_task, t): i for i, t in enumerate(chunk.tasks)}
                for f in as_completed(futures):
                    results[futures[f]] = f.result()
                    bar.update(1)
                del futures
            yield (*_rows(chunk, results), len(chunk.tasks))  # type: ignore[arg-type]
            first = chunk.first + len(chunk.points)
            chunk = _prepare(spec, first, list(itertools.islice(points, chunk_points)))
            if chunk.tasks:
                bar.total += len(chunk.tasks)
                bar.refresh()
    finally:
        bar.close()


def run_sweep(spec: SweepSpec, executor: Executor | None = None, progress: bool = True, force: bool = False) -> dict[str, Any]:
    """Runs every point (reference and candidate) on the executor (in this process when None).

    Returns {'spec', 'rows', 'timing', 'runs'}: one row per point, in point order, with the
    swept values, both controllers' RMSE figures, the improvements in % and any run error;
    'timing' holds the per-step computation times, which (unlike the rows) depend on the
    machine. Past MAX_POINTS points, ValueError unless ``force`` (the rows are all kept here;
    ``iter_sweep`` and ``write_streamed`` keep one chunk)."""
    rows: list[dict[str, Any]] = []
    timing: list[dict[str, Any]] = []
    runs = 0
    for r, t, n in iter_sweep(spec, executor, progress, force):
        rows += r
        timing += t
        runs += n
    return {"spec": spec.to_dict(), "rows": rows, "timing": timing, "runs": runs}


@contextmanager
def executor_for(scheduler: str | None = None, workers: int | None = None) -> Iterator[Executor | None]:
    """An executor: a Dask cluster's when ``scheduler`` is an address (tcp://host:8786), else a
    local process pool of ``workers`` processes (all cores by default); None for workers == 1
    (everything in this process)."""
    if scheduler:
        try:
            from dask.distributed import Client
        except ImportError:
            raise ValueError("--scheduler needs dask.distributed: pip install 'veloce-rt[cluster]'") from None
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError) as e:
            raise ValueError(f"cannot connect to the Dask scheduler at {scheduler}: {e}") from None
        try:
            yield client.get_executor()
        finally:
            client.close()
        return
    n = workers or os.cpu_count() or 1
    if n == 1:
        yield None
        return
    with ProcessPoolExecutor(max_workers=n, mp_context=multiprocessing.get_context("spawn")) as pool:
        yield pool


# --- output -----------------------------------------------------------------------------


def write_results(result: Mapping[str, Any], out_dir: Any) -> list[Path]:
    """sweep.json (everything), sweep.csv (the rows) and the plots, each written atomically,
    then manifest.json last (the directory is complete); returns the paths."""
    rows = result["rows"]
    chunks = [(list(rows), list(result.get("timing", [])), int(result.get("runs", 0)))]
    return write_streamed(chunks, result["spec"], len(rows), prepare_out_dir(out_dir))


def plot_stride(points: int) -> int:
    """Every how many points a sweep's figures draw: 1 up to MAX_POINTS, then enough to draw at
    most MAX_POINTS (a forced sweep of a million points is drawn from 10 000 of them)."""
    return max(1, math.ceil(points / MAX_POINTS))


def _json_lines(f: Any, items: Iterator[str]) -> None:
    for i, item in enumerate(items):
        f.write(("," if i else "") + "\n    " + item)


def write_streamed(chunks: Iterable[Chunk], spec: Mapping[str, Any], points: int, out: Path,
                   on_rows: Callable[[list[dict[str, Any]]], None] | None = None) -> list[Path]:  # fmt: skip
    """The files of ``write_results`` from a sweep's chunks (``iter_sweep``), written as they
    come into the prepared directory ``out``: the rows go to sweep.json and sweep.csv (through
    ``atomic_path``, renamed once complete), the timing rows to a temporary file, and only the
    rows the figures draw (every ``plot_stride(points)``-th) stay in memory; then the figures and
    manifest.json. ``on_rows`` sees each chunk's rows. A failure or Ctrl-C leaves no sweep.json
    or sweep.csv and marks the directory INCOMPLETE. Returns the paths."""
    stride = plot_stride(points)
    names = [a["name"] for a in spec["axes"]]
    drawn_keys = (*names, "ref_rmse_tra_mm", "cand_rmse_tra_mm", *(f"improvement_{SHORT[k]}_pct" for k in METRICS))

    def write() -> list[Path]:
        drawn: list[dict[str, Any]] = []
        runs = 0
        with atomic_path(out / "sweep.json") as json_tmp, atomic_path(out / "sweep.csv") as csv_tmp, \
                open(json_tmp, "w", encoding="utf-8") as jf, open(csv_tmp, "w", encoding="utf-8", newline="") as cf, \
                tempfile.TemporaryFile("w+", encoding="utf-8") as timing_f:  # fmt: skip
            jf.write('{\n  "spec": ' + json.dumps(plain(spec), indent=2).replace("\n", "\n  ") + ',\n  "rows": [')
            writer = None
            n_rows = 0
            for rows, timing, n in chunks:
                runs += n
                for r in rows:
                    if writer is None:
                        writer = csv.DictWriter(cf, fieldnames=list(r.keys()))
                        writer.writeheader()
                    writer.writerow({k: json.dumps(v) if isinstance(v, (list, dict)) else v for k, v in r.items()})
                    jf.write(("," if n_rows else "") + "\n    " + json.dumps(plain(r)))
                    if n_rows % stride == 0:  # the rows are in point order
                        drawn.append(r if stride == 1 else {k: r[k] for k in drawn_keys})
                    n_rows += 1
                timing_f.writelines(json.dumps(plain(t)) + "\n" for t in timing)
                if on_rows is not None:
                    on_rows(rows)
            jf.write('\n  ],\n  "timing": [')
            timing_f.seek(0)
            _json_lines(jf, (line.rstrip("\n") for line in timing_f))
            jf.write(f'\n  ],\n  "runs": {runs}\n}}\n')
        paths = [out / "sweep.json", out / "sweep.csv"] + plot_results({"spec": spec, "rows": drawn, "points": points}, out)
        write_manifest(out, {"command": "sweep", "points": points, "sweep_runs": runs, "files": [p.name for p in paths]})
        return paths

    return write_or_mark(out, write)


#: Units of the usual swept fields, for axis labels.
UNITS = {
    "payload_mass": "kg", "coulomb_friction": "N m", "viscous_friction": "N m s/rad", "velocity_filter_hz": "Hz",
    "encoder_counts_per_rev": "counts/rev", "torque_limit": "N m", "lambda_": "1/s", "settling_time": "s",
    "delta_max": "N m", "kp": "N m/rad", "kd": "N m s/rad", "horizon": "steps", "move_time": "s", "dwell": "s",
    "plate_mass": "kg", "forearm_mass": "kg", "actuator_inertia": "kg m^2", "arm_inertia": "kg m^2",
    "observer_bandwidth_hz": "Hz", "period": "s",
}  # fmt: skip


def axis_label(name: str) -> str:
    ns, f = _split_name(name)
    if ns == "error":
        return f"{name} (relative error of the true robot's {f}, 0.1 = +10 %)"
    unit = UNITS.get(f)
    return f"{name} [{unit}]" if unit else name


def _numeric(values: Sequence[Any]) -> tuple[np.ndarray, list[str] | None]:
    """Values on an axis: numbers as they are, anything else as categories 0, 1, ..."""
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        return np.asarray(values, dtype=float), None
    if all(isinstance(v, list) for v in values):  # a vector setting: plot its first entry
        return np.asarray([float(v[0]) for v in values]), None
    cats = []
    for v in values:
        if json.dumps(v) not in cats:
            cats.append(json.dumps(v))
    return np.asarray([cats.index(json.dumps(v)) for v in values], dtype=float), cats


@plots.styled
def plot_results(result: Mapping[str, Any], out_dir: Any) -> list[Path]:
    """Per swept parameter, sweep_<name>.png: both controllers' RMSE and the improvements."""
    out = Path(out_dir)
    rows = result["rows"]
    points = int(result.get("points", len(rows)))
    if len(rows) > MAX_POINTS:  # sweep.json of a forced sweep, redrawn: as write_streamed drew it
        rows = rows[:: plot_stride(len(rows))]
    spec = result["spec"]
    axes_names = [a["name"] for a in spec["axes"]]
    grid_1d = spec["samples"] == 0 and len(axes_names) == 1
    ref_label = spec["reference"]["label"]
    cand_label = spec["candidate"]["label"]
    paths = []
    for name in axes_names:
        x, cats = _numeric([r[name] for r in rows])
        order = np.argsort(x, kind="stable")
        fig, (a1, a2) = plots.subplots(1, 2, figsize=(12, 4.6))
        style = dict(marker="o", ms=4, ls="-" if grid_1d else "none")
        for prefix, label, color in (("ref", ref_label, "tab:orange"), ("cand", cand_label, "tab:blue")):
            y = np.array([r[f"{prefix}_rmse_tra_mm"] for r in rows], dtype=float)
            a1.plot(x[order], y[order], color=color, label=label, **style)
        a1.set_ylabel("RMSE_tra [mm]")
        a1.set_title("Translation RMSE")
        a1.legend()
        for k, color in zip(METRICS, ("tab:blue", "tab:green", "tab:red")):
            y = np.array([np.nan if r[f"improvement_{SHORT[k]}_pct"] is None else r[f"improvement_{SHORT[k]}_pct"] for r in rows], dtype=float)
            a2.plot(x[order], y[order], color=color, label=f"improvement {SHORT[k]}", **style)
        a2.axhline(0.0, color="k", lw=0.6)
        a2.set_ylabel(f"improvement over {ref_label} [%]")
        a2.set_title("(reference - candidate) / reference")
        a2.legend()
        for ax in (a1, a2):
            ax.set_xlabel(axis_label(name))
            if cats is not None:
                ax.set_xticks(range(len(cats)))
                ax.set_xticklabels(cats)
        kind = "grid" if spec["samples"] == 0 else f"Monte Carlo, {spec['samples']} samples, seed {spec['seed']}"
        if len(rows) < points:
            kind += f"; {len(rows)} of its {points} points drawn, every {plot_stride(points)}-th"
        fig.suptitle(f"Sweep of {name} ({kind}): {cand_label} vs {ref_label}\n{spec['scenario']['description']}", fontsize=11)
        fig.tight_layout()
        p = out / f"sweep_{re.sub(r'[^A-Za-z0-9_.-]', '_', name)}.png"
        paths.append(plots.save(fig, p))
    return paths


def spec_from_config(sweep_table: Mapping[str, Any], base: Any = None) -> dict[str, Any]:
    """The pieces of a SweepSpec from a [sweep] table as ``config.load_toml`` read it (checked
    by its experiment model: the keys, samples, the roles as ControllerSpecs):
    {'axes', 'samples', 'reference', 'candidate'}."""
    t = dict(sweep_table)
    out: dict[str, Any] = {"axes": [axis_from_toml(n, v) for n, v in t.get("params", {}).items()]}
    for key in ("samples", "reference", "candidate"):
        if key in t:
            out[key] = t[key] if isinstance(t[key], (int, ControllerSpec)) else controller_from_table(t[key], f"[sweep.{key}]")
    return out
