"""The fair evaluation: tuned baselines on the realistic robot, on a test set they were not
tuned on, with confidence intervals over plant seeds (docs/experiments.md).

The controllers are the paper's two with Table II's settings and the three kinds tuned by
``veloce_rt.tuning`` (same budget, same tuning set, same selection), read from the tuned TOML.
The test set:

- ``monte_carlo``: the paper's scenario on ``mc_seeds`` realistic robots (model error, actuator
  dynamics, Stribeck friction, the arm's structural mode, each drawn from its seed);
- ``speed``: pick-and-place cycles at decreasing move times, up to and past the 8 N m limit,
  on ``speed_seeds`` robots; each speed's peak acceleration is reported in g;
- ``contour``: a continuous contour built from sampled points (``Trajectory.from_samples``);
- ``time_scaling``: the pick-and-place cycles that trip every controller (0.15 s and faster),
  run again with the time-scaling governor on (docs/time_scaling.md): trips, the path error,
  the time lost and the cycle time against the time-optimal bound, beside the runs without it.

Seeds start at ``TEST_SEED0`` (the tuning set uses 1 and 2). Every improvement is the
candidate's (the tuned Ex-Fast NMPC-PD) against one baseline, paired per seed, with a 95 %
Student-t confidence interval over the seeds.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from . import _core, atomic, plots
from .config import ControllerSpec, ScenarioSpec
from .formatting import fmt_number
from .jsonable import plain
from .runs import METRIC_LABELS, METRICS, TRUE_METRICS, build_all, improvement_pct
from .tuning import SERIES, case_metrics, load_tuned, realistic_plant, tuned_solver_settings, tuned_spec

TEST_SEED0 = 100

#: The candidates (keys of ``controllers()``): the paper's law, tuned, and the extension with
#: the reference feedforward (docs/controllers.md), tuned the same way; each is measured
#: against every baseline and has its own verdict.
CANDIDATES = ("exfast_tuned", "exfast_ff_tuned")
BASELINES = ("pd_tuned", "pd_ff_tuned", "pd", "exfast", "pd_any", "pd_ff_any")

#: The floor of a run and its error above it (SimResult.metrics(), accumulated in C++): the
#: floor is X_d - FK_true(q_d), where the true robot is with its arms exactly at the joint
#: reference (its length error, which no controller on the nominal kinematics can see); above
#: it is FK_true(q_d) - X_true, what a controller can change (docs/experiments.md, "The floor").
FLOOR_METRICS = (
    ("floor_rmse_tra_mm", "floor RMSE_tra [mm]"),
    ("above_floor_rmse_tra_mm", "RMSE_tra above the floor [mm]"),
    ("floor_rmse_rot_deg", "floor RMSE_rot [deg]"),
    ("above_floor_rmse_rot_deg", "RMSE_rot above the floor [deg]"),
)
#: Metrics of the tables, with their labels (SimResult.metrics() keys): the true-state criteria
#: under Table III's labels, then the others, then the floor.
TABLE_METRICS = (
    *((true, METRIC_LABELS[k]) for true, k in zip(TRUE_METRICS, METRICS)),
    ("rmse_tra_mm", f"measured {METRIC_LABELS['rmse_tra_mm']}"),
    ("max_err_tra_mm", "max e_tra [mm]"),
    ("max_err_q_deg", "max e_q [deg]"),
    ("chatter_rms_nm", "chatter [N m]"),
    ("torque_tv_nm_per_s", "TV [N m/s]"),
    ("saturation_share", "saturated [%]"),
    ("energy_mech_j", "E_mech [J]"),
    ("energy_elec_j", "E_elec [J]"),
    *FLOOR_METRICS,
)
#: The figures an improvement is computed for (true state: the primary figures; then the
#: translation and rotation above the floor: what a controller can change).
IMPROVEMENT_METRICS = (*TRUE_METRICS, "above_floor_rmse_tra_mm", "above_floor_rmse_rot_deg")

#: The common chatter budget below the protocol's where both kinds are compared too: where a
#: drive engineer would want the torque [N m RMS of the change per period].
LOW_CHATTER_NM = 0.25

#: Pairs compared at equal chatter (candidate, baseline): the tuned Ex-Fast NMPC-PD against
#: PD + feedforward selected at the Ex-Fast's own chatter, and both at LOW_CHATTER_NM.
EQUAL_CHATTER_PAIRS = (("exfast_tuned", "pd_ff_eq"), ("exfast_low", "pd_ff_low"))

#: Goals per speed: from this peak acceleration up [g], the larger one. 1.85: the 0.25 s
#: cycle's 1.88 g counts as the "1.9 g" the goals name.
SPEED_GOAL_FROM_G = 1.85
SPEED_GOALS = {"low": 10.0, "high": 30.0}

#: The goals for the candidate: >= 30 % over the tuned PD and >= 10 % over the tuned PD+FF on
#: VERDICT_METRICS, at equal or lower chatter, and no extra trips.
GOALS = {"pd_tuned": 30.0, "pd_ff_tuned": 10.0}
#: What the goals are judged on: the translation above the floor (what a controller can change;
#: the total includes the robot's length error, "The floor" in docs/experiments.md) and the joints.
VERDICT_METRICS = ("above_floor_rmse_tra_mm", "true_rmse_q_deg")


@dataclass(frozen=True)
class TestSet:
    mc_seeds: int = 30
    mc_scenario: ScenarioSpec = field(default_factory=lambda: ScenarioSpec("paper"))
    speed_move_times: tuple[float, ...] = (0.5, 0.35, 0.25, 0.2, 0.15)
    speed_seeds: int = 5
    contour_seeds: int = 5
    #: The series with the drives' real torque (tuning.SERIES["40nm"], its own tuned file):
    #: 5.2, 8.2 and 11.8 g, on the speed_seeds robots.
    fast_move_times: tuple[float, ...] = (0.15, 0.12, 0.1)
    #: The cycles past the torque limit, run with and without the time-scaling governor.
    time_scaled_move_times: tuple[float, ...] = (0.15, 0.12)

    @staticmethod
    def quick() -> TestSet:
        return TestSet(mc_seeds=3, mc_scenario=ScenarioSpec("short"), speed_move_times=(0.4, 0.2), speed_seeds=2, contour_seeds=2,
                       fast_move_times=(0.12,), time_scaled_move_times=(0.12,))  # fmt: skip


#: What the governor must achieve on the cycles past the limit (issue 19's goals): no trip, the
#: path error's RMS at most this [mm], and the cycle at most this much longer than the
#: time-optimal bound of the same path, model and torque limit [%].
TIME_SCALING_GOALS = {"path_rmse_tra_mm": 0.5, "over_bound_pct": 15.0}


def at_chatter(tuned: Mapping[str, Any], kind: str, budget_nm: float, label: str) -> ControllerSpec | None:
    """The kind's tuning trial of lowest score within chatter budget_nm, from its Pareto front
    (the protocol's selection with that budget, over the same trials); None when no trial of
    the front is that smooth."""
    front = tuned[kind]["front"]
    within = [(sc, st) for sc, ch, st in zip(front["score"], front["chatter_nm"], front["settings"]) if ch <= budget_nm]
    if not within:
        return None
    return ControllerSpec(kind, {**tuned_solver_settings(kind, tuned), **min(within, key=lambda x: x[0])[1]}, label=label)


def controllers(tuned: Mapping[str, Any]) -> dict[str, ControllerSpec]:
    """Table II's PD and Ex-Fast, the tuned PD, PD+FF and Ex-Fast, and the points of equal
    chatter (EQUAL_CHATTER_PAIRS) where the fronts have them."""
    equal = {
        "pd_ff_eq": at_chatter(tuned, "pd_ff", tuned["exfast"]["chatter_nm"], "PD + feedforward (tuned, at Ex-Fast's chatter)"),
        "pd_ff_low": at_chatter(tuned, "pd_ff", LOW_CHATTER_NM, f"PD + feedforward (tuned, chatter <= {LOW_CHATTER_NM:g} N m)"),
        "exfast_low": at_chatter(tuned, "exfast", LOW_CHATTER_NM, f"Ex-Fast NMPC-PD (tuned, chatter <= {LOW_CHATTER_NM:g} N m)"),
    }
    return {
        "pd": ControllerSpec("pd", label="Standard PD (Table II)"),
        "exfast": ControllerSpec("exfast", label="Ex-Fast NMPC-PD (Table II)"),
        "pd_tuned": tuned_spec("pd", tuned),
        "pd_ff_tuned": tuned_spec("pd_ff", tuned),
        "exfast_tuned": tuned_spec("exfast", tuned),
        "exfast_ff_tuned": tuned_spec("exfast_ff", tuned),
        "pd_any": tuned_spec("pd", tuned, unconstrained=True),
        "pd_ff_any": tuned_spec("pd_ff", tuned, unconstrained=True),
        **{k: v for k, v in equal.items() if v is not None},
    }


#: Dwell of the test set's pick-and-place cycles [s].
SPEED_DWELL = 0.1


def speed_scenario(move_time: float, time_scaling: bool | dict[str, Any] = False) -> ScenarioSpec:
    """One pick-and-place cycle (six moves, each followed by SPEED_DWELL) at this move time;
    with time_scaling, the governor on (the controller's torque limit, its default margin)."""
    return ScenarioSpec("pick_and_place", move_time=float(move_time), dwell=SPEED_DWELL, duration=6 * (float(move_time) + SPEED_DWELL),
                        time_scaling=time_scaling)  # fmt: skip


def contour_scenario() -> ScenarioSpec:
    return ScenarioSpec("contour")


def mean_ci(values: Sequence[float]) -> dict[str, float | None]:
    """Mean and the 95 % Student-t interval of the mean (None for fewer than two values)."""
    from scipy import stats

    v = np.asarray([x for x in values if x is not None and math.isfinite(x)], dtype=float)
    if v.size == 0:
        return {"mean": None, "lo": None, "hi": None, "n": 0}
    m = float(v.mean())
    if v.size < 2:
        return {"mean": m, "lo": None, "hi": None, "n": int(v.size)}
    half = float(stats.t.ppf(0.975, v.size - 1) * v.std(ddof=1) / math.sqrt(v.size))
    return {"mean": m, "lo": m - half, "hi": m + half, "n": int(v.size)}


def _failed(m: Mapping[str, Any]) -> bool:
    """A run that tripped, or whose controller faulted (zero torque from then on): its figures
    are not the controller's, so it is counted (trips, faults) and left out of the means."""
    return bool(m["tripped"]) or bool(m.get("faulted", False))


def paired_improvement(candidate: Sequence[Mapping[str, Any]], baseline: Sequence[Mapping[str, Any]], metric: str) -> dict[str, Any]:
    """``improvement_pct(baseline, candidate)`` per seed, over the seeds where neither tripped
    nor faulted (and the improvement is defined: mean_ci leaves out NaN)."""
    return mean_ci([improvement_pct(b[metric], c[metric]) for c, b in zip(candidate, baseline) if not _failed(c) and not _failed(b)])


def summarize(runs: Mapping[str, Sequence[Mapping[str, Any]]]) -> dict[str, Any]:
    """Per controller: mean and CI of every metric (runs that neither tripped nor faulted), its
    trips and faults; the candidate's paired improvements over each baseline."""
    out: dict[str, Any] = {"controllers": {}, "improvement_pct": {}}
    for name, ms in runs.items():
        ok = [m for m in ms if not _failed(m)]
        out["controllers"][name] = {
            "runs": len(ms),
            "trips": sum(bool(m["tripped"]) for m in ms),
            "faults": sum(bool(m.get("faulted", 0.0)) for m in ms),  # runs whose controller faulted
            **{k: mean_ci([m[k] for m in ok]) for k, _ in TABLE_METRICS},
        }
    for cand in CANDIDATES:
        if cand not in runs:
            continue
        imps = out["improvement_pct"][cand] = {}
        for b in BASELINES:
            if b in runs:
                imps[b] = {k: paired_improvement(runs[cand], runs[b], k) for k in IMPROVEMENT_METRICS}
                imps[b]["extra_trips"] = sum(bool(c["tripped"]) and not bool(x["tripped"]) for c, x in zip(runs[cand], runs[b]))
    out["equal_chatter"] = {}
    for cand, b in EQUAL_CHATTER_PAIRS:
        if cand in runs and b in runs:
            pair = {k: paired_improvement(runs[cand], runs[b], k) for k in IMPROVEMENT_METRICS}
            pair["extra_trips"] = sum(bool(c["tripped"]) and not bool(x["tripped"]) for c, x in zip(runs[cand], runs[b]))
            out["equal_chatter"][f"{cand}:{b}"] = pair
    return out


def _run_group(
    specs: Mapping[str, ControllerSpec], scenario: ScenarioSpec, seeds: Sequence[int], pool: ThreadPoolExecutor, tick: Callable[[], None]
) -> dict[str, list[dict[str, Any]]]:
    jobs = {(name, s): pool.submit(case_metrics, spec, scenario, realistic_plant(s)) for name, spec in specs.items() for s in seeds}
    out: dict[str, list[dict[str, Any]]] = {name: [] for name in specs}
    for (name, s), f in jobs.items():
        m = f.result()
        m["seed"] = s
        out[name].append(m)
        tick()
    return out


def _speed_case(
    specs: Mapping[str, ControllerSpec], move_time: float, seeds: Sequence[int], pool: ThreadPoolExecutor, tick: Callable[[], None],
    time_scaling: bool = False,
) -> dict[str, Any]:
    """One pick-and-place speed of a series: its runs, their summary and the cycle's peak g."""
    sc = speed_scenario(move_time, time_scaling)
    runs = _run_group(specs, sc, seeds, pool, tick)
    return {"move_time_s": move_time, "peak_acceleration_g": float(_core.peak_acceleration_g(sc.build())),
            "scenario": sc.to_dict(), "runs": runs, "summary": summarize(runs)}  # fmt: skip


#: The controllers of the series with the drives' real torque (keys of controllers()).
FAST_SERIES_CONTROLLERS = ("pd_tuned", "pd_ff_tuned", *CANDIDATES, "pd_ff_eq")


def time_scaling_summary(plain_case: Mapping[str, Any], scaled_case: Mapping[str, Any]) -> dict[str, Any]:
    """Per controller, the runs of one cycle without and with the governor: trips and faults
    of both; with it the path error, the time lost, min s' and the share of slowed periods,
    the cycle time against the time-optimal bound, and whether TIME_SCALING_GOALS are met."""
    out: dict[str, Any] = {}
    for name, runs in scaled_case["runs"].items():
        ok = [m for m in runs if not _failed(m)]
        cycle = [m["nominal_duration_s"] + m["time_lost_s"] for m in ok]
        over = [100.0 * (c / m["time_optimal_duration_s"] - 1.0) for c, m in zip(cycle, ok)]
        row = {
            "runs": len(runs),
            "trips_without": sum(bool(m["tripped"]) for m in plain_case["runs"][name]),
            "trips": sum(bool(m["tripped"]) for m in runs),
            "faults": sum(bool(m.get("faulted", 0.0)) for m in runs),
            "path_rmse_tra_mm": mean_ci([m["path_rmse_tra_mm"] for m in ok]),
            "path_max_tra_mm": max((m["path_max_tra_mm"] for m in ok), default=None),
            "true_rmse_tra_mm": mean_ci([m["true_rmse_tra_mm"] for m in ok]),
            "chatter_rms_nm": mean_ci([m["chatter_rms_nm"] for m in ok]),
            "time_lost_s": mean_ci([m["time_lost_s"] for m in ok]),
            "cycle_s": mean_ci(cycle),
            "over_bound_pct": mean_ci(over),
            "min_path_speed": min((m["min_path_speed"] for m in ok), default=None),
            "slowed_share": mean_ci([m["slowed_share"] for m in ok]),
        }
        worst_path = max((m["path_rmse_tra_mm"] for m in ok), default=math.inf)
        row["met"] = bool(row["trips"] == 0 and row["faults"] == 0 and ok and worst_path <= TIME_SCALING_GOALS["path_rmse_tra_mm"]
                          and max(over) <= TIME_SCALING_GOALS["over_bound_pct"])  # fmt: skip
        out[name] = row
    first = next(iter(scaled_case["runs"].values()))
    bound = [m["time_optimal_duration_s"] for m in first if "time_optimal_duration_s" in m]
    return {"controllers": out, "nominal_duration_s": first[0].get("nominal_duration_s") if first else None,
            "time_optimal_duration_s": bound[0] if bound else None}  # fmt: skip


def evaluate(
    tuned: Mapping[str, Any] | None = None,
    test: TestSet | None = None,
    workers: int = 2,
    progress: bool = True,
    tuned_fast: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """Runs the test set (module docstring) and returns the fair table as a plain dict.
    tuned_fast: the tuned file of the series with the drives' real torque (default: the
    package's tuned_40nm.toml)."""
    tuned = tuned if tuned is not None else load_tuned()
    tuned_fast = tuned_fast if tuned_fast is not None else load_tuned(SERIES["40nm"].toml)
    test = test or TestSet()
    specs = controllers(tuned)
    all_fast = controllers(tuned_fast)
    fast_specs = {k: all_fast[k] for k in FAST_SERIES_CONTROLLERS if k in all_fast}
    build_all([*specs.values(), *fast_specs.values()])  # a bad tuned setting fails here, before any run
    mc_seeds = [TEST_SEED0 + i for i in range(test.mc_seeds)]
    speed_seeds = [TEST_SEED0 + i for i in range(test.speed_seeds)]
    contour_seeds = [TEST_SEED0 + i for i in range(test.contour_seeds)]
    speed_specs = {k: specs[k] for k in ("pd_tuned", "pd_ff_tuned", "pd_ff_any", *CANDIDATES, "pd_ff_eq", "pd_ff_low", "exfast_low")
                   if k in specs}  # fmt: skip
    total = len(specs) * len(mc_seeds) + len(test.speed_move_times) * len(speed_specs) * len(speed_seeds)
    total += len(speed_specs) * len(contour_seeds) + len(test.fast_move_times) * len(fast_specs) * len(speed_seeds)
    unscaled = [mt for mt in test.time_scaled_move_times if mt not in test.speed_move_times]
    total += (len(test.time_scaled_move_times) + len(unscaled)) * len(speed_specs) * len(speed_seeds)
    from tqdm.auto import tqdm  # lazily: tqdm.auto pulls in asyncio and ssl (6 MB) at import

    bar = tqdm(total=total, desc="fair evaluation", unit="run", disable=not progress or None)
    try:
        with ThreadPoolExecutor(max_workers=max(1, int(workers))) as pool:
            mc = _run_group(specs, test.mc_scenario, mc_seeds, pool, lambda: bar.update(1))
            speeds = [_speed_case(speed_specs, mt, speed_seeds, pool, lambda: bar.update(1)) for mt in test.speed_move_times]
            fast = [_speed_case(fast_specs, mt, speed_seeds, pool, lambda: bar.update(1)) for mt in test.fast_move_times]
            sc = contour_scenario()
            contour_runs = _run_group(speed_specs, sc, contour_seeds, pool, lambda: bar.update(1))
            without = {sp["move_time_s"]: sp for sp in speeds}
            without.update({mt: _speed_case(speed_specs, mt, speed_seeds, pool, lambda: bar.update(1)) for mt in unscaled})
            scaled = []
            for mt in test.time_scaled_move_times:
                case = _speed_case(speed_specs, mt, speed_seeds, pool, lambda: bar.update(1), time_scaling=True)
                case["without"] = {k: v for k, v in without[mt].items() if k != "runs"}
                case["time_scaling"] = time_scaling_summary(without[mt], case)
                scaled.append(case)
    finally:
        bar.close()
    mc_summary = summarize(mc)
    return {
        "title": "Fair Table III: tuned baselines, realistic robot, true-state errors, 95 % confidence intervals",
        "protocol": dict(tuned.get("protocol", {})),
        "labels": {k: s.display_label for k, s in specs.items()},
        "settings": {k: s.settings for k, s in specs.items()},
        "candidates": list(CANDIDATES),
        "goals": GOALS,
        "monte_carlo": {"scenario": test.mc_scenario.to_dict(), "seeds": mc_seeds, "runs": mc, "summary": mc_summary},
        "speed": speeds,
        "contour": {"scenario": sc.to_dict(), "seeds": contour_seeds, "runs": contour_runs, "summary": summarize(contour_runs)},
        "verdict": verdict(mc_summary, [*speeds, *fast]),
        "speed_verdict": speed_verdict(speeds),
        "time_scaling": {"goals": TIME_SCALING_GOALS, "labels": {k: specs[k].display_label for k in speed_specs}, "speed": scaled},
        "fast_series": {
            "description": SERIES["40nm"].description,
            "torque_limit_nm": SERIES["40nm"].torque_limit_nm,
            "protocol": dict(tuned_fast.get("protocol", {})),
            "labels": {k: s.display_label for k, s in fast_specs.items()},
            "settings": {k: s.settings for k, s in fast_specs.items()},
            "speed": fast,
            "speed_verdict": speed_verdict(fast),
        },
    }


def verdict(mc: Mapping[str, Any], speeds: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """The goals checked on the Monte Carlo, per candidate: each improvement's lower CI bound
    against its goal, the chatter condition, and trips anywhere in the test set."""
    out: dict[str, Any] = {}
    for cand in CANDIDATES:
        imps = mc["improvement_pct"].get(cand)
        if imps is None:
            continue
        c = mc["controllers"][cand]
        v: dict[str, Any] = {}
        for b, goal in GOALS.items():
            if b not in imps:
                continue
            base = mc["controllers"][b]
            chatter_ok = (c["chatter_rms_nm"]["mean"] or math.inf) <= (base["chatter_rms_nm"]["mean"] or 0.0)
            rows = {}
            for k in VERDICT_METRICS:
                imp = imps[b][k]
                lo = imp["lo"] if imp["lo"] is not None else imp["mean"]
                rows[k] = {"goal_pct": goal, "mean_pct": imp["mean"], "ci_lo_pct": imp["lo"], "met": lo is not None and lo >= goal}
            v[b] = {**rows, "chatter_not_higher": bool(chatter_ok), "met": bool(chatter_ok and all(r["met"] for r in rows.values()))}
        extra = sum(imps[b]["extra_trips"] for b in imps)
        for sp in speeds:
            extra += sum(x["extra_trips"] for x in sp["summary"]["improvement_pct"].get(cand, {}).values())
        v["no_extra_trips"] = extra == 0
        out[cand] = v
    return out


def speed_verdict(speeds: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Per speed, the tuned Ex-Fast NMPC-PD against the tuned PD + feedforward, at the protocol's
    budget and at equal chatter: the improvement on RMSE_q and on RMSE_tra above the floor
    against SPEED_GOALS (met: the CI's low end reaches the goal), and 'not worse': the CI's
    high end is not below zero on any primary figure (RMSE_tra, RMSE_rot, RMSE_q)."""
    out = []
    for sp in speeds:
        goal = SPEED_GOALS["high"] if sp["peak_acceleration_g"] >= SPEED_GOAL_FROM_G else SPEED_GOALS["low"]
        summary = sp["summary"]
        pairs = {"pd_ff_tuned": summary["improvement_pct"].get("exfast_tuned", {}).get("pd_ff_tuned")}
        pairs["pd_ff_eq"] = summary["equal_chatter"].get("exfast_tuned:pd_ff_eq")
        row: dict[str, Any] = {"move_time_s": sp["move_time_s"], "peak_acceleration_g": sp["peak_acceleration_g"], "goal_pct": goal}
        for b, imp in pairs.items():
            if imp is None:
                continue
            figures = {}
            for k in ("above_floor_rmse_tra_mm", "true_rmse_q_deg"):
                lo = imp[k]["lo"] if imp[k]["lo"] is not None else imp[k]["mean"]
                figures[k] = {"mean_pct": imp[k]["mean"], "ci_lo_pct": imp[k]["lo"], "met": lo is not None and lo >= goal}
            his = [imp[k]["hi"] if imp[k]["hi"] is not None else imp[k]["mean"] for k in TRUE_METRICS]
            not_worse = all(h is not None and h >= 0.0 for h in his)
            row[b] = {**figures, "not_worse": not_worse, "extra_trips": imp["extra_trips"],
                      "met": all(f["met"] for f in figures.values()) and imp["extra_trips"] == 0}  # fmt: skip
        out.append(row)
    return out


# --- Markdown --------------------------------------------------------------------------


def _f(x: Any, d: int = 4) -> str:
    return fmt_number(x, d, style="g")


def _ci(c: Mapping[str, Any], d: int = 3, scale: float = 1.0) -> str:
    if c.get("mean") is None:
        return "n/a"
    if c.get("lo") is None:
        return _f(c["mean"] * scale, d)
    return f"{_f(c['mean'] * scale, d)} [{_f(c['lo'] * scale, d)}, {_f(c['hi'] * scale, d)}]"


def _pct_ci(c: Mapping[str, Any]) -> str:
    if c.get("mean") is None:
        return "n/a"
    if c.get("lo") is None:
        return f"{c['mean']:.1f} %"
    return f"{c['mean']:.1f} % [{c['lo']:.1f}, {c['hi']:.1f}]"


def markdown(table: Mapping[str, Any]) -> str:
    labels = table["labels"]
    mc = table["monte_carlo"]
    lines = [f"# {table['title']}", ""]
    lines.append(
        f"Test set: {mc['scenario']['description']} on {len(mc['seeds'])} realistic robots (plant seeds "
        f"{mc['seeds'][0]}-{mc['seeds'][-1]}; the tuning used seeds {table['protocol'].get('tuning_plant_seeds', '?')} and "
        "other motions). Errors are desired - true state. Each cell: mean over seeds [95 % CI of the mean]; "
        "runs that tripped or whose controller faulted are left out of the means and counted under trips and faults."
    )
    lines += ["", f"## Monte Carlo over model error: {mc['scenario']['description']}", ""]
    head = "| Controller | " + " | ".join(lbl for _, lbl in TABLE_METRICS) + " | trips | faults |"
    lines += [head, "|---|" + "---:|" * (len(TABLE_METRICS) + 2)]
    for name, c in mc["summary"]["controllers"].items():
        cells = [_ci(c[k], scale=100.0 if k == "saturation_share" else 1.0) for k, _ in TABLE_METRICS]
        lines.append(f"| {labels[name]} | " + " | ".join(cells) + f" | {c['trips']}/{c['runs']} | {c.get('faults', 0)}/{c['runs']} |")
    for cand, imps in mc["summary"]["improvement_pct"].items():
        lines += ["", f"Improvement of {labels[cand]} (paired per seed, 95 % CI):", ""]
        lines += ["| over | RMSE_tra | RMSE_tra above the floor | RMSE_rot | RMSE_q | goal (tra above the floor, q) | met |",
                  "|---|---:|---:|---:|---:|---:|---|"]  # fmt: skip
        for b, imp in imps.items():
            goal = GOALS.get(b)
            met = "-" if goal is None else ("yes" if table["verdict"][cand].get(b, {}).get("met") else "no")
            lines.append(
                f"| {labels[b]} | {_pct_ci(imp['true_rmse_tra_mm'])} | {_pct_ci(imp['above_floor_rmse_tra_mm'])} | {_pct_ci(imp['true_rmse_rot_deg'])} | "
                f"{_pct_ci(imp['true_rmse_q_deg'])} | {'-' if goal is None else f'>= {goal:g} %'} | {met} |"
            )
    lines += _floor_lines(table)
    lines += _equal_chatter_lines(table)
    lines += _speed_lines(table)
    ct = table["contour"]
    lines += ["", f"## Contour: {ct['scenario']['description']}", ""]
    lines += ["| Controller | RMSE_tra [mm] | RMSE_rot [deg] | RMSE_q [deg] | chatter [N m] | trips | faults |",
              "|---|---:|---:|---:|---:|---:|---:|"]  # fmt: skip
    for name, c in ct["summary"]["controllers"].items():
        lines.append(f"| {labels[name]} | {_ci(c['true_rmse_tra_mm'])} | {_ci(c['true_rmse_rot_deg'])} | {_ci(c['true_rmse_q_deg'])} | "
                     f"{_ci(c['chatter_rms_nm'])} | {c['trips']}/{c['runs']} | {c.get('faults', 0)}/{c['runs']} |")  # fmt: skip
    lines += ["", "## Verdict (goals of the fair evaluation, on the Monte Carlo)", ""]
    for cand, v in table["verdict"].items():
        for b in GOALS:
            if b in v:
                r = v[b]
                lines.append(
                    f"- {labels[cand]} over {labels[b]}: RMSE_tra above the floor {_f(r['above_floor_rmse_tra_mm']['mean_pct'], 3)} % (CI low "
                    f"{_f(r['above_floor_rmse_tra_mm']['ci_lo_pct'], 3)} %), RMSE_q {_f(r['true_rmse_q_deg']['mean_pct'], 3)} % (CI low "
                    f"{_f(r['true_rmse_q_deg']['ci_lo_pct'], 3)} %), goal >= {GOALS[b]:g} % on the CI's low end; chatter not "
                    f"higher: {'yes' if r['chatter_not_higher'] else 'no'}; **{'met' if r['met'] else 'not met'}**"
                )
        lines.append(f"- {labels[cand]} never trips where a baseline does not: **{'yes' if v.get('no_extra_trips') else 'no'}**")
    lines += _speed_verdict_lines(table)
    lines += _time_scaling_lines(table)
    lines += _fast_series_lines(table)
    lines += ["", "Settings of the tuned controllers (veloce_rt/tuned.toml, protocol in docs/experiments.md):", ""]
    for name in ("pd_tuned", "pd_ff_tuned", "exfast_tuned", "exfast_ff_tuned"):
        s = table["settings"][name]
        lines.append(f"- {labels[name]}: " + ", ".join(f"{k} = {_f(v[0] if isinstance(v, list) else v, 4)}" for k, v in s.items()))
    return "\n".join(lines) + "\n"


def _speed_lines(table: Mapping[str, Any]) -> list[str]:
    """The speed table: per move time, each controller's RMSE_tra, chatter, trips and faults."""
    labels = table["labels"]
    lines = ["", "## Speed: pick-and-place cycles, up to and past the torque limit", ""]
    names = list(table["speed"][0]["summary"]["controllers"]) if table["speed"] else []
    lines.append("| move time [s] | peak acc. [g] | " + " | ".join(f"{labels[n]}: RMSE_tra [mm] / chatter [N m] / trips / faults" for n in names)
                 + " | impr. over tuned PD | impr. over tuned PD+FF |")  # fmt: skip
    lines.append("|---:|---:|" + "---:|" * len(names) + "---:|---:|")
    first = CANDIDATES[-1]
    for sp in table["speed"]:
        cs = sp["summary"]["controllers"]
        cells = [f"{_f(cs[n]['true_rmse_tra_mm']['mean'])} / {_f(cs[n]['chatter_rms_nm']['mean'], 3)} / {cs[n]['trips']} / "
                 f"{cs[n].get('faults', 0)}" for n in names]  # fmt: skip
        imp = sp["summary"]["improvement_pct"].get(first, {})
        lines.append(f"| {sp['move_time_s']:g} | {sp['peak_acceleration_g']:.2f} | " + " | ".join(cells)
                     + f" | {_pct_ci(imp.get('pd_tuned', {}).get('true_rmse_tra_mm', {}))} | "
                       f"{_pct_ci(imp.get('pd_ff_tuned', {}).get('true_rmse_tra_mm', {}))} |")  # fmt: skip
    lines += ["", f"The two improvement columns are those of {labels[first]} (RMSE_tra, paired per seed)."]
    return lines


def _groups(table: Mapping[str, Any]) -> list[tuple[str, Mapping[str, Any]]]:
    """(name, summary) of the Monte Carlo and of each speed."""
    out = [(f"Monte Carlo ({table['monte_carlo']['scenario']['description']})", table["monte_carlo"]["summary"])]
    out += [(f"{sp['move_time_s']:g} s moves ({sp['peak_acceleration_g']:.2f} g)", sp["summary"]) for sp in table["speed"]]
    return out


def _floor_lines(table: Mapping[str, Any]) -> list[str]:
    lines = ["", "## The floor: what no controller on the nominal kinematics can remove", ""]
    lines.append("The floor of a robot on a motion is the error of arms that track the nominal joint reference q_d exactly: "
                 "X_d - FK_true(q_d), the robot's length error. A controller's error above it is FK_true(q_d) - X_true, "
                 "both accumulated over every period of the run.")  # fmt: skip
    lines += ["", "| test case | floor RMSE_tra [mm] | floor RMSE_rot [deg] | " + " | ".join(
        f"{table['labels'][n]}: RMSE_tra above the floor [mm]" for n in ("pd_ff_tuned", "exfast_tuned")) + " |",
        "|---|---:|---:|---:|---:|"]  # fmt: skip
    for name, summ in _groups(table):
        cs = summ["controllers"]
        ref = cs.get("exfast_tuned") or next(iter(cs.values()))
        lines.append(f"| {name} | {_ci(ref['floor_rmse_tra_mm'])} | {_ci(ref['floor_rmse_rot_deg'])} | "
                     + " | ".join(_ci(cs[n]["above_floor_rmse_tra_mm"]) if n in cs else "n/a" for n in ("pd_ff_tuned", "exfast_tuned")) + " |")  # fmt: skip
    return lines


def _equal_chatter_lines(table: Mapping[str, Any]) -> list[str]:
    labels = table["labels"]
    lines = ["", "## At equal chatter", ""]
    lines.append("Each baseline at the chatter of the candidate it is paired with: the point of its Pareto front (tuning set) "
                 "of lowest score within that chatter, evaluated on the test set. Improvements paired per seed, 95 % CI.")  # fmt: skip
    lines += ["", "| test case | candidate (chatter) | over (chatter) | RMSE_tra | RMSE_tra above the floor | RMSE_rot | RMSE_q |",
              "|---|---|---|---:|---:|---:|---:|"]  # fmt: skip
    for name, summ in _groups(table):
        cs = summ["controllers"]
        for key, imp in summ.get("equal_chatter", {}).items():
            cand, b = key.split(":")
            lines.append(
                f"| {name} | {labels[cand]} ({_f(cs[cand]['chatter_rms_nm']['mean'], 3)}) | {labels[b]} "
                f"({_f(cs[b]['chatter_rms_nm']['mean'], 3)}) | {_pct_ci(imp['true_rmse_tra_mm'])} | "
                f"{_pct_ci(imp['above_floor_rmse_tra_mm'])} | {_pct_ci(imp['true_rmse_rot_deg'])} | {_pct_ci(imp['true_rmse_q_deg'])} |"
            )
    return lines


def _time_scaling_lines(table: Mapping[str, Any]) -> list[str]:
    ts = table.get("time_scaling")
    if not ts or not ts["speed"]:
        return []
    labels, goals = ts["labels"], ts["goals"]
    lines = ["", "## Time scaling: the cycles past the torque limit, slowed down instead of tripping", ""]
    lines.append("The same cycles on the same robots, with the time-scaling governor on (docs/time_scaling.md; its default "
                 "margin, the controller's torque limit). Bound: the time-optimal duration of the covered path at s' <= 1 "
                 "with the full torque limit on the nominal model (the governor's own offline computation). Goals: no trip, "
                 f"path error RMS <= {goals['path_rmse_tra_mm']:g} mm, cycle <= bound + {goals['over_bound_pct']:g} % "
                 "(on every robot).")  # fmt: skip
    lines += ["", "| move time [s] | peak acc. [g] | nominal / bound [s] | controller | trips without -> with | path error RMS "
                  "(max) [mm] | RMSE_tra [mm] | cycle [s] | over the bound [%] | min s' | slowed [%] | met |",
              "|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---|"]  # fmt: skip
    for sp in ts["speed"]:
        s = sp["time_scaling"]
        for name, c in s["controllers"].items():
            lines.append(
                f"| {sp['move_time_s']:g} | {sp['peak_acceleration_g']:.2f} | {_f(s['nominal_duration_s'], 4)} / "
                f"{_f(s['time_optimal_duration_s'], 4)} | {labels[name]} | {c['trips_without']}/{c['runs']} -> {c['trips']}/{c['runs']} | "
                f"{_ci(c['path_rmse_tra_mm'])} ({_f(c['path_max_tra_mm'], 3)}) | {_ci(c['true_rmse_tra_mm'])} | {_ci(c['cycle_s'], 4)} | "
                f"{_ci(c['over_bound_pct'], 3)} | {_f(c['min_path_speed'], 3)} | {_ci(c['slowed_share'], 3, 100.0)} | "
                f"**{'yes' if c['met'] else 'no'}** |"
            )
    return lines


def _fast_series_lines(table: Mapping[str, Any]) -> list[str]:
    fs = table.get("fast_series")
    if not fs:
        return []
    labels = fs["labels"]
    lines = ["", f"## Speed with {fs['description']}", ""]
    lines.append(f"Every controller tuned by the same protocol with its torque limit at {fs['torque_limit_nm']:g} N m, on its "
                 f"own tuning motions ({'; '.join(fs['protocol'].get('tuning_scenarios', []))}), in tuned_40nm.toml. "
                 "Each cell: RMSE_tra / above the floor [mm] / chatter [N m] / trips / faults.")  # fmt: skip
    names = list(fs["speed"][0]["summary"]["controllers"]) if fs["speed"] else []
    lines += ["", "| move time [s] | peak acc. [g] | " + " | ".join(labels[n] for n in names) + " |",
              "|---:|---:|" + "---:|" * len(names)]  # fmt: skip
    for sp in fs["speed"]:
        cs = sp["summary"]["controllers"]
        cells = [f"{_f(cs[n]['true_rmse_tra_mm']['mean'])} / {_f(cs[n]['above_floor_rmse_tra_mm']['mean'])} / "
                 f"{_f(cs[n]['chatter_rms_nm']['mean'], 3)} / {cs[n]['trips']} / {cs[n].get('faults', 0)}" for n in names]  # fmt: skip
        lines.append(f"| {sp['move_time_s']:g} | {sp['peak_acceleration_g']:.2f} | " + " | ".join(cells) + " |")
    lines += _speed_verdict_lines({"labels": labels, "speed_verdict": fs["speed_verdict"]},
                                  f"Verdict per speed with {fs['description']}")  # fmt: skip
    lines += ["", "Settings of the tuned controllers of this series (veloce_rt/tuned_40nm.toml):", ""]
    for name, st in fs["settings"].items():
        lines.append(f"- {labels[name]}: " + ", ".join(f"{k} = {_f(v[0] if isinstance(v, list) else v, 4)}" for k, v in st.items()))
    return lines


def _speed_verdict_lines(table: Mapping[str, Any], title: str = "Verdict per speed") -> list[str]:
    labels = table["labels"]
    lines = ["", f"## {title} (tuned Ex-Fast NMPC-PD against the tuned PD + feedforward)", ""]
    lines.append(f"Goal: >= {SPEED_GOALS['low']:g} % below {SPEED_GOAL_FROM_G:g} g and >= {SPEED_GOALS['high']:g} % from "
                 f"{SPEED_GOAL_FROM_G:g} g up, on RMSE_q and on RMSE_tra above the floor (the CI's low end), with no extra "
                 "trip; 'not worse': no primary figure worse beyond the CI.")  # fmt: skip
    lines += ["", "| move time [s] | peak acc. [g] | over | RMSE_tra above the floor | RMSE_q | goal | not worse | met |",
              "|---:|---:|---|---:|---:|---:|---|---|"]  # fmt: skip
    for row in table.get("speed_verdict", []):
        for b in ("pd_ff_tuned", "pd_ff_eq"):
            if b not in row:
                continue
            r = row[b]
            cell = lambda f: "n/a" if f["mean_pct"] is None else f"{f['mean_pct']:.1f} % (CI low {_f(f['ci_lo_pct'], 3)} %)"  # noqa: E731
            lines.append(f"| {row['move_time_s']:g} | {row['peak_acceleration_g']:.2f} | {labels[b]} | {cell(r['above_floor_rmse_tra_mm'])} | "
                         f"{cell(r['true_rmse_q_deg'])} | >= {row['goal_pct']:g} % | {'yes' if r['not_worse'] else 'no'} | "
                         f"**{'yes' if r['met'] else 'no'}** |")  # fmt: skip
    return lines


def strip_runs(table: Mapping[str, Any]) -> dict[str, Any]:
    """The table without the per-run metric lists (for manifests)."""
    t = dict(table)
    t["monte_carlo"] = {k: v for k, v in table["monte_carlo"].items() if k != "runs"}
    t["contour"] = {k: v for k, v in table["contour"].items() if k != "runs"}
    t["speed"] = [{k: v for k, v in s.items() if k != "runs"} for s in table["speed"]]
    if "time_scaling" in table:
        t["time_scaling"] = {**table["time_scaling"],
                             "speed": [{k: v for k, v in s.items() if k != "runs"} for s in table["time_scaling"]["speed"]]}  # fmt: skip
    if "fast_series" in table:
        t["fast_series"] = {**table["fast_series"],
                            "speed": [{k: v for k, v in s.items() if k != "runs"} for s in table["fast_series"]["speed"]]}  # fmt: skip
    return plain(t)


def write(out_dir: Any, table: Mapping[str, Any], tuned: Mapping[str, Any]) -> list[Path]:
    """fair_table.json (with every run's metrics), fair_table.md and the two figures."""
    out = Path(out_dir)
    atomic.write_json(out / "fair_table.json", plain(table))
    atomic.write_text(out / "fair_table.md", markdown(table))
    return [plots.fig_pareto(tuned, out / "fig13_pareto.png"), plots.fig_speed(table, out / "fig14_speed.png"),
            plots.fig_convergence(tuned, out / "fig15_convergence.png")]  # fmt: skip


def reproduce_stage(out_dir: Any, quick: bool, workers: int = 2, progress: bool = True) -> dict[str, Any]:
    """The fair evaluation inside ``veloce-rt reproduce``: the test set (TestSet.quick() with
    --quick), written to ``out_dir``; returns the manifest's entry."""
    tuned = load_tuned()
    table = evaluate(tuned, TestSet.quick() if quick else TestSet(), workers=workers, progress=progress)
    paths = write(out_dir, table, tuned)
    return {
        "files": ["fair_table.json", "fair_table.md"] + [p.name for p in paths],
        "figures": [p.name for p in paths],
        "verdict": table["verdict"],
        "quick": quick,
        "faults": fault_count(table),
    }


def fault_count(table: Mapping[str, Any]) -> int:
    """The runs of the fair evaluation whose controller faulted, over every test case (the
    Monte Carlo, each speed, the contour, the series with the drives' real torque)."""
    fs = table.get("fast_series") or {}
    ts = table.get("time_scaling") or {}
    summaries = [s for _, s in _groups(table)] + [table["contour"]["summary"]] + [sp["summary"] for sp in fs.get("speed", [])]
    summaries += [sp["summary"] for sp in ts.get("speed", [])]
    return sum(int(c.get("faults", 0)) for s in summaries for c in s["controllers"].values())
