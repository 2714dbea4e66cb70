"""The ablation of the fair evaluation (docs/experiments.md, "What moves the error at speed"):
each effect of the realistic robot removed alone, and the deflection compensation switched,
for the tuned Ex-Fast NMPC-PD and the tuned PD + feedforward, by the fair evaluation's protocol
(its test robots, a fast pick-and-place cycle, true-state errors, paired per seed).

An effect removed from the plant bounds what a controller that models it could gain: a drive
model in the observer can at best do what removing the drive's delay and current loop from the
robot does. The rows are plant options on top of ``PlantOptions.realistic(seed)`` and controller
settings on top of the tuned ones.
"""

from __future__ import annotations

from collections.abc import Mapping
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

from . import atomic
from .config import ControllerSpec, PlantSpec
from .fair import TEST_SEED0, mean_ci, paired_improvement, speed_scenario
from .formatting import fmt_number
from .jsonable import plain
from .tuning import STRUCTURAL_MODE_HZ, case_metrics, load_tuned, tuned_spec

#: (name, plant options on the realistic robot, controller settings on the tuned ones)
VARIANTS: tuple[tuple[str, dict[str, Any], dict[str, Any]], ...] = (
    ("as tuned", {}, {}),
    ("compensation off", {}, {"structural_mode_hz": 0}),
    ("compensation on", {}, {"structural_mode_hz": STRUCTURAL_MODE_HZ}),
    # The estimator that knows the drive (docs/controllers.md, "The drive model"), with the
    # drive's datasheet values (the defaults): the observer predicts with the torque the drive
    # delivers; the NMPC (and the PD term) start where the robot will be when the torque
    # arrives, from the observer or from the encoders; the drive model and that start together.
    ("observer: drive model", {}, {"drive_model": True}),
    ("start carried over the delay", {}, {"compensate_delay": True}),
    ("start from the encoders, carried over the delay", {}, {"start_from_encoders": True, "compensate_delay": True}),
    ("drive model and start carried over the delay", {}, {"drive_model": True, "compensate_delay": True}),
    ("robot: no one-period delay", {"one_period_delay": False}, {}),
    ("robot: no current loop", {"torque_bandwidth_hz": 0.0}, {}),
    ("robot: rigid arms (no 80 Hz mode)", {"structural_mode_hz": 0.0}, {}),
    ("robot: exact lengths", {"length_tolerance": 0.0}, {}),
    ("robot: exact sensors", {"encoder_counts_per_rev": 0, "velocity": "exact", "velocity_filter_hz": 0.0}, {}),
)

#: The settings only the Ex-Fast NMPC-PD has (its observer's): their rows are its alone.
_OBSERVER_ONLY = frozenset({"drive_model", "start_from_encoders", "compensate_delay"})


def variants_of(kind: str) -> list[tuple[str, dict[str, Any], dict[str, Any]]]:
    """The variants that apply to `kind`: PD + feedforward has no observer to give a drive model."""
    return [v for v in VARIANTS if kind == "exfast" or not (_OBSERVER_ONLY & set(v[2]))]

#: The controllers of the ablation (keys of the tuned TOML).
KINDS = ("pd_ff", "exfast")

#: The figures of the table (SimResult.metrics() keys).
FIGURES = (("true_rmse_tra_mm", "RMSE_tra [mm]"), ("above_floor_rmse_tra_mm", "above the floor [mm]"),
           ("true_rmse_rot_deg", "RMSE_rot [deg]"), ("true_rmse_q_deg", "RMSE_q [deg]"))  # fmt: skip


def evaluate(tuned: Mapping[str, Any], move_time: float = 0.2, seeds: int = 5, workers: int = 2) -> dict[str, Any]:
    """Every variant for every kind on `seeds` test robots at `move_time` moves: the mean of each
    figure, and each variant's change against "as tuned", paired per seed (95 % CI)."""
    scenario = speed_scenario(move_time)
    seed_list = [TEST_SEED0 + i for i in range(int(seeds))]
    runs: dict[str, dict[str, list[dict[str, Any]]]] = {}
    with ThreadPoolExecutor(max_workers=max(1, int(workers))) as pool:
        jobs = {}
        for kind in KINDS:
            base = tuned_spec(kind, tuned)
            for name, plant_options, settings in variants_of(kind):
                spec = ControllerSpec(kind, {**base.settings, **settings})
                for s in seed_list:
                    plant = PlantSpec(realistic=True, seed=s, options=dict(plant_options))
                    jobs[(kind, name, s)] = pool.submit(case_metrics, spec, scenario, plant)
        for (kind, name, _), f in jobs.items():
            runs.setdefault(kind, {}).setdefault(name, []).append(f.result())
    rows: dict[str, dict[str, Any]] = {}
    for kind in KINDS:
        base_runs = runs[kind]["as tuned"]
        rows[kind] = {
            name: {
                "settings": dict(settings),
                "plant": dict(plant_options),
                **{k: mean_ci([m[k] for m in runs[kind][name] if not m["tripped"] and not m["faulted"]]) for k, _ in FIGURES},
                "change_pct": {k: paired_improvement(runs[kind][name], base_runs, k) for k, _ in FIGURES},
                "trips": sum(bool(m["tripped"]) for m in runs[kind][name]),
                "faults": sum(bool(m["faulted"]) for m in runs[kind][name]),  # runs whose controller faulted
            }
            for name, plant_options, settings in variants_of(kind)
        }
    return {"scenario": scenario.to_dict(), "move_time_s": move_time, "seeds": seed_list,
            "tuned_settings": {k: tuned_spec(k, tuned).settings for k in KINDS}, "rows": rows}  # fmt: skip


def markdown(table: Mapping[str, Any]) -> str:
    lines = [f"# Ablation: {table['scenario']['description']}, robots {table['seeds'][0]}-{table['seeds'][-1]}", ""]
    lines.append("Each row changes one thing against the tuned controller on the realistic robot (true-state errors, "
                 "mean over the robots; the change is the paired improvement over 'as tuned', 95 % CI; positive: "
                 "better). A robot effect removed bounds what a controller modelling it could gain.")  # fmt: skip
    for kind, rows in table["rows"].items():
        lines += ["", f"## {'PD + feedforward' if kind == 'pd_ff' else 'Ex-Fast NMPC-PD'} (tuned)", ""]
        lines.append("| variant | " + " | ".join(lbl for _, lbl in FIGURES) + " | change of RMSE_tra above the floor | trips | faults |")
        lines.append("|---|" + "---:|" * (len(FIGURES) + 3))
        for name, r in rows.items():
            ch = r["change_pct"]["above_floor_rmse_tra_mm"]
            change = "n/a" if ch["mean"] is None else (f"{ch['mean']:.1f} %" + ("" if ch["lo"] is None else f" [{ch['lo']:.1f}, {ch['hi']:.1f}]"))
            cells = [fmt_number(r[k]["mean"], 4, style="g") for k, _ in FIGURES]
            lines.append(f"| {name} | " + " | ".join(cells) + f" | {change} | {r['trips']} | {r.get('faults', 0)} |")
    return "\n".join(lines) + "\n"


def write(out_dir: Any, table: Mapping[str, Any]) -> list[str]:
    out = Path(out_dir)
    atomic.write_json(out / "ablation.json", plain(table))
    atomic.write_text(out / "ablation.md", markdown(table))
    return ["ablation.json", "ablation.md"]


def reproduce_stage(out_dir: Any, quick: bool, workers: int = 2) -> dict[str, Any]:
    """The ablation inside ``veloce-rt reproduce`` (one robot with --quick, else five), written
    to ``out_dir``; returns the manifest's entry."""
    table = evaluate(load_tuned(), seeds=1 if quick else 5, workers=workers)
    files = write(out_dir, table)
    faults = sum(int(r.get("faults", 0)) for rows in table["rows"].values() for r in rows.values())
    return {"files": files, "quick": quick, "faults": faults}
