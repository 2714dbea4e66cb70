"""Closed-loop runs, their logs, Table III and the paper's experiment end to end.

Everything numeric happens in C++ (``veloce_rt.simulate``, which releases the GIL, so runs go
in parallel on threads); this module only chooses what to run, stores it and tabulates it.

- ``run(controller, plant, scenario) -> RunLog``: one closed-loop run; ``RunLog.save``/``load``
  keep every array of the ``SimResult`` plus its specs and metrics in one ``.npz``.
- ``run_many(cases)``: several runs in parallel, with a progress bar.
- ``table3(logs)``: Table III (RMSE of seed eq. 14-16 and the improvements over PD) beside the
  paper's figures, with the extra rows (ablation and robustness variants).
- ``reproduce(out_dir)``: the whole experiment of ``veloce-rt reproduce``.
- ``bench(...)``: per-step computation times of PD and Ex-Fast NMPC-PD from the logs.
"""

from __future__ import annotations

import datetime as _dt
import json
import math
import os
import platform
import subprocess
import time
import zipfile
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Dict, Iterable, List, Mapping, Optional, Sequence

import numpy as np

import veloce_rt as vr

from . import atomic, fair
from .config import IDEAL_SENSORS, ControllerSpec, PlantSpec, ScenarioSpec, _plain

#: The SimResult arrays kept in every log.
LOG_ARRAYS = (
    "t", "X", "X_true", "X_d", "q", "q_true", "q_d", "qd", "tau", "tau_applied",
    "iterations", "compute_us", "cost", "status",
)  # fmt: skip

#: Arrays stored as float32 in the .npz logs (docs/experiments.md, "Logs"): signals whose own
#: resolution is far coarser than float32's relative 6e-8 (the filtered velocity, torques,
#: timings, costs). Times and every pose and joint angle stay float64: the tracking errors of
#: Table III are differences of those at the micrometre level, and the logs must reproduce the
#: table exactly.
LOG_FLOAT32 = ("qd", "tau", "tau_applied", "compute_us", "cost")

#: reproduce logs every REPRODUCE_LOG_EVERY-th control period (1 kHz at the 10 kHz loop): the
#: figures need no more, and the logs fit in a few tens of MB. Table III is the RMSE over every
#: simulated period all the same (SimResult.metrics(), accumulated in C++; docs/experiments.md).
REPRODUCE_LOG_EVERY = 10

#: Name of the marker file of an interrupted or failed run's directory.
INCOMPLETE = "INCOMPLETE"

#: The three criteria of seed eq. (14)-(16), in Table III's order, and their short names.
METRICS = ("rmse_tra_mm", "rmse_rot_deg", "rmse_q_deg")
SHORT = {"rmse_tra_mm": "tra", "rmse_rot_deg": "rot", "rmse_q_deg": "q"}
METRIC_LABELS = {"rmse_tra_mm": "RMSE_tra [mm]", "rmse_rot_deg": "RMSE_rot [deg]", "rmse_q_deg": "RMSE_q [deg]"}

#: Table III of the seed (real robot): PD, Ex-Fast NMPC-PD and the improvements in %.
PAPER_TABLE3 = {
    "pd": {"rmse_tra_mm": 3.63, "rmse_rot_deg": 242.18, "rmse_q_deg": 13.29},
    "exfast": {"rmse_tra_mm": 2.33, "rmse_rot_deg": 163.04, "rmse_q_deg": 8.99},
    "improvement_pct": {"rmse_tra_mm": 35.81, "rmse_rot_deg": 32.68, "rmse_q_deg": 32.36},
}
PAPER_ROTATION_NOTE = (
    "The paper's absolute rotation figures (242.18 and 163.04 deg RMSE) are not physical: the platform "
    "rotation of the scenario spans a few tens of degrees, so an RMSE above 180 deg cannot come from "
    "tracking errors; only the paper's improvement (32.68 %) is comparable."
)
SIMULATION_NOTE = (
    "Our figures come from the simulated plant of MODEL.md section 4 (encoders of 5000 pulses/rev x4, "
    "velocity by backward difference with a low pass, friction), not from the real robot: the absolute "
    "errors are far smaller than the paper's; the improvements are what compares."
)


#: Below this reference RMSE (mm or deg) an improvement in % is meaningless (NaN): e.g. the
#: rotation error of a run without any rotation is 1e-15 deg.
IMPROVEMENT_FLOOR = 1e-9


def improvement_pct(reference: float, other: float) -> float:
    """(reference - other) / reference in %, MODEL.md section 7 (NaN when undefined)."""
    if not (math.isfinite(reference) and math.isfinite(other)) or abs(reference) < IMPROVEMENT_FLOOR:
        return float("nan")
    return 100.0 * (reference - other) / reference


def _json_number(x: Any) -> Any:
    return None if isinstance(x, float) and not math.isfinite(x) else x


# --- one run --------------------------------------------------------------------------


@dataclass
class RunLog:
    """One closed-loop run: its arrays (those of ``LOG_ARRAYS``) and metadata (specs, metrics)."""

    name: str
    meta: Dict[str, Any]
    arrays: Dict[str, np.ndarray] = field(repr=False)

    @property
    def label(self) -> str:
        return self.meta.get("label", self.name)

    @property
    def metrics(self) -> Dict[str, float]:
        return self.meta.get("metrics", {})

    def __getitem__(self, key: str) -> np.ndarray:
        return self.arrays[key]

    def save(self, path: Any) -> Path:
        """Writes the log as a compressed .npz (what np.savez_compressed writes, at zlib level
        1: the float noise of a run hardly compresses further at higher levels), the arrays of
        LOG_FLOAT32 as float32, atomically (a temporary file renamed)."""
        p = Path(path)
        items = {"_meta": np.array(json.dumps(_plain(self.meta))), **self.arrays}
        with atomic.atomic_path(p) as tmp:
            with zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_DEFLATED, compresslevel=1) as zf:
                for key, value in items.items():
                    a = np.asanyarray(value)
                    if key in LOG_FLOAT32 and a.dtype == np.float64:
                        a = a.astype(np.float32)
                    with zf.open(f"{key}.npy", "w", force_zip64=True) as f:
                        np.lib.format.write_array(f, a, allow_pickle=False)
        return p

    @classmethod
    def load(cls, path: Any) -> "RunLog":
        p = Path(path)
        if not p.is_file():
            raise ValueError(f"{p}: no such run log")
        try:
            with np.load(p, allow_pickle=False) as data:
                meta = json.loads(str(data["_meta"]))
                arrays = {k: data[k] for k in data.files if k != "_meta"}
        except (OSError, KeyError, ValueError, EOFError, zipfile.BadZipFile, zipfile.LargeZipFile) as e:
            raise ValueError(f"{p}: not a veloce-rt run log, or a truncated one ({type(e).__name__}: {e}); run the command again") from None
        return cls(meta.get("name", p.stem), meta, arrays)


def compute_stats(compute_us: np.ndarray) -> Dict[str, float]:
    """median, p99, max and mean of the per-step computation time [us]."""
    c = np.asarray(compute_us, dtype=float)
    if c.size == 0:
        return {"median_us": float("nan"), "p99_us": float("nan"), "max_us": float("nan"), "mean_us": float("nan")}
    return {
        "median_us": float(np.median(c)),
        "p99_us": float(np.percentile(c, 99)),
        "max_us": float(np.max(c)),
        "mean_us": float(np.mean(c)),
    }


def run(
    controller: ControllerSpec,
    plant: Optional[PlantSpec] = None,
    scenario: Optional[ScenarioSpec] = None,
    name: Optional[str] = None,
    extra: Optional[Mapping[str, Any]] = None,
    log_every: int = 1,
) -> RunLog:
    """Runs one controller in closed loop with the plant on the scenario (in C++); the log
    keeps every ``log_every``-th control period (the metrics are those of the kept rows)."""
    plant = plant or PlantSpec()
    scenario = scenario or ScenarioSpec()
    ctrl = controller.build()
    sim_plant = plant.build()
    trajectory = scenario.build()
    start = time.perf_counter()
    result = vr.simulate(ctrl, trajectory, plant=sim_plant, duration=scenario.duration, log_every=log_every)
    wall = time.perf_counter() - start
    full = {k: float(v) for k, v in result.metrics().items()}
    arrays = {k: np.asarray(getattr(result, k)) for k in LOG_ARRAYS}  # views of the C++ log, no copy
    iters = arrays["iterations"]
    status = arrays["status"]
    meta = {
        "name": name or controller.kind,
        "label": controller.display_label,
        "controller": controller.to_dict(),
        "controller_settings": controller.resolved_settings(),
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
        "compute": compute_stats(arrays["compute_us"]),
        "mean_iterations": float(iters.mean()) if iters.size else 0.0,
        "status_counts": {str(vr.ControllerStatus(int(s)).name): int(n) for s, n in zip(*np.unique(status, return_counts=True))},
        "wall_s": wall,
        **(dict(extra) if extra else {}),
    }
    return RunLog(meta["name"], meta, arrays)


@dataclass
class Case:
    """One run to do: a name, a controller, a plant, a scenario and free metadata."""

    name: str
    controller: ControllerSpec
    plant: PlantSpec = field(default_factory=PlantSpec)
    scenario: ScenarioSpec = field(default_factory=ScenarioSpec)
    extra: Dict[str, Any] = field(default_factory=dict)
    log_every: int = 1


def default_workers() -> int:
    return max(1, min(4, os.cpu_count() or 1))


def run_many(cases: Sequence[Case], workers: Optional[int] = None, progress: bool = True, desc: str = "runs") -> List[RunLog]:
    """Runs the cases in parallel threads (simulate releases the GIL); results in order."""
    from tqdm.auto import tqdm

    # Build every object once up front, in this thread: a bad setting fails fast and clearly.
    for c in cases:
        c.controller.build()
        c.plant.build()
        c.scenario.build()
    workers = workers or default_workers()
    out: List[Optional[RunLog]] = [None] * len(cases)
    bar = tqdm(total=len(cases), desc=desc, unit="run", disable=not progress or None)
    try:
        with ThreadPoolExecutor(max_workers=workers) as pool:
            futures = {
                pool.submit(run, c.controller, c.plant, c.scenario, c.name, c.extra, c.log_every): i for i, c in enumerate(cases)
            }
            from concurrent.futures import as_completed

            for f in as_completed(futures):
                out[futures[f]] = f.result()
                bar.update(1)
    finally:
        bar.close()
    return [o for o in out if o is not None]


# --- Table III --------------------------------------------------------------------------

#: The controllers of reproduce: the paper's two and the ablation.
REPRODUCE_CONTROLLERS = (
    ControllerSpec("pd"),
    ControllerSpec("exfast"),
    ControllerSpec("pd_observer"),
)

#: The plants of reproduce: (key, description, spec). The first is the paper's comparison.
REPRODUCE_VARIANTS = (
    ("nominal", "default plant (MODEL.md section 4)", PlantSpec()),
    ("payload_0.1kg", "0.1 kg payload unknown to the controllers", PlantSpec(options={"payload_mass": 0.1})),
    ("ideal_sensors", "ideal sensors: exact q and qd (friction kept)", PlantSpec(options=dict(IDEAL_SENSORS))),
    ("ideal_plant", "ideal plant: the controllers' model exactly (no friction, sensors exact)", PlantSpec(ideal=True)),
    ("realistic", "realistic robot, seed 0 (model error, actuator dynamics, Stribeck friction, structural mode; docs/model.md)",
     PlantSpec(realistic=True, seed=0)),
)


def controller_row(log: RunLog, reference: Optional[RunLog]) -> Dict[str, Any]:
    """A Table III row: the three RMSE figures, the improvements over the reference in %,
    and the same against the true (unquantized) state."""
    m = log.metrics
    row: Dict[str, Any] = {"label": log.label, "kind": log.meta["controller"]["kind"], "log": f"logs/{log.name}.npz"}
    for k in METRICS:
        row[k] = float(m[k])
    row["max_abs_torque"] = float(m.get("max_abs_torque", float("nan")))
    for k in METRICS:
        ref = reference.metrics[k] if reference is not None else m[k]
        row[f"improvement_{SHORT[k]}_pct"] = _json_number(improvement_pct(ref, m[k]))
    row["true_state"] = {k: float(log.meta["metrics_true"][k]) for k in METRICS}
    row["compute"] = log.meta.get("compute", {})
    row["error"] = log.meta.get("error", "")
    return row


def table3(logs: Sequence[RunLog]) -> Dict[str, Any]:
    """Table III from the logs of reproduce (meta 'variant' and controller kind per log).

    ``controllers``: the nominal plant's rows; ``variants``: every plant's rows (nominal included);
    ``improvement_pct``: Ex-Fast over PD on the nominal plant; ``gain_split``: the share of
    that gain the ablation (PD on the observer, no NMPC) already gets."""
    by_variant: Dict[str, Dict[str, RunLog]] = {}
    for log in logs:
        by_variant.setdefault(log.meta.get("variant", "nominal"), {})[log.meta["controller"]["kind"]] = log
    variants: Dict[str, Any] = {}
    for key, group in by_variant.items():
        ref = group.get("pd")
        variants[key] = {
            "description": next(iter(group.values())).meta.get("variant_description", key),
            "plant": next(iter(group.values())).meta["plant"],
            "controllers": {kind: controller_row(log, ref) for kind, log in group.items()},
        }
    main_key = "nominal" if "nominal" in variants else next(iter(variants))
    main = variants[main_key]["controllers"]
    out: Dict[str, Any] = {
        "title": "Table III: performance comparison of the proposed controller and the standard PD",
        "plant": variants[main_key]["plant"],
        "scenario": next(iter(by_variant[main_key].values())).meta["scenario"],
        "controllers": main,
    }
    if "pd" in main and "exfast" in main:
        out["improvement_pct"] = {k: main["exfast"][f"improvement_{SHORT[k]}_pct"] for k in METRICS}
    if {"pd", "exfast", "pd_observer"} <= set(main):
        split = {}
        for k in METRICS:
            gain = main["pd"][k] - main["exfast"][k]
            obs = main["pd"][k] - main["pd_observer"][k]
            split[k] = {
                "observer_share_pct": _json_number(100.0 * obs / gain) if gain != 0 else None,
                "nmpc_share_pct": _json_number(100.0 * (gain - obs) / gain) if gain != 0 else None,
            }
        out["gain_split"] = split
    out["variants"] = variants
    out["paper"] = {**PAPER_TABLE3, "note": PAPER_ROTATION_NOTE}
    out["notes"] = [SIMULATION_NOTE, PAPER_ROTATION_NOTE]
    return out


def _fmt(x: Any, digits: int = 3) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    return f"{x:.{digits}f}"


def _pct(x: Any) -> str:
    return "n/a" if x is None or (isinstance(x, float) and not math.isfinite(x)) else f"{x:.2f} %"


def table3_markdown(table: Mapping[str, Any]) -> str:
    """Table III as Markdown: ours beside the paper's, then the extra rows."""
    main = table["controllers"]
    lines = ["# Table III: Ex-Fast NMPC-PD vs standard PD", ""]
    lines.append(f"Scenario: {table['scenario'].get('description', '')}. Plant: {table['plant'].get('description', '')}.")
    lines.append("Errors are desired - measured (forward kinematics of the encoders), eq. (14)-(16).")
    lines.append("")
    if "pd" in main and "exfast" in main:
        lines += [
            "| Performance | Standard PD | Ex-Fast NMPC-PD | Improvement | Paper: PD | Paper: Ex-Fast | Paper: improvement |",
            "|---|---:|---:|---:|---:|---:|---:|",
        ]
        for k in METRICS:
            lines.append(
                f"| {METRIC_LABELS[k]} | {_fmt(main['pd'][k], 4)} | {_fmt(main['exfast'][k], 4)} | "
                f"{_pct(main['exfast'][f'improvement_{SHORT[k]}_pct'])} | {PAPER_TABLE3['pd'][k]:.2f} | "
                f"{PAPER_TABLE3['exfast'][k]:.2f} | {PAPER_TABLE3['improvement_pct'][k]:.2f} % |"
            )
        lines.append("")
    lines.append("Notes:")
    lines.append("")
    for note in table.get("notes", []):
        lines.append(f"- {note}")
    if "gain_split" in table:
        g = table["gain_split"]
        shares = ", ".join(
            f"{SHORT[k]} {_fmt(g[k]['observer_share_pct'], 0)} % / {_fmt(g[k]['nmpc_share_pct'], 0)} %" for k in METRICS
        )
        lines.append(
            "- Where the gain comes from (share of the PD -> Ex-Fast RMSE reduction obtained by the observer alone, "
            f"i.e. the ablation 'PD on observer', / by the NMPC term on top): {shares}."
        )
    lines += ["", "## Extra rows: ablation and robustness", ""]
    lines.append("Improvements are over the standard PD on the same plant.")
    lines.append("")
    lines += [
        "| Plant | Controller | RMSE_tra [mm] | RMSE_rot [deg] | RMSE_q [deg] | Impr. tra | Impr. rot | Impr. q | max abs torque [N m] |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for key, v in table["variants"].items():
        for kind, row in v["controllers"].items():
            lines.append(
                f"| {v['description']} | {row['label']} | {_fmt(row['rmse_tra_mm'], 4)} | {_fmt(row['rmse_rot_deg'], 4)} | "
                f"{_fmt(row['rmse_q_deg'], 4)} | {_pct(row['improvement_tra_pct']) if kind != 'pd' else '-'} | "
                f"{_pct(row['improvement_rot_pct']) if kind != 'pd' else '-'} | "
                f"{_pct(row['improvement_q_pct']) if kind != 'pd' else '-'} | {_fmt(row['max_abs_torque'], 2)} |"
            )
    lines += ["", "## The same against the true state (no encoder quantization in the error)", ""]
    lines += ["| Plant | Controller | RMSE_tra [mm] | RMSE_rot [deg] | RMSE_q [deg] |", "|---|---|---:|---:|---:|"]
    for key, v in table["variants"].items():
        for kind, row in v["controllers"].items():
            t = row["true_state"]
            lines.append(
                f"| {v['description']} | {row['label']} | {_fmt(t['rmse_tra_mm'], 5)} | {_fmt(t['rmse_rot_deg'], 5)} | "
                f"{_fmt(t['rmse_q_deg'], 5)} |"
            )
    errors = [(k, kind, row["error"]) for k, v in table["variants"].items() for kind, row in v["controllers"].items() if row["error"]]
    if errors:
        lines += ["", "Runs that stopped early:", ""]
        lines += [f"- {k} / {kind}: {e}" for k, kind, e in errors]
    return "\n".join(lines) + "\n"


# --- computation time (Fig. 4) and the harness: other modules, behind a narrow interface -----


def bench(
    horizons: Sequence[int] = (1, 5, 10, 20),
    scenario: Optional[ScenarioSpec] = None,
    plant: Optional[PlantSpec] = None,
    settings: Optional[Mapping[str, Any]] = None,
    progress: bool = True,
    workers: int = 1,
) -> Dict[str, Any]:
    """Per-step computation time of PD and of Ex-Fast NMPC-PD at each N_p, from the
    compute_us of closed-loop runs (the controller timing itself in C++). Serial by default so
    that the runs do not compete for the cores."""
    scenario = scenario or ScenarioSpec("short", duration=2.0)
    cases = [Case("pd", ControllerSpec("pd"), plant or PlantSpec(), scenario)]
    for n in horizons:
        cases.append(Case(f"exfast_np{n}", ControllerSpec("exfast", {**(settings or {}), "horizon": int(n)}), plant or PlantSpec(), scenario))
    logs = run_many(cases, workers=workers, progress=progress, desc="bench")
    rows = []
    for case, log in zip(cases, logs):
        rows.append(
            {
                "controller": log.label,
                "kind": case.controller.kind,
                "horizon": int(case.controller.settings.get("horizon", 0)) or None,
                **log.meta["compute"],
                "mean_iterations": log.meta["mean_iterations"],
                "steps": log.meta["steps"],
                **{k: log.metrics[k] for k in METRICS},
            }
        )
    return {
        "scenario": scenario.to_dict(),
        "rows": rows,
        "note": (
            "compute_us is the controller's own timing of each step inside a simulation (plant included in the "
            "loop, no real-time scheduling); it is not a substitute for the C++ Google Benchmark binaries."
        ),
        "machine": machine_info(),
    }


def bench_markdown(b: Mapping[str, Any]) -> str:
    lines = [
        "| controller | N_p | median [us] | p99 [us] | max [us] | mean iterations | RMSE_tra [mm] |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for r in b["rows"]:
        lines.append(
            f"| {r['controller']} | {r['horizon'] or '-'} | {r['median_us']:.2f} | {r['p99_us']:.2f} | {r['max_us']:.2f} | "
            f"{r['mean_iterations']:.2f} | {r['rmse_tra_mm']:.4f} |"
        )
    return "\n".join(lines) + "\n"


#: N_p of the computation-time comparison inside reproduce (and with --quick). N_p = 20 is left
#: out by default: the derivative-free classical NMPC takes seconds per step there, minutes for
#: the comparison's 50 steps; ``--timing-horizons 1,5,10,20`` or ``python -m veloce_rt.timing``
#: includes it.
TIMING_HORIZONS = (1, 5, 10)
TIMING_HORIZONS_QUICK = (1, 5)


def computation_time(
    out_dir: Path, quick: bool, progress: bool = True, horizons: Optional[Sequence[int]] = None
) -> Dict[str, Any]:
    """Fig. 4: ``veloce_rt.timing.compare`` (the NLopt comparison) with its quick settings; when
    that module is missing or fails, the PD/Ex-Fast timings of ``bench`` with a note saying so.
    Always writes timing.json, timing.md and fig4_timing.png. Returns {'source', 'note', 'data'}."""
    from . import plots

    horizons = tuple(horizons) if horizons else (TIMING_HORIZONS_QUICK if quick else TIMING_HORIZONS)
    reason = ""
    try:
        from . import timing  # the NLopt issue's module
    except ImportError as e:
        timing = None
        reason = f"veloce_rt.timing is not available in this build ({e}); Fig. 4 shows PD and Ex-Fast NMPC-PD only"
    if timing is not None:
        try:
            kwargs: Dict[str, Any] = {"horizons": horizons, "quick": True}
            data = timing.compare(out_dir, **kwargs)
            if (out_dir / "timing.json").exists() and (out_dir / "fig4_timing.png").exists():
                note = (
                    f"Fig. 4 from veloce_rt.timing.compare with its quick settings at N_p = {', '.join(map(str, horizons))}: "
                    f"Ex-Fast runs of {data.get('duration_fast_s', '?')} s, NLopt runs of {data.get('duration_slow_s', '?')} s "
                    "from t = 0, each against a paired Ex-Fast run; the full comparison is "
                    "`python -m veloce_rt.timing --out DIR`"
                )
                return {"source": "veloce_rt.timing.compare", "note": note, "data": data}
            reason = "veloce_rt.timing.compare did not write timing.json and fig4_timing.png"
        except Exception as e:  # another module's failure must not stop the experiment
            reason = f"veloce_rt.timing.compare failed ({type(e).__name__}: {e}); Fig. 4 shows PD and Ex-Fast NMPC-PD only"
    b = bench(horizons, ScenarioSpec("short", duration=1.0 if quick else 2.0), progress=progress)
    data = {"source": "veloce_rt.experiments.bench (fallback)", "fallback_reason": reason, **b}
    atomic.write_json(out_dir / "timing.json", _plain(data))
    md = ["# Computation time per control step (Fig. 4)", "", f"Note: {reason}.", "", bench_markdown(b), b["note"]]
    atomic.write_text(out_dir / "timing.md", "\n".join(md) + "\n")
    plots.fig4_timing_fallback(data, out_dir / "fig4_timing.png")
    return {"source": data["source"], "note": reason, "data": data}


def harness_run(out_dir: Path, quick: bool) -> Dict[str, Any]:
    """A real-time harness run through ``veloce_rt.harness.run`` when the module and its binary
    exist; else a note. Writes harness.json (the report, or the reason there is none)."""
    duration = 0.5 if quick else 5.0
    result: Dict[str, Any]
    try:
        from . import harness  # the real-time harness issue's module
    except ImportError as e:
        result = {"ran": False, "note": f"no harness run: veloce_rt.harness is not available in this build ({e})"}
    else:
        try:
            report = harness.run(controller="exfast", duration_s=duration)
            result = {"ran": True, "note": "", "duration_s": duration, "report": report}
        except Exception as e:  # a missing binary or a refused scheduler: say so, keep going
            result = {"ran": False, "note": f"no harness run: {type(e).__name__}: {e}"}
    atomic.write_json(out_dir / "harness.json", _plain(result), default=str)
    return result


def harness_summary(report: Any) -> Dict[str, Any]:
    """A few figures of a harness report (schema veloce-rt-harness/1), {} for anything else."""
    if not isinstance(report, Mapping):
        return {}
    try:
        return {
            "policy": report["realtime"]["policy"],
            "tet_p50_us": report["tet_us"]["p50"],
            "tet_p99_9_us": report["tet_us"]["p99_9"],
            "tet_max_us": report["tet_us"]["max"],
            "latency_p99_us": report["latency_us"]["p99"],
            "deadline_miss_rate": report["deadline"]["miss_rate"],
        }
    except (KeyError, TypeError):
        return {}


# --- reproduce ---------------------------------------------------------------------------


def machine_info() -> Dict[str, Any]:
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "platform": platform.platform(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "veloce_rt": vr.__version__,
    }


def _git_commit() -> str:
    try:
        r = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], cwd=Path(__file__).resolve().parent, capture_output=True, text=True, timeout=5
        )
        return r.stdout.strip() if r.returncode == 0 else ""
    except (OSError, subprocess.SubprocessError):
        return ""


def reproduce_cases(scenario: ScenarioSpec, log_every: int = REPRODUCE_LOG_EVERY) -> List[Case]:
    cases = []
    for key, description, plant in REPRODUCE_VARIANTS:
        for c in REPRODUCE_CONTROLLERS:
            extra = {"variant": key, "variant_description": description}
            cases.append(Case(f"{key}_{c.kind}", c, plant, scenario, extra, log_every=log_every))
    return cases


def write_manifest(out_dir: Path, manifest: Mapping[str, Any]) -> None:
    """Writes manifest.json atomically: the last file of a result directory, whose presence
    says the directory is complete."""
    atomic.write_json(Path(out_dir) / "manifest.json", _plain(manifest))


def read_manifest(out_dir: Path) -> Dict[str, Any]:
    p = out_dir / "manifest.json"
    if not p.exists():
        return {}
    try:
        return json.loads(p.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise ValueError(f"{p}: not valid JSON ({e}); the directory is corrupted: run the command again") from None


def prepare_out_dir(out_dir: Any, option: str = "--out") -> Path:
    """The output directory, created, checked writable-as-a-directory, and marked as not yet
    complete: a stale manifest.json of an earlier run is removed (the new one is written last)
    and so is an earlier INCOMPLETE marker. ValueError when the path is a file."""
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ValueError(f"{option} {out}: is a file, not a directory; remove it or choose another {option}")
    for parent in out.parents:
        if parent.exists() and not parent.is_dir():
            raise ValueError(f"{option} {out}: {parent} is a file, not a directory; choose another {option}")
    out.mkdir(parents=True, exist_ok=True)
    for stale in ("manifest.json", INCOMPLETE):
        try:
            (out / stale).unlink()
        except FileNotFoundError:
            pass
    return out


def mark_incomplete(out_dir: Path, reason: str) -> None:
    """Leaves an INCOMPLETE file saying why (plot and report refuse the directory); quiet when
    even that cannot be written (a full disk)."""
    try:
        atomic.write_text(Path(out_dir) / INCOMPLETE, f"This directory is incomplete: {reason}\nRun the command again.\n")
    except OSError:
        pass


def check_complete(out_dir: Any, command: str = "plot") -> Dict[str, Any]:
    """The manifest of a complete result directory, or ValueError (one line) saying why the
    directory is not one: missing, interrupted (INCOMPLETE or no manifest.json), corrupted
    manifest, or a listed log missing."""
    out = Path(out_dir)
    if not out.is_dir():
        raise ValueError(f"{command}: {out} is not a directory")
    marker = out / INCOMPLETE
    if marker.exists():
        first = marker.read_text(errors="replace").strip().splitlines()
        raise ValueError(f"{command}: {out} is incomplete ({first[0] if first else 'INCOMPLETE'}); run the command again")
    if not (out / "manifest.json").exists():
        raise ValueError(
            f"{command}: {out} has no manifest.json: not a result directory, or its run was interrupted; run the command again"
        )
    manifest = read_manifest(out)
    if not isinstance(manifest, dict):
        raise ValueError(f"{command}: {out}/manifest.json is not a manifest; the directory is corrupted: run the command again")
    missing = [r["file"] for r in manifest.get("runs", []) if isinstance(r, dict) and "file" in r and not (out / r["file"]).is_file()]
    if missing:
        raise ValueError(f"{command}: {out} is missing {missing[0]} (listed in manifest.json); run the command again")
    return manifest


def _write_or_mark(out: Path, body: Callable[[], Any]) -> Any:
    """Runs body; on any failure (Ctrl-C included) marks the directory INCOMPLETE and re-raises."""
    try:
        return body()
    except BaseException as e:
        what = "interrupted (Ctrl-C)" if isinstance(e, KeyboardInterrupt) else f"{type(e).__name__}: {e}"
        mark_incomplete(out, " ".join(what.split()))
        raise


def reproduce(
    out_dir: Any,
    quick: bool = False,
    progress: bool = True,
    harness: bool = True,
    workers: Optional[int] = None,
    seed: int = 0,
    timing_horizons: Optional[Sequence[int]] = None,
    log: Callable[[str], None] = print,
) -> Dict[str, Any]:
    """The paper's experiment (MODEL.md defaults) end to end; see docs/experiments.md.

    quick: the short scenario (3 s) instead of the 13 s one, the shortest timing settings and
    a brief harness run, for tests and smoke runs. Returns the manifest.

    Every file is written atomically and manifest.json last; an interrupted or failed run
    leaves an INCOMPLETE file instead of a manifest (``veloce-rt plot`` refuses it)."""
    out = prepare_out_dir(out_dir)
    return _write_or_mark(out, lambda: _reproduce(out, quick, progress, harness, workers, seed, timing_horizons, log))


def _reproduce(
    out: Path,
    quick: bool,
    progress: bool,
    harness: bool,
    workers: Optional[int],
    seed: int,
    timing_horizons: Optional[Sequence[int]],
    log: Callable[[str], None],
) -> Dict[str, Any]:
    from . import plots, report

    (out / "logs").mkdir(exist_ok=True)
    stages: Dict[str, float] = {}
    t_all = time.perf_counter()
    scenario = ScenarioSpec("short") if quick else ScenarioSpec("paper")

    t0 = time.perf_counter()
    cases = reproduce_cases(scenario)
    log(f"reproduce: {len(cases)} closed-loop runs on the {scenario.describe()}")
    logs = run_many(cases, workers=workers, progress=progress, desc="closed-loop runs")
    stages["runs_s"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    with ThreadPoolExecutor(max_workers=workers or default_workers()) as pool:  # zlib releases the GIL
        list(pool.map(lambda lg: lg.save(out / "logs" / f"{lg.name}.npz"), logs))
    stages["save_logs_s"] = time.perf_counter() - t0

    table = table3(logs)
    atomic.write_json(out / "table3.json", _plain(table))
    atomic.write_text(out / "table3.md", table3_markdown(table))
    main_runs = ["nominal_pd", "nominal_exfast"]

    t0 = time.perf_counter()
    log("reproduce: figures 5-12")
    by_name = {lg.name: lg for lg in logs}
    figures = plots.paper_figures([by_name[n] for n in main_runs], out, table=table)
    stages["figures_s"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    log("reproduce: computation time (Fig. 4)")
    timing = computation_time(out, quick, progress, timing_horizons)
    stages["timing_s"] = time.perf_counter() - t0
    if timing["source"] != "veloce_rt.timing.compare":
        log(f"reproduce: note: {timing['note']}")

    t0 = time.perf_counter()
    log("reproduce: the fair evaluation (tuned baselines, realistic robot, test set)")
    fair_entry = fair.reproduce_stage(out, quick, workers=workers or default_workers(), progress=progress)
    stages["fair_s"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    if harness:
        log("reproduce: real-time harness run")
        h = harness_run(out, quick)
    else:
        h = {"ran": False, "note": "no harness run: skipped on request (--no-harness)"}
        atomic.write_json(out / "harness.json", h)
    if h["note"]:
        log(f"reproduce: note: {h['note']}")
    stages["harness_s"] = time.perf_counter() - t0

    manifest = {
        "command": "reproduce",
        "quick": quick,
        "seed": seed,
        "created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "git_commit": _git_commit(),
        "machine": machine_info(),
        "scenario": scenario.to_dict(),
        "runs": [
            {
                "name": lg.name,
                "file": f"logs/{lg.name}.npz",
                "label": lg.label,
                "kind": lg.meta["controller"]["kind"],
                "variant": lg.meta.get("variant"),
                "metrics": lg.metrics,
                "wall_s": lg.meta["wall_s"],
            }
            for lg in logs
        ],
        "main_runs": main_runs,
        "figures": [p.name for p in figures] + ["fig4_timing.png"] + fair_entry["figures"],
        "fair": fair_entry,
        "timing": {"source": timing["source"], "note": timing["note"]},
        "harness": {"ran": h["ran"], "note": h["note"], **harness_summary(h.get("report"))},
        "stages": stages,
    }
    stages["total_s"] = time.perf_counter() - t_all
    report.write_report(out, manifest)
    stages["total_s"] = time.perf_counter() - t_all
    write_manifest(out, manifest)  # last: the directory is complete
    return manifest


def _read_json(path: Path, command: str) -> Any:
    try:
        return json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise ValueError(f"{command}: {path} is not valid JSON ({e}); the directory is corrupted: run the command again") from None


def load_logs(out_dir: Path, names: Optional[Iterable[str]] = None) -> List[RunLog]:
    """The logs of a result directory: the named ones (from the manifest) or every logs/*.npz."""
    if names is not None:
        return [RunLog.load(out_dir / "logs" / f"{n}.npz") for n in names]
    return [RunLog.load(p) for p in sorted((out_dir / "logs").glob("*.npz"))]


def redraw(out_dir: Any, log: Callable[[str], None] = print) -> List[Path]:
    """Re-draws every figure of a result directory from its saved logs and JSON (no run), then
    the report. Works on the output of reproduce, compare and simulate."""
    from . import plots, report

    out = Path(out_dir)
    manifest = check_complete(out, "plot")
    if not (out / "logs").is_dir() or not any((out / "logs").glob("*.npz")):
        raise ValueError(f"plot: {out} has no logs/*.npz (the output of veloce-rt reproduce, compare or simulate)")
    main = manifest.get("main_runs")
    logs = load_logs(out, main) if main else load_logs(out)
    table = _read_json(out / "table3.json", "plot") if (out / "table3.json").exists() else None
    figures = plots.paper_figures(logs, out, table=table)
    tj = out / "timing.json"
    if tj.exists():
        data = _read_json(tj, "plot")
        if str(data.get("source", "")).startswith("veloce_rt.experiments"):
            figures.append(plots.fig4_timing_fallback(data, out / "fig4_timing.png"))
        else:
            try:
                from . import timing

                redraw_timing = getattr(timing, "plot", None) or getattr(timing, "plot_timing", None)
            except ImportError:
                redraw_timing = None
            if redraw_timing is not None:
                redraw_timing(data, out / "fig4_timing.png")
                figures.append(out / "fig4_timing.png")
            else:
                figures.append(plots.fig4_timing_generic(data, out / "fig4_timing.png"))
    sweep_json = out / "sweep.json"
    if sweep_json.exists():
        from . import sweep

        figures += sweep.plot_results(_read_json(sweep_json, "plot"), out)
    if manifest.get("command") == "reproduce":
        report.write_report(out)
    log(f"plot: redrew {len(figures)} figures in {out}")
    return figures


# --- simulate / compare ------------------------------------------------------------------


def _unique_names(specs: Sequence[ControllerSpec]) -> List[str]:
    names: List[str] = []
    for s in specs:
        base = s.kind
        name, i = base, 2
        while name in names:
            name, i = f"{base}_{i}", i + 1
        names.append(name)
    return names


def comparison_rows(logs: Sequence[RunLog]) -> List[Dict[str, Any]]:
    """One row per run: RMSE figures, improvements over the first run, torque, timing."""
    return [controller_row(lg, logs[0]) | {"name": lg.name, "mean_iterations": lg.meta["mean_iterations"]} for lg in logs]


def comparison_markdown(rows: Sequence[Mapping[str, Any]], reference_label: str) -> str:
    lines = [
        f"| controller | RMSE_tra [mm] | RMSE_rot [deg] | RMSE_q [deg] | impr. tra | impr. rot | impr. q | max abs torque [N m] | median step [us] | p99 step [us] | mean iterations |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for i, r in enumerate(rows):
        imp = ["-"] * 3 if i == 0 else [_pct(r[f"improvement_{SHORT[k]}_pct"]) for k in METRICS]
        c = r.get("compute", {})
        lines.append(
            f"| {r['label']} | {_fmt(r['rmse_tra_mm'], 4)} | {_fmt(r['rmse_rot_deg'], 4)} | {_fmt(r['rmse_q_deg'], 4)} | "
            f"{imp[0]} | {imp[1]} | {imp[2]} | {_fmt(r['max_abs_torque'], 2)} | {_fmt(c.get('median_us'), 2)} | "
            f"{_fmt(c.get('p99_us'), 2)} | {_fmt(r['mean_iterations'], 2)} |"
        )
    if len(rows) > 1:
        lines.append("")
        lines.append(f"Improvements are over {reference_label}, (reference - other) / reference.")
    return "\n".join(lines) + "\n"


def compare(
    controllers: Sequence[ControllerSpec],
    plant: Optional[PlantSpec] = None,
    scenario: Optional[ScenarioSpec] = None,
    out_dir: Any = None,
    command: str = "compare",
    seed: int = 0,
    progress: bool = True,
    workers: Optional[int] = None,
    figures: bool = True,
    log: Callable[[str], None] = print,
    log_every: int = 1,
) -> Dict[str, Any]:
    """Runs the controllers side by side on one plant and scenario and prints the table; with
    out_dir, writes logs/*.npz, <command>.json, <command>.md, the figures and manifest.json
    (so ``veloce-rt plot out_dir`` redraws them). Returns {'rows', 'logs', 'markdown'}."""
    if not controllers:
        raise ValueError(f"{command}: no controller given")
    plant = plant or PlantSpec()
    scenario = scenario or ScenarioSpec()
    for c in controllers:  # a bad setting fails before anything is printed
        c.build()
    plant.build()
    scenario.build()
    out = prepare_out_dir(out_dir) if out_dir is not None else None  # a bad --out fails before the runs
    names = _unique_names(controllers)
    cases = [Case(n, c, plant, scenario, log_every=log_every) for n, c in zip(names, controllers)]
    log(f"{command}: {len(cases)} run(s) on the {scenario.describe()}; plant: {plant.describe()}")
    logs = run_many(cases, workers=workers, progress=progress, desc=command) if out is None else (
        _write_or_mark(out, lambda: run_many(cases, workers=workers, progress=progress, desc=command)))  # fmt: skip
    rows = comparison_rows(logs)
    md = comparison_markdown(rows, logs[0].label)
    log(md)
    for lg in logs:
        if lg.meta["error"]:
            log(f"{command}: warning: the run of {lg.label} stopped early: {lg.meta['error']}")
    if out is not None:
        _write_or_mark(out, lambda: _write_comparison(out, command, logs, rows, md, scenario, plant, seed, figures, log))
    return {"rows": rows, "logs": logs, "markdown": md}


def _write_comparison(
    out: Path,
    command: str,
    logs: Sequence[RunLog],
    rows: Sequence[Mapping[str, Any]],
    md: str,
    scenario: ScenarioSpec,
    plant: PlantSpec,
    seed: int,
    figures: bool,
    log: Callable[[str], None],
) -> None:
    from . import plots

    (out / "logs").mkdir(parents=True, exist_ok=True)
    for lg in logs:
        lg.save(out / "logs" / f"{lg.name}.npz")
    doc = {"scenario": scenario.to_dict(), "plant": plant.to_dict(), "seed": seed, "rows": rows}
    atomic.write_json(out / f"{command}.json", _plain(doc))
    atomic.write_text(out / f"{command}.md", f"# veloce-rt {command}\n\n{scenario.describe()}; plant: {plant.describe()}.\n\n{md}")
    paths = plots.paper_figures(logs, out) if figures else []
    write_manifest(
        out,
        {
            "command": command,
            "seed": seed,
            "created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
            "machine": machine_info(),
            "scenario": scenario.to_dict(),
            "runs": [{"name": lg.name, "file": f"logs/{lg.name}.npz", "label": lg.label, "metrics": lg.metrics} for lg in logs],
            "main_runs": [lg.name for lg in logs],
            "figures": [p.name for p in paths],
        },
    )
    log(f"{command}: wrote {out}/logs, {command}.json, {command}.md" + (f" and {len(paths)} figures" if paths else ""))
