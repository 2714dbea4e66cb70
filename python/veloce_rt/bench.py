"""``veloce-rt bench``: per-step computation times of PD and Ex-Fast NMPC-PD at several N_p,
from the controllers' own timing inside closed-loop runs (median, p99, max).

A quick look, not a measurement of record: the C++ Google Benchmark binaries (cpp/bench) and
the real-time harness (docs/harness.md) are that.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from .config import ControllerSpec, PlantSpec, ScenarioSpec
from .machine import machine_info
from .runs import METRICS, Case, run_many


def bench(
    horizons: Sequence[int] = (1, 5, 10, 20),
    scenario: ScenarioSpec | None = None,
    plant: PlantSpec | None = None,
    settings: Mapping[str, Any] | None = None,
    progress: bool = True,
    workers: int = 1,
) -> dict[str, Any]:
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
                "fault_steps": int(log.meta.get("fault_steps", 0)),  # a faulted run times the safe path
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
    """The rows of bench as a Markdown table."""
    lines = [
        "| controller | N_p | median [us] | p99 [us] | max [us] | mean iterations | RMSE_tra [mm] | faults |",
        "|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in b["rows"]:
        lines.append(
            f"| {r['controller']} | {r['horizon'] or '-'} | {r['median_us']:.2f} | {r['p99_us']:.2f} | {r['max_us']:.2f} | "
            f"{r['mean_iterations']:.2f} | {r['rmse_tra_mm']:.4f} | {r.get('fault_steps', 0)} |"
        )
    return "\n".join(lines) + "\n"


