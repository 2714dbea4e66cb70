"""Closed-loop runs and their logs.

Everything numeric happens in C++ (``_core.simulate``, which releases the GIL, so runs go in
parallel on threads); this module chooses what to run and keeps what came out.

- ``run(controller, plant, scenario) -> RunLog``: one closed-loop run.
- ``RunLog.save``/``load``: the on-disk log, one ``.npz`` with every array of ``LOG_ARRAYS``
  and the specs and metrics as JSON (docs/experiments.md, "Logs"); ``log["X"]`` and the other
  ``LOG_DERIVED`` arrays are built on access from the stored desired values and errors.
- ``Case`` and ``run_many(cases)``: several runs in parallel threads, with a progress bar.
- ``build_cases(cases)``: the C++ objects of every case, built once in this thread before
  anything runs (a bad setting fails first, with its name) and then run; ``build_all(specs)``
  only builds, to check specs that run elsewhere (another process).
- ``METRICS``, ``SHORT``, ``improvement_pct``: the three criteria of Table III and the
  improvement in % (docs/model.md, section 8).
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
import zipfile
import zlib
from collections.abc import Iterable, Iterator, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from . import _core, atomic
from .config import ControllerSpec, PlantSpec, ScenarioSpec, resolved_settings
from .jsonable import plain

#: The three criteria of seed eq. (14)-(16), in Table III's order, and their short names.
METRICS = ("rmse_tra_mm", "rmse_rot_deg", "rmse_q_deg")
SHORT = {"rmse_tra_mm": "tra", "rmse_rot_deg": "rot", "rmse_q_deg": "q"}
METRIC_LABELS = {"rmse_tra_mm": "RMSE_tra [mm]", "rmse_rot_deg": "RMSE_rot [deg]", "rmse_q_deg": "RMSE_q [deg]"}
#: The same criteria against the plant's true state (SimResult.metrics() keys): the primary
#: figures of the tuning's score and of the fair evaluation's improvements.
TRUE_METRICS = tuple(f"true_{k}" for k in METRICS)

#: The computation-time figures of a run's metadata ``compute`` [us], over every simulated step
#: (``SimResult.step_statistics()``): nearest-rank median and p99, exact max and mean.
COMPUTE_KEYS = ("median_us", "p99_us", "max_us", "mean_us")

#: Below this reference RMSE (mm or deg) an improvement in % is meaningless (NaN): e.g. the
#: rotation error of a run without any rotation is 1e-15 deg.
IMPROVEMENT_FLOOR = 1e-9


def improvement_pct(reference: float, other: float) -> float:
    """(reference - other) / reference in %, docs/model.md section 8 (NaN when undefined)."""
    if not (math.isfinite(reference) and math.isfinite(other)) or abs(reference) < IMPROVEMENT_FLOOR:
        return float("nan")
    return 100.0 * (reference - other) / reference


#: The SimResult arrays kept in every log (and in its .npz; docs/experiments.md, "Logs"): the
#: desired pose and joint angles in float64 and the measured and true ones as float32 errors
#: against them (``X_error = X_d - X`` ...), as the C++ log stores them: the time and the
#: C++ log's list of its saved columns (``SimResult.log_columns``, name -> dtype).
LOG_ARRAYS = ("t", *_core.SimResult.log_columns)

#: The arrays a log derives on access, ``desired - error`` in float64 (what ``SimResult.X``
#: forms in C++, bit for bit): name -> (desired, error). Logs written before the errors were
#: stored hold these arrays themselves; their errors are derived the other way round.
LOG_DERIVED = {
    "X": ("X_d", "X_error"),
    "X_true": ("X_d", "X_true_error"),
    "q": ("q_d", "q_error"),
    "q_true": ("q_d", "q_true_error"),
}

#: Arrays stored as float32 in the .npz logs (docs/experiments.md, "Logs"): signals whose own
#: resolution is far coarser than float32's relative 6e-8 (the filtered velocity, torques,
#: timings, costs) and the tracking errors (6e-8 of the error itself: 0.06 nm of a 1 mm error).
#: Times and the desired pose and joint angles stay float64, so the measured ones rebuilt from
#: them reproduce Table III's micrometre-level errors.
LOG_FLOAT32 = tuple(name for name, dtype in _core.SimResult.log_columns.items() if dtype == "float32")


def write_npy(f: Any, a: np.ndarray, chunk_bytes: int = 1 << 20) -> None:
    """Writes ``a`` in the .npy format to the open binary stream ``f`` in 1 MiB slices of its
    buffer. ``np.lib.format.write_array`` on a stream that is not a real file (a zip member)
    copies through 16 MiB buffers and peaks at about 3x the array (64 MB for a 600 000-row
    pose log); the slices keep a saved log from costing more than its own size."""
    if not a.flags.c_contiguous:
        a = np.array(a, order="C")  # (np.ascontiguousarray would turn a 0-d array into 1-d)
    np.lib.format.write_array_header_1_0(f, np.lib.format.header_data_from_array_1_0(a))
    if a.dtype.hasobject:
        raise ValueError("write_npy: object arrays are not saved (no pickle)")
    data = memoryview(a.reshape(-1)).cast("B")
    for start in range(0, len(data), chunk_bytes):
        f.write(data[start : start + chunk_bytes])


@dataclass
class RunLog:
    """One closed-loop run: its arrays (those of ``LOG_ARRAYS``) and metadata (specs, metrics)."""

    name: str
    meta: dict[str, Any]
    arrays: dict[str, np.ndarray] = field(repr=False)

    @property
    def label(self) -> str:
        return self.meta.get("label", self.name)

    @property
    def metrics(self) -> dict[str, float]:
        return self.meta.get("metrics", {})

    def __getitem__(self, key: str) -> np.ndarray:
        """A stored array, or one of ``LOG_DERIVED`` built now (float64, not kept: a 600 000-row
        pose is 19 MB); an old log's stored ``X`` gives its ``X_error`` the same way."""
        return self.column(key)

    def column(self, key: str, j: int | None = None) -> np.ndarray:
        """``log[key]``, or with ``j`` its column j alone: a derived array's column is formed by
        itself (desired - error in float64, the one reconstruction of the Python side), so the
        figures never build a whole derived array."""
        a = self.arrays

        def part(name: str) -> np.ndarray:
            return a[name] if j is None else a[name][:, j]

        if key in a:
            return part(key)
        if key in LOG_DERIVED:
            desired, error = LOG_DERIVED[key]
            if desired in a and error in a:
                return np.subtract(part(desired), part(error), dtype=np.float64)  # no float64 copy of the error
        for measured, (desired, error) in LOG_DERIVED.items():
            if key == error and desired in a and measured in a:
                return part(desired) - part(measured)
        raise KeyError(key)

    def __contains__(self, key: str) -> bool:
        a = self.arrays
        if key in a:
            return True
        if key in LOG_DERIVED:
            return all(k in a for k in LOG_DERIVED[key])
        return any(key == error and desired in a and measured in a for measured, (desired, error) in LOG_DERIVED.items())

    def save(self, path: Any) -> Path:
        """Writes the log as a compressed .npz (what np.savez_compressed writes, at zlib level
        1: the float noise of a run hardly compresses further at higher levels), the arrays of
        LOG_FLOAT32 as float32, atomically (a temporary file renamed)."""
        p = Path(path)
        items = {"_meta": np.array(json.dumps(plain(self.meta))), **self.arrays}
        with atomic.atomic_path(p) as tmp:
            with zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_DEFLATED, compresslevel=1) as zf:
                for key, value in items.items():
                    a = np.asanyarray(value)
                    if key in LOG_FLOAT32 and a.dtype == np.float64:
                        a = a.astype(np.float32)
                    with zf.open(f"{key}.npy", "w", force_zip64=True) as f:
                        write_npy(f, a)
        return p

    @classmethod
    def load(cls, path: Any) -> RunLog:
        p = Path(path)
        if not p.is_file():
            raise ValueError(f"{p}: no such run log")
        try:
            with np.load(p, allow_pickle=False) as data:
                meta = json.loads(str(data["_meta"]))
                arrays = {k: data[k] for k in data.files if k != "_meta"}
        except (OSError, KeyError, ValueError, EOFError, zipfile.BadZipFile, zipfile.LargeZipFile) as e:
            raise ValueError(f"{p}: not a veloce-rt run log, or a truncated one ({type(e).__name__}: {e}); run the command again") from None
        _check_arrays(p, meta, arrays)
        return cls(meta.get("name", p.stem), meta, arrays)

    @classmethod
    def open(cls, path: Any) -> RunLog:
        """A saved log whose arrays are read from the file when used, one at a time
        (``LazyArrays``): its meta and every array's header (shape, dtype) are read and checked
        now, as ``load`` checks them, but no array's data, so that a long log is drawn (reduced
        one column at a time, ``plots.figure_log``) without being held whole."""
        p = Path(path)
        if not p.is_file():
            raise ValueError(f"{p}: no such run log")
        try:
            with zipfile.ZipFile(p) as zf:
                names = [n[: -len(".npy")] for n in zf.namelist() if n.endswith(".npy")]
                if "_meta" not in names:
                    raise KeyError("_meta is not a file in the archive")
                with np.load(p, allow_pickle=False) as data:
                    meta = json.loads(str(data["_meta"]))
                headers = {k: _npy_header(zf, f"{k}.npy") for k in names if k != "_meta"}
        except (OSError, KeyError, ValueError, EOFError, zipfile.BadZipFile, zipfile.LargeZipFile) as e:
            raise ValueError(f"{p}: not a veloce-rt run log, or a truncated one ({type(e).__name__}: {e}); run the command again") from None
        _check_arrays(p, meta, headers)
        return cls(meta.get("name", p.stem), meta, LazyArrays(p, list(headers)))

    def nonfinite_columns(self) -> list[str]:
        """The stored arrays holding a NaN or an inf (a diverged or corrupted run)."""
        return [k for k, a in self.arrays.items() if a.dtype.kind == "f" and not np.isfinite(a).all()]


def _npy_header(zf: zipfile.ZipFile, member: str) -> np.ndarray:
    """A stand-in of the array stored in ``member`` of the archive: its shape and dtype, no data
    (a zero-stride view of one element), read from the .npy header alone."""
    with zf.open(member) as f:
        version = np.lib.format.read_magic(f)
        read = {(1, 0): np.lib.format.read_array_header_1_0, (2, 0): np.lib.format.read_array_header_2_0}.get(version)
        if read is None:
            raise ValueError(f"{member}: .npy format version {version} is not supported")
        shape, _, dtype = read(f)
    return np.lib.stride_tricks.as_strided(np.zeros(1, dtype=dtype), shape=shape, strides=(0,) * len(shape), writeable=False)


class LazyArrays(Mapping[str, np.ndarray]):
    """The arrays of a saved log (``RunLog.open``), each read from the .npz when asked for and
    the last two kept: a figure's reduction reads a column's array, its desired and its error,
    never the whole log. Membership and iteration need no read."""

    KEEP = 2

    def __init__(self, path: Path, names: Sequence[str]) -> None:
        self.path = Path(path)
        self._names = list(names)
        self._kept: dict[str, np.ndarray] = {}

    def __getitem__(self, key: str) -> np.ndarray:
        if key not in self._names:
            raise KeyError(key)
        if key not in self._kept:
            try:
                with np.load(self.path, allow_pickle=False) as data:
                    a = data[key]
            except (OSError, ValueError, EOFError, zipfile.BadZipFile, zlib.error) as e:
                raise ValueError(f"{self.path}: not a veloce-rt run log, or a truncated one ({type(e).__name__}: {e}); "
                                 "run the command again") from None  # fmt: skip
            while len(self._kept) >= self.KEEP:
                del self._kept[next(iter(self._kept))]
            self._kept[key] = a
        return self._kept[key]

    def __contains__(self, key: object) -> bool:
        return key in self._names

    def __iter__(self) -> Iterator[str]:
        return iter(self._names)

    def __len__(self) -> int:
        return len(self._names)


def _check_arrays(p: Path, meta: Any, arrays: Mapping[str, np.ndarray]) -> None:
    """A log's arrays are one row per logged period, numbers: a log whose columns differ in
    length (or hold objects or text) is corrupted, refused here rather than met as an
    IndexError in a figure."""
    if not isinstance(meta, dict):
        raise ValueError(f"{p}: not a veloce-rt run log (its _meta is not a JSON object); run the command again")
    rows = {}
    for k, a in arrays.items():
        if a.ndim == 0 or a.dtype.kind not in "biuf":
            raise ValueError(f"{p}: not a veloce-rt run log (array {k!r} is {a.dtype} of shape {a.shape}, not numeric rows)")
        rows[k] = a.shape[0]
    if len(set(rows.values())) > 1:
        detail = ", ".join(f"{k} {n}" for k, n in rows.items())
        raise ValueError(f"{p}: corrupted run log: its arrays differ in length ({detail} rows); run the command again")


def compute_stats(source: Any) -> dict[str, float]:
    """The ``compute`` figures (``COMPUTE_KEYS``) of a ``SimResult`` or a ``RunLog``, over every
    simulated step. They are accumulated in C++ (``SimResult.step_statistics()``); a log's column
    holds only the rows ``log_every`` kept, so an array is refused rather than summarized."""
    if isinstance(source, RunLog):
        return dict(source.meta["compute"])
    if isinstance(source, _core.SimResult):
        c = source.step_statistics()["compute"]
        return {k: float(c[k]) for k in COMPUTE_KEYS}
    raise ValueError(
        f"compute_stats: expected a SimResult or a RunLog, got {type(source).__name__}; the statistics cover every "
        "simulated step and come from C++ (SimResult.step_statistics()), not from a thinned log's column"
    )


@dataclass
class Built:
    """The C++ objects of one run, built from its specs: a controller and a plant of its own
    (both have state), and a trajectory that runs may share (it is read-only)."""

    controller: _core.Controller
    plant: _core.Plant
    trajectory: _core.Trajectory


def run(
    controller: ControllerSpec,
    plant: PlantSpec | None = None,
    scenario: ScenarioSpec | None = None,
    name: str | None = None,
    extra: Mapping[str, Any] | None = None,
    log_every: int = 1,
    built: Built | None = None,
) -> RunLog:
    """Runs one controller in closed loop with the plant on the scenario (in C++); the log
    keeps every ``log_every``-th control period (the metrics cover every period). ``built``:
    the specs' objects, already built (``build_cases``); by default they are built here."""
    plant = plant or PlantSpec()
    scenario = scenario or ScenarioSpec()
    if built is None:
        built = Built(controller.build(), plant.build(), scenario.build())
    start = time.perf_counter()
    result = _core.simulate(built.controller, built.trajectory, plant=built.plant, duration=scenario.duration, log_every=log_every,
                            time_scaling=scenario.simulate_time_scaling())  # fmt: skip
    wall = time.perf_counter() - start
    full = {k: float(v) for k, v in result.metrics().items()}
    # Over every simulated period too (C++, RunMetrics): exact counts, iterations, mean and max
    # computation time, nearest-rank percentiles from a log-spaced histogram (within 0.481 %).
    steps = result.step_statistics()
    arrays = {k: np.asarray(getattr(result, k)) for k in LOG_ARRAYS}  # views of the C++ log, no copy
    meta = {
        "name": name or controller.kind,
        "label": controller.display_label,
        "controller": controller.to_dict(),
        "controller_settings": resolved_settings(built.controller),
        "plant": plant.to_dict(),
        "scenario": scenario.to_dict(),
        "steps": int(result.steps),
        "simulated_steps": int(result.simulated_steps),
        "log_every": int(result.log_every),
        "period": float(result.period),
        "error": str(result.error),
        # Over every simulated period (SimResult.metrics()), whatever log_every kept in the log.
        "metrics": {**{k: float(full[k]) for k in METRICS}, "max_abs_torque": float(full["max_abs_torque_nm"])},
        "metrics_true": {k: float(full[f"true_{k}"]) for k in METRICS},
        "run_metrics": full,
        "tripped": bool(result.tripped),
        "trip_time": result.trip_time,
        # The controller in ControllerStatus.FAULT (zero torque, latched): the run went on
        # uncontrolled, so its metrics say little about the controller (the CLI exits 5).
        "faulted": bool(result.faulted),
        "fault_time": result.fault_time,
        "fault_reason": str(result.fault_reason),
        "fault_steps": int(full["fault_steps"]),
        # The time-scaling governor's figures (docs/time_scaling.md; enabled false without it).
        "time_scaling": plain(result.time_scaling),
        "compute": {k: float(steps["compute"][k]) for k in COMPUTE_KEYS},
        "mean_iterations": float(steps["mean_iterations"]),
        "max_iterations": int(steps["max_iterations"]),
        "status_counts": dict(steps["status_counts"]),
        "wall_s": wall,
        **(dict(extra) if extra else {}),
    }
    return RunLog(meta["name"], meta, arrays)


class Buildable(Protocol):
    """A spec (controller, plant or scenario) that builds its C++ object."""

    def build(self) -> Any: ...


def build_all(specs: Iterable[Buildable]) -> None:
    """Builds every spec once, in this thread, and drops the objects: for specs that run
    elsewhere (a worker process), so that a bad name or value fails fast, with its one-line
    ValueError, instead of inside a worker. Runs in this process use ``build_cases``."""
    for spec in specs:
        spec.build()


@dataclass
class Case:
    """One run to do: a name, a controller, a plant, a scenario and free metadata."""

    name: str
    controller: ControllerSpec
    plant: PlantSpec = field(default_factory=PlantSpec)
    scenario: ScenarioSpec = field(default_factory=ScenarioSpec)
    extra: dict[str, Any] = field(default_factory=dict)
    log_every: int = 1

    def specs(self) -> tuple[ControllerSpec, PlantSpec, ScenarioSpec]:
        return self.controller, self.plant, self.scenario


def build_cases(cases: Sequence[Case]) -> list[Built]:
    """The C++ objects of every case, built once, in this thread, before anything runs: a bad
    name or value fails fast with its one-line ValueError. Cases that share a scenario (the same
    spec, or an equal one) share its trajectory."""
    trajectories: list[tuple[ScenarioSpec, _core.Trajectory]] = []
    out = []
    for c in cases:
        trajectory = next((t for s, t in trajectories if s is c.scenario or s == c.scenario), None)
        if trajectory is None:
            trajectory = c.scenario.build()
            trajectories.append((c.scenario, trajectory))
        out.append(Built(c.controller.build(), c.plant.build(), trajectory))
    return out


def default_workers() -> int:
    return max(1, min(4, os.cpu_count() or 1))


class _NoBar:
    def update(self, n: int = 1) -> None:
        pass

    def close(self) -> None:
        pass


def progress_bar(total: int, desc: str, progress: bool) -> Any:
    """tqdm's bar where it would show (a terminal, a notebook), else one that does nothing:
    tqdm.auto pulls in asyncio and ssl (7 MB) at import, which a log-writing command run from a
    script or a test does not need."""
    shown = progress and (sys.stderr.isatty() or "ipykernel" in sys.modules)
    if not shown:
        return _NoBar()
    from tqdm.auto import tqdm

    return tqdm(total=total, desc=desc, unit="run", disable=None)


def run_many(
    cases: Sequence[Case], workers: int | None = None, progress: bool = True, desc: str = "runs", built: Sequence[Built] | None = None
) -> list[RunLog]:
    """Runs the cases in parallel threads (simulate releases the GIL); results in order.
    ``built``: ``build_cases(cases)`` when the caller built them already (to fail before it
    printed or created anything); by default they are built here, before the first run."""
    built = build_cases(cases) if built is None else built
    if len(built) != len(cases):
        raise ValueError(f"run_many: built: expected {len(cases)} built cases, got {len(built)}")
    workers = workers or default_workers()
    out: list[RunLog | None] = [None] * len(cases)
    bar = progress_bar(len(cases), desc, progress)
    try:
        with ThreadPoolExecutor(max_workers=workers) as pool:
            futures = {
                pool.submit(run, c.controller, c.plant, c.scenario, c.name, c.extra, c.log_every, b): i
                for i, (c, b) in enumerate(zip(cases, built))
            }
            for f in as_completed(futures):
                out[futures[f]] = f.result()
                bar.update(1)
    finally:
        bar.close()
    return [o for o in out if o is not None]
