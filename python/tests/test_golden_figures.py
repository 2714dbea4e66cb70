"""The figures a refactor must not move (issue 20's "behaviour unchanged"): Table III's runs, the
fair evaluation's tuned controllers on a realistic robot, and the solver's per-step statistics in
closed loop, against python/tests/data/golden_figures.json, recorded before the refactors.

The comparison is exact: the loops are deterministic, and a change that leaves the arithmetic as
it was leaves every bit as it was. A change that reorders the arithmetic (a shared factorization,
a different summation order) moves the last bits, and through the encoders' quantization a few
counts; such a change regenerates the file (``python python/tests/test_golden_figures.py
--write``) and says why in its commit, with the largest deviation this test printed.

Timings (``compute_*``) are not figures and are left out.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from veloce_rt import _core, tuning
from veloce_rt.config import ControllerSpec, PlantSpec, ScenarioSpec
from veloce_rt.fair import speed_scenario
from veloce_rt.reproduce import REPRODUCE_CONTROLLERS

GOLDEN = Path(__file__).resolve().parent / "data" / "golden_figures.json"

#: Table III's plants: the paper's comparison and the realistic robot.
TABLE_III_PLANTS = {"nominal": PlantSpec(), "realistic": PlantSpec(realistic=True, seed=0)}

#: The fair evaluation's tuned controllers, on one realistic robot of the speed series.
FAIR_KINDS = ("pd", "pd_ff", "exfast", "exfast_ff")
FAIR_CASES = {"pick_and_place_0.25": (0.25, False), "pick_and_place_0.15_scaled": (0.15, True)}
FAIR_SEED = 3

#: The solver's statistics in closed loop: per horizon, the first second of the paper scenario.
SOLVER_HORIZONS = (1, 5, 10)
SOLVER_DURATION_S = 1.0
#: The NLopt backends, on a few periods (each step is milliseconds).
NLOPT_KINDS = ("nlopt", "classical")
NLOPT_DURATION_S = 0.01


def _metrics(result: object) -> dict[str, float]:
    m = {k: float(v) for k, v in result.metrics().items() if not k.startswith("compute")}
    m["tripped"] = float(result.tripped)
    m["faulted"] = float(result.faulted)
    return m


def _run(controller: ControllerSpec, scenario: ScenarioSpec, plant: PlantSpec, duration: float | None = None) -> object:
    return _core.simulate(controller.build(), scenario.build(), plant=plant.build(),
                          duration=scenario.duration if duration is None else duration,
                          time_scaling=scenario.simulate_time_scaling())  # fmt: skip


def _solver_statistics(result: object) -> dict[str, float]:
    iterations = np.asarray(result.iterations, dtype=np.int64)
    status = np.asarray(result.status, dtype=np.int64)
    return {
        "iterations_sum": float(iterations.sum()),
        "iterations_max": float(iterations.max()),
        "iterations_p50": float(np.sort(iterations)[len(iterations) // 2]),
        "status_ok_steps": float(np.count_nonzero(status == 0)),
        "cost_sum": float(np.asarray(result.cost, dtype=np.float64).sum()),
        "tau_sum": float(np.asarray(result.tau, dtype=np.float64).sum()),
    }


def compute() -> dict[str, dict[str, float]]:
    figures: dict[str, dict[str, float]] = {}
    paper = ScenarioSpec("paper")
    for plant_name, plant in TABLE_III_PLANTS.items():
        for spec in REPRODUCE_CONTROLLERS:
            figures[f"table3/{plant_name}/{spec.kind}"] = _metrics(_run(spec, paper, plant))
    tuned = tuning.load_tuned()
    robot = tuning.realistic_plant(FAIR_SEED)
    for case, (move_time, scaled) in FAIR_CASES.items():
        for kind in FAIR_KINDS:
            figures[f"fair/{case}/{kind}"] = _metrics(_run(tuning.tuned_spec(kind, tuned), speed_scenario(move_time, scaled), robot))
    for horizon in SOLVER_HORIZONS:
        result = _run(ControllerSpec("exfast", {"horizon": horizon}), paper, PlantSpec(), SOLVER_DURATION_S)
        figures[f"solver/exfast/N_p={horizon}"] = _solver_statistics(result) | _metrics(result)
    for kind in NLOPT_KINDS:
        result = _run(ControllerSpec(kind), paper, PlantSpec(), NLOPT_DURATION_S)
        figures[f"solver/{kind}"] = _solver_statistics(result) | _metrics(result)
    return figures


def _same(a: float, b: float) -> bool:
    return a == b or (math.isnan(a) and math.isnan(b))


@pytest.fixture(scope="module")
def figures() -> dict[str, dict[str, float]]:
    return compute()


def test_every_recorded_figure_is_unchanged(figures: dict[str, dict[str, float]]) -> None:
    golden = json.loads(GOLDEN.read_text())
    assert sorted(figures) == sorted(golden), "the recorded runs differ from the computed ones"
    moved = []
    for run, expected in golden.items():
        got = figures[run]
        assert sorted(got) == sorted(expected), f"{run}: the figures' names changed"
        for name, value in expected.items():
            if not _same(got[name], value):
                moved.append((run, name, value, got[name], abs(got[name] - value) / max(abs(value), 1e-300)))
    for run, name, value, now, rel in moved:
        print(f"{run} {name}: recorded {value!r}, now {now!r} (relative {rel:.3g})")
    assert not moved, f"{len(moved)} figure(s) moved; the largest relative change is {max(m[4] for m in moved):.3g}"


def test_the_recorded_runs_are_the_experiments(figures: dict[str, dict[str, float]]) -> None:
    """The file is not vacuous: the runs went the distance, and the tuned controllers keep the
    ordering the fair verdict reports (docs/experiments.md)."""
    for plant_name in TABLE_III_PLANTS:
        pd, exfast = figures[f"table3/{plant_name}/pd"], figures[f"table3/{plant_name}/exfast"]
        assert pd["steps"] == exfast["steps"] > 100_000
        assert exfast["rmse_tra_mm"] < pd["rmse_tra_mm"]
    for kind in FAIR_KINDS:
        assert figures[f"fair/pick_and_place_0.15_scaled/{kind}"]["tripped"] == 0.0
    for horizon in SOLVER_HORIZONS:
        assert figures[f"solver/exfast/N_p={horizon}"]["iterations_sum"] > 0


if __name__ == "__main__":
    if sys.argv[1:] != ["--write"]:
        sys.exit("usage: python python/tests/test_golden_figures.py --write")
    GOLDEN.parent.mkdir(parents=True, exist_ok=True)
    GOLDEN.write_text(json.dumps(compute(), indent=1, sort_keys=True) + "\n")
    print(f"wrote {GOLDEN}")
