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
pair. ``compare`` writes ``timing.json`` (the data), ``timing.md`` (tables) and
``fig4_timing.png`` (a log-scale bar chart) into ``out_dir``. From a shell::

    python -m veloce_rt.timing --out results/timing            # the full comparison
    python -m veloce_rt.timing --out /tmp/t --quick            # a short smoke run
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import sys
import time
from pathlib import Path
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence

from . import _core

DEFAULT_ALGORITHMS = ("LD_SLSQP", "LD_MMA", "LD_LBFGS", "LN_COBYLA", "LN_BOBYQA")
DEFAULT_HORIZONS = (1, 5, 10, 20)

#: (duration_fast, duration_slow, cost_samples, run_budget_s, min_slow_steps, probe_steps)
#: [s, s, -, s, -, -] of the full and the quick comparison. run_budget_s caps the wall time of one
#: NLopt run: a probe of probe_steps steps decides, and a capped run keeps min_slow_steps steps.
FULL = (13.0, 0.1, 10, 60.0, 20, 5)
QUICK = (0.5, 0.005, 3, 2.0, 3, 1)

PERIOD_US = 100.0  # the 10 kHz control period

FAMILY_LABEL = {
    "exfast": "Ex-Fast NMPC-PD (fast gradient)",
    "nlopt_parameterized": "parameterized NMPC, NLopt",
    "classical": "classical NMPC, NLopt",
}


def _plain(x: Any) -> Any:
    """JSON-safe: non-finite floats become None, tuples lists."""
    if isinstance(x, float):
        return x if math.isfinite(x) else None
    if isinstance(x, Mapping):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    return x


def machine_info() -> Dict[str, Any]:
    info: Dict[str, Any] = {
        "platform": platform.platform(),
        "python": platform.python_version(),
        "cpu_count": os.cpu_count(),
        "veloce_rt": _core.__version__,
    }
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    info["cpu"] = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        info["load_average"] = list(os.getloadavg())
    except OSError:
        pass
    try:  # the source the extension was built from, when run from a checkout
        import subprocess

        here = Path(__file__).resolve().parent
        rev = subprocess.run(["git", "-C", str(here), "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                             timeout=5)
        if rev.returncode == 0:
            info["git_commit"] = rev.stdout.strip()
    except (OSError, subprocess.SubprocessError):
        pass
    return info


def summarize(runs: Sequence[Mapping[str, Any]]) -> List[Dict[str, Any]]:
    """Per horizon: the Ex-Fast median, and for each family the fastest algorithm and its paired
    speed ratio (NLopt / Ex-Fast, medians of the same window), plus the range over algorithms."""
    out = []
    for n in sorted({r["horizon"] for r in runs}):
        at = [r for r in runs if r["horizon"] == n and not r["error"]]
        row: Dict[str, Any] = {"horizon": n}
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


def _fmt(x: Optional[float], digits: int = 1) -> str:
    if x is None or not math.isfinite(x):
        return "-"
    if x != 0 and (abs(x) >= 1e5 or abs(x) < 10 ** (-digits)):
        return f"{x:.2e}"
    return f"{x:.{digits}f}"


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
        f"{data['machine'].get('cpu_count', '?')} cores, load average at the end "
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
    return "\n".join(lines) + "\n"


def plot(data: Mapping[str, Any], path: Path) -> Path:
    """Log-scale bars of the median per-step time (whiskers to p99), grouped by N_p, with the
    control period as a line: the spirit of the paper's Fig. 4."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    runs = [r for r in data["runs"] if not r["error"] and r["steps"] > 0]
    horizons = sorted({r["horizon"] for r in runs})
    keys: List[tuple] = []
    for r in runs:
        k = (r["family"], r["solver"])
        if k not in keys:
            keys.append(k)
    order = {"exfast": 0, "nlopt_parameterized": 1, "classical": 2}
    algorithms = list(data.get("algorithms") or [])
    keys.sort(key=lambda k: (order.get(k[0], 9), algorithms.index(k[1]) if k[1] in algorithms else 99, k[1]))
    blues = plt.cm.Blues(np.linspace(0.45, 0.9, max(1, sum(k[0] == "nlopt_parameterized" for k in keys))))
    reds = plt.cm.Oranges(np.linspace(0.45, 0.9, max(1, sum(k[0] == "classical" for k in keys))))
    colors, ib, ir = {}, 0, 0
    for k in keys:
        if k[0] == "exfast":
            colors[k] = "black"
        elif k[0] == "nlopt_parameterized":
            colors[k] = blues[ib]
            ib += 1
        else:
            colors[k] = reds[ir]
            ir += 1
    width = 0.8 / max(1, len(keys))
    fig, ax = plt.subplots(figsize=(min(13.0, max(8.5, 3.2 + 0.25 * len(keys) * len(horizons))), 4.8))
    for i, k in enumerate(keys):
        xs, med, lo, hi = [], [], [], []
        for j, n in enumerate(horizons):
            match = [r for r in runs if (r["family"], r["solver"]) == k and r["horizon"] == n]
            if not match:
                continue
            r = match[0]
            xs.append(j - 0.4 + (i + 0.5) * width)
            med.append(r["compute_us"]["median"])
            lo.append(0.0)
            hi.append(max(0.0, r["compute_us"]["p99"] - r["compute_us"]["median"]))
        label = "Ex-Fast NMPC-PD" if k[0] == "exfast" else (
            f"param. NLopt {k[1]}" if k[0] == "nlopt_parameterized" else f"classical {k[1]}")
        ax.bar(xs, med, width=width * 0.95, color=colors[k], label=label,
               hatch="//" if k[0] == "classical" else None, edgecolor="white" if k[0] != "exfast" else "black",
               yerr=[lo, hi], error_kw={"elinewidth": 0.8, "capsize": 1.5, "ecolor": "0.3"})
    ax.axhline(PERIOD_US, color="crimson", linestyle="--", linewidth=1.0, label="T_e = 100 us (10 kHz)")
    ax.set_yscale("log")
    ax.set_xticks(range(len(horizons)))
    ax.set_xticklabels([f"N_p = {n}" for n in horizons])
    ax.set_ylabel("computation time per step [us] (median, whisker p99)")
    ax.set_title("Computation time per control step (closed loop, paper scenario)")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), framealpha=0.9)
    ax.grid(axis="y", which="both", alpha=0.3)
    fig.tight_layout()
    path = Path(path)
    from .atomic import atomic_path

    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=150, format=path.suffix.lstrip(".") or "png")
    plt.close(fig)
    return path


def compare(
    out_dir: Any,
    horizons: Iterable[int] = DEFAULT_HORIZONS,
    algorithms: Iterable[str] = DEFAULT_ALGORITHMS,
    duration_fast: Optional[float] = None,
    duration_slow: Optional[float] = None,
    quick: bool = False,
    cost_samples: Optional[int] = None,
    run_budget_s: Optional[float] = None,
    min_slow_steps: Optional[int] = None,
    probe_steps: Optional[int] = None,
    parameterized: bool = True,
    classical: bool = True,
    exfast_settings: Any = None,
    nlopt_settings: Any = None,
    classical_settings: Any = None,
    plant: Any = None,
    params: Any = None,
    command: Optional[str] = None,
) -> Dict[str, Any]:
    """Runs the comparison and writes timing.json, timing.md and fig4_timing.png into out_dir.

    duration_fast, duration_slow [s], cost_samples, run_budget_s [s], min_slow_steps and
    probe_steps default to FULL = (13, 0.1, 10, 60, 20, 5), or with quick to QUICK =
    (0.5, 0.005, 3, 2, 3, 1): an NLopt run that a probe of probe_steps steps says would take more
    than run_budget_s of wall time is shortened further (to no fewer than min_slow_steps steps;
    'budget_limited' in its record). An unknown algorithm raises ValueError listing the valid
    ones. Returns the data written to timing.json."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    fast, slow, samples, budget, min_steps, probe = QUICK if quick else FULL
    run_budget_s = budget if run_budget_s is None else float(run_budget_s)
    min_slow_steps = min_steps if min_slow_steps is None else int(min_slow_steps)
    probe_steps = probe if probe_steps is None else int(probe_steps)
    duration_fast = fast if duration_fast is None else float(duration_fast)
    duration_slow = slow if duration_slow is None else float(duration_slow)
    cost_samples = samples if cost_samples is None else int(cost_samples)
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
    data["command"] = command or (
        "python -c \"import veloce_rt.timing as t; t.compare("
        f"{str(out)!r}, horizons={tuple(horizons)}, algorithms={tuple(algorithms)}, "
        f"duration_fast={duration_fast}, duration_slow={duration_slow}, cost_samples={cost_samples}, "
        f"run_budget_s={run_budget_s}, min_slow_steps={min_slow_steps}, probe_steps={probe_steps}, quick={quick})\""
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
    ]
    data = _plain(data)
    from .atomic import write_json, write_text

    write_json(out / "timing.json", data)
    write_text(out / "timing.md", markdown(data))
    plot(data, out / "fig4_timing.png")
    return data


def main(argv: Optional[Sequence[str]] = None) -> int:
    p = argparse.ArgumentParser(prog="python -m veloce_rt.timing", description=__doc__.split("\n\n")[0])
    p.add_argument("--out", required=True, help="output directory (timing.json, timing.md, fig4_timing.png)")
    p.add_argument("--horizons", type=int, nargs="+", default=list(DEFAULT_HORIZONS))
    p.add_argument("--algorithms", nargs="+", default=list(DEFAULT_ALGORITHMS))
    p.add_argument("--duration-fast", type=float, default=None, help="Ex-Fast run [s] (default 13; quick 0.5)")
    p.add_argument("--duration-slow", type=float, default=None, help="NLopt runs [s] (default 0.1; quick 0.005)")
    p.add_argument("--cost-samples", type=int, default=None, help="sampled steps for the cost gap (default 10)")
    p.add_argument("--run-budget", type=float, default=None, help="wall-time cap of one NLopt run [s] (default 60)")
    p.add_argument("--min-slow-steps", type=int, default=None, help="steps of a budget-limited run, at least (20)")
    p.add_argument("--probe-steps", type=int, default=None, help="steps of the budget probe (default 5)")
    p.add_argument("--quick", action="store_true", help="short runs (a smoke test, not a measurement)")
    p.add_argument("--no-parameterized", action="store_true", help="skip the NLopt-parameterized family")
    p.add_argument("--no-classical", action="store_true", help="skip the classical family")
    a = p.parse_args(argv)
    command = "python -m veloce_rt.timing " + " ".join(sys.argv[1:] if argv is None else argv)
    data = compare(a.out, a.horizons, a.algorithms, a.duration_fast, a.duration_slow, a.quick, a.cost_samples,
                   run_budget_s=a.run_budget, min_slow_steps=a.min_slow_steps, probe_steps=a.probe_steps,
                   parameterized=not a.no_parameterized, classical=not a.no_classical, command=command)
    print(markdown(data))
    return 0


if __name__ == "__main__":
    sys.exit(main())
