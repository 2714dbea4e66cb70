"""Fig. 4 of the paper: per-step computation time of the Ex-Fast NMPC-PD against NLopt.

The comparison runs in C++ (``veloce_rt._core.compare_solvers``, solver_comparison.hpp), so no
interpreter overhead enters the timings. For every horizon N_p it measures, one after the other
in one process and on closed-loop runs of the paper's scenario:

* the Ex-Fast NMPC-PD (the exponentially parameterized NMPC solved by the fast gradient solver);
* the same parameterized problem (same cost, same exact gradients, same warm start) solved by each
  NLopt algorithm (``NloptParameterizedNmpc``);
* the classical NMPC, whose decision is the whole torque sequence (4 N_p variables), solved by
  each NLopt algorithm to convergence (``ClassicalNmpc``).

The NLopt runs are shortened (``duration_slow`` seconds from t = 0); each is paired with a fresh
Ex-Fast run over the same window, made just before it, and its speed ratio is taken against that
pair.

Beside it, the default Ex-Fast NMPC-PD on its own closed loop's states
(``_core.loop_state_timing``, loop_states.hpp; bench_controllers' ``BM_ExFastLoopStates`` in
Google Benchmark): for the paper scenario, a fast pick-and-place and the realistic robot and every
horizon, the loop's own ``compute_us`` and the same states replayed, each step timed alone
(median, p99, p99.9, max). ``compare`` writes ``timing.json`` (the data), ``timing.md`` (tables) and
``fig4_timing.png`` (a log-scale bar chart, ``plots.fig4_timing``) into ``out_dir``. From a
shell::

    veloce-rt timing --out results/timing            # the full comparison
    veloce-rt timing --out /tmp/t --quick            # a short smoke run
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from . import _core, plots
from .atomic import ensure_out_dir, write_json, write_text
from .formatting import fmt_number
from .jsonable import plain
from .machine import machine_info

DEFAULT_ALGORITHMS = ("LD_SLSQP", "LD_MMA", "LD_LBFGS", "LN_COBYLA", "LN_BOBYQA")
DEFAULT_HORIZONS = (1, 5, 10, 20)

#: (duration_fast, duration_slow, cost_samples, run_budget_s, min_slow_steps, probe_steps)
#: [s, s, -, s, -, -] of the full and the quick comparison. run_budget_s caps the wall time of one
#: NLopt run: a probe of probe_steps steps decides, and a capped run keeps min_slow_steps steps.
FULL = (13.0, 0.1, 10, 60.0, 20, 5)
QUICK = (0.5, 0.005, 3, 2.0, 3, 1)

#: (duration [s], replays) of the loop-state runs, full and quick: 2 s is the recording
#: bench_controllers replays; three replays put each recorded step's cost three times in the tail.
LOOP_STATES_FULL = (2.0, 3)
LOOP_STATES_QUICK = (0.05, 1)

PERIOD_US = plots.PERIOD_US  # the 10 kHz control period [us]

FAMILY_LABEL = {
    "exfast": "Ex-Fast NMPC-PD (fast gradient)",
    "nlopt_parameterized": "parameterized NMPC, NLopt",
    "classical": "classical NMPC, NLopt",
}


def summarize(runs: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Per horizon: the Ex-Fast median, and for each family the fastest algorithm and its paired
    speed ratio (NLopt / Ex-Fast, medians of the same window), plus the range over algorithms."""
    out = []
    for n in sorted({r["horizon"] for r in runs}):
        at = [r for r in runs if r["horizon"] == n and not r["error"]]
        row: dict[str, Any] = {"horizon": n}
        ex = [r for r in at if r["family"] == "exfast"]
        if ex:
            row["exfast_median_us"] = ex[0]["compute_us"]["median"]
            row["exfast_p99_us"] = ex[0]["compute_us"]["p99"]
        for family in ("nlopt_parameterized", "classical"):
            fam = [r for r in at if r["family"] == family and r["speed_ratio_median"] > 0]
            if not fam:
                continue
            best = min(fam, key=lambda r: r["compute_us"]["median"])
            ratios = [r["speed_ratio_median"] for r in fam]
            row[family] = {
                "fastest": best["solver"],
                "fastest_median_us": best["compute_us"]["median"],
                "fastest_ratio": best["speed_ratio_median"],
                "ratio_min": min(ratios),
                "ratio_max": max(ratios),
            }
        out.append(row)
    return out


def _fmt(x: float | None, digits: int = 1) -> str:
    return fmt_number(x, digits, style="auto", missing="-")


def markdown(data: Mapping[str, Any]) -> str:
    runs = data["runs"]
    lines = [
        "# Computation time per control step (Fig. 4)",
        "",
        f"Command: `{data['command']}`",
        "",
        f"Ex-Fast runs: {data['duration_fast_s']} s of the paper's scenario; NLopt runs (shortened, from t = 0): "
        f"{data['duration_slow_s']} s, each paired with an Ex-Fast run over the same window just before it "
        f"(ratios = NLopt median / paired Ex-Fast median). Control period {data['period_s'] * 1e6:.0f} us. "
        f"Wall time {data['wall_time_s']:.0f} s. Machine: {data['machine'].get('cpu', '?')}, "
        f"{data['machine'].get('cores', '?')} cores, load average at the end "
        f"{[round(x, 2) for x in data['machine'].get('load_average', [])]}, commit {data['machine'].get('git_commit', '?')}.",
        "",
        "Steps marked * were cut below the shortened duration by the wall-time budget of a run.",
        "",
        "Cost gap: (J - J*) / |J*| at sampled steps, J* the best of the controller's point and a tight NLopt "
        "reference (LD_SLSQP and LD_MMA, xtol_rel 1e-12) from it; 'reducible' divides by J(warm start) - J* instead.",
        "",
        "| N_p | controller | solver | n | steps | median [us] | p99 [us] | max [us] | x Ex-Fast (median) "
        "| evals/step | ok / max_it / time / fail | RMSE_tra [mm] | paired Ex-Fast RMSE_tra [mm] | RMSE_rot [deg] "
        "| gap median | gap max | reducible median |",
        "|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|",
    ]
    for r in runs:
        if r["error"]:
            lines.append(f"| {r['horizon']} | {r['family']} | {r['solver']} | {r['decision_size']} | - | "
                         f"not run: {r['error']} ||||||||||||")
            continue
        st = r["status_counts"]
        gap = r["cost_gap"]
        lines.append(
            f"| {r['horizon']} | {r['family']} | {r['solver']} | {r['decision_size']} | "
            f"{r['steps']}{'*' if r.get('budget_limited') else ''} | "
            f"{_fmt(r['compute_us']['median'])} | {_fmt(r['compute_us']['p99'])} | {_fmt(r['compute_us']['max'])} | "
            f"{_fmt(r['speed_ratio_median'])} | {_fmt(r['mean_iterations'])} | "
            f"{st['ok']} / {st['max_iterations']} / {st['time_limit']} / {st['solver_failure'] + st['fault']} | "
            f"{_fmt(r['tracking']['rmse_tra_mm'], 4)} | {_fmt(r['exfast_window_tracking']['rmse_tra_mm'], 4)} | "
            f"{_fmt(r['tracking']['rmse_rot_deg'], 4)} | "
            f"{_fmt(gap['relative_median'], 3)} | {_fmt(gap['relative_max'], 3)} | {_fmt(gap['reducible_median'], 3)} |"
        )
    lines += [
        "",
        "## Speed ratios (paired medians)",
        "",
        "| N_p | Ex-Fast median [us] | NLopt-parameterized / fast gradient: fastest (algorithm), range | "
        "classical / Ex-Fast: fastest (algorithm), range |",
        "|---:|---:|---|---|",
    ]
    for s in data["summary"]:
        cells = []
        for family in ("nlopt_parameterized", "classical"):
            f = s.get(family)
            cells.append(
                "-" if f is None else f"{_fmt(f['fastest_ratio'])} ({f['fastest']}), {_fmt(f['ratio_min'])} to {_fmt(f['ratio_max'])}"
            )
        lines.append(f"| {s['horizon']} | {_fmt(s.get('exfast_median_us'), 2)} | {cells[0]} | {cells[1]} |")
    if data.get("loop_states"):
        lines += loop_states_markdown(data["loop_states"])
    return "\n".join(lines) + "\n"


def loop_states_markdown(loop: Mapping[str, Any]) -> list[str]:
    """The table of the loop-state runs: per scenario and N_p, the replayed steps' quantiles
    beside the closed loop's own compute_us of the same run."""
    lines = [
        "",
        "## The loop's own states (default Ex-Fast NMPC-PD)",
        "",
        f"Each row: {loop['duration_s']} s of the scenario's closed loop at that N_p (its compute_us: the controller's "
        f"own timing inside the loop), then the recorded inputs replayed {loop['replays']} time(s) into a reset "
        "controller, each step timed alone. Nearest-rank quantiles [us].",
        "",
        "| scenario | N_p | steps | replay p50 | p99 | p99.9 | max | closed loop p50 | p99 | p99.9 | max |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in loop["rows"]:
        rep, cl = r["replay_us"], r["closed_loop_us"]
        cells = [_fmt(q[k], 2) for q in (rep, cl) for k in ("median", "p99", "p99_9", "max")]
        steps = f"{cl['count']}{' (tripped)' if r['tripped'] else ''}"
        lines.append(f"| {r['scenario']} | {r['horizon']} | {steps} | " + " | ".join(cells) + " |")
    return lines


#: Fig. 4 from the data of compare (the name this module gave it).
plot = plots.fig4_timing


def compare(
    out_dir: Any,
    horizons: Iterable[int] = DEFAULT_HORIZONS,
    algorithms: Iterable[str] = DEFAULT_ALGORITHMS,
    duration_fast: float | None = None,
    duration_slow: float | None = None,
    quick: bool = False,
    cost_samples: int | None = None,
    run_budget_s: float | None = None,
    min_slow_steps: int | None = None,
    probe_steps: int | None = None,
    parameterized: bool = True,
    classical: bool = True,
    exfast_settings: Any = None,
    nlopt_settings: Any = None,
    classical_settings: Any = None,
    plant: Any = None,
    params: Any = None,
    command: str | None = None,
    loop_states: bool = True,
    loop_state_duration: float | None = None,
    loop_state_replays: int | None = None,
) -> dict[str, Any]:
    """Runs the comparison and writes timing.json, timing.md and fig4_timing.png into out_dir.

    duration_fast, duration_slow [s], cost_samples, run_budget_s [s], min_slow_steps and
    probe_steps default to FULL = (13, 0.1, 10, 60, 20, 5), or with quick to QUICK =
    (0.5, 0.005, 3, 2, 3, 1): an NLopt run that a probe of probe_steps steps says would take more
    than run_budget_s of wall time is shortened further (to no fewer than min_slow_steps steps;
    'budget_limited' in its record). An unknown algorithm raises ValueError listing the valid
    ones. With loop_states, the loop-state runs follow (``_core.loop_state_timing`` at the same
    horizons, loop_state_duration [s] and loop_state_replays defaulting to LOOP_STATES_FULL = (2, 3)
    or LOOP_STATES_QUICK = (0.05, 1)) and land in data['loop_states']. Returns the data written
    to timing.json."""
    out = ensure_out_dir(out_dir)  # a path that cannot be written fails now, not after the runs
    fast, slow, samples, budget, min_steps, probe = QUICK if quick else FULL
    run_budget_s = budget if run_budget_s is None else float(run_budget_s)
    min_slow_steps = min_steps if min_slow_steps is None else int(min_slow_steps)
    probe_steps = probe if probe_steps is None else int(probe_steps)
    duration_fast = fast if duration_fast is None else float(duration_fast)
    duration_slow = slow if duration_slow is None else float(duration_slow)
    cost_samples = samples if cost_samples is None else int(cost_samples)
    loop_duration, loop_replays = LOOP_STATES_QUICK if quick else LOOP_STATES_FULL
    loop_duration = loop_duration if loop_state_duration is None else float(loop_state_duration)
    loop_replays = loop_replays if loop_state_replays is None else int(loop_state_replays)
    horizons = [int(n) for n in horizons]
    algorithms = [str(a) for a in algorithms]
    valid = _core.nlopt_algorithms()
    unknown = [a for a in algorithms if a not in valid]
    if unknown:
        raise ValueError(f"algorithms: unknown {', '.join(repr(a) for a in unknown)}; valid: {', '.join(valid)}")
    start = time.time()
    data = dict(
        _core.compare_solvers(
            horizons=horizons,
            algorithms=algorithms,
            duration_fast=duration_fast,
            duration_slow=duration_slow,
            cost_samples=cost_samples,
            slow_run_budget_s=run_budget_s,
            min_slow_steps=min_slow_steps,
            probe_steps=probe_steps,
            run_parameterized=parameterized,
            run_classical=classical,
            exfast=exfast_settings,
            nlopt=nlopt_settings,
            classical=classical_settings,
            plant=plant,
            params=params,
        )
    )
    data["runs"] = [dict(r) for r in data["runs"]]
    if loop_states:  # after the comparison: both measured in one process, one after the other
        data["loop_states"] = {
            "duration_s": loop_duration,
            "replays": loop_replays,
            "rows": _core.loop_state_timing(horizons=horizons, duration=loop_duration, replays=loop_replays),
        }
    data["command"] = command or (
        "python -c \"import veloce_rt.timing as t; t.compare("
        f"{str(out)!r}, horizons={tuple(horizons)}, algorithms={tuple(algorithms)}, "
        f"duration_fast={duration_fast}, duration_slow={duration_slow}, cost_samples={cost_samples}, "
        f"run_budget_s={run_budget_s}, min_slow_steps={min_slow_steps}, probe_steps={probe_steps}, quick={quick}, "
        f"loop_states={loop_states}, loop_state_duration={loop_duration}, loop_state_replays={loop_replays})\""
    )
    data["horizons"] = horizons
    data["algorithms"] = algorithms
    data["quick"] = bool(quick)
    data["machine"] = machine_info()
    data["elapsed_s"] = time.time() - start
    data["summary"] = summarize(data["runs"])
    data["notes"] = [
        "compute_us is each controller's own timing of its step (forward kinematics, observer, problem "
        "preparation, solver, PD) inside the C++ closed loop; no real-time scheduling.",
        f"NLopt runs are shortened to {duration_slow} s from t = 0 (the start of the first motion), and further "
        f"(budget_limited, steps given per run, at least {min_slow_steps}) where a probe says a run would take more "
        f"than {run_budget_s} s of wall time; the Ex-Fast runs last {duration_fast} s. Speed ratios use a paired "
        "Ex-Fast run over the same steps.",
        "NLopt allocates inside every solve; the fast gradient solver does not.",
        "loop_states: the default Ex-Fast NMPC-PD's closed loop per scenario and N_p, its own compute_us, and its "
        "recorded inputs replayed into a reset controller with each step timed alone (loop_states.hpp); "
        "Google Benchmark's BM_ExFastLoopStates replays the same recordings.",
    ]
    data = plain(data, strict=True)  # strict JSON: a run's empty statistics are null, not NaN
    write_json(out / "timing.json", data)
    write_text(out / "timing.md", markdown(data))
    plots.fig4_timing(data, out / "fig4_timing.png")
    return data
