"""``veloce-rt reproduce``: the paper's experiment end to end (docs/experiments.md).

Fifteen closed-loop runs (three controllers on five plants) give Table III and Fig. 5-12;
``veloce_rt.timing.compare`` gives Fig. 4; ``veloce_rt.fair`` the fair evaluation; a brief
``veloce_rt.harness.run`` the real-time figures; ``veloce_rt.report`` puts them on one page.
Every file is written atomically and manifest.json last (``veloce_rt.resultdir``).
"""

from __future__ import annotations

import datetime as _dt
import time
from collections.abc import Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any, Callable

from . import ablation, atomic, fair, harness, plots, report, timing
from .bench import bench, bench_markdown
from .config import IDEAL_SENSORS, ControllerSpec, PlantSpec, ScenarioSpec
from .jsonable import plain
from .machine import git_commit, machine_info
from .resultdir import prepare_out_dir, write_manifest, write_or_mark
from .runs import Case, default_workers, run_many
from .tables import faulted_runs, table3, table3_markdown

#: reproduce logs every REPRODUCE_LOG_EVERY-th control period (1 kHz at the 10 kHz loop): the
#: figures need no more, and the logs fit in a few tens of MB. Table III is the RMSE over every
#: simulated period all the same (SimResult.metrics(), accumulated in C++; docs/experiments.md).
REPRODUCE_LOG_EVERY = 10

#: The controllers of reproduce: the paper's two and the ablation.
REPRODUCE_CONTROLLERS = (
    ControllerSpec("pd"),
    ControllerSpec("exfast"),
    ControllerSpec("pd_observer"),
)

#: The plants of reproduce: (key, description, spec). The first is the paper's comparison.
REPRODUCE_VARIANTS = (
    ("nominal", "default plant (docs/model.md section 4)", PlantSpec()),
    ("payload_0.1kg", "0.1 kg payload unknown to the controllers", PlantSpec(options={"payload_mass": 0.1})),
    ("ideal_sensors", "ideal sensors: exact q and qd (friction kept)", PlantSpec(options=dict(IDEAL_SENSORS))),
    ("ideal_plant", "ideal plant: the controllers' model exactly (no friction, sensors exact)", PlantSpec(ideal=True)),
    ("realistic", "realistic robot, seed 0 (model error, actuator dynamics, Stribeck friction, structural mode; docs/model.md)",
     PlantSpec(realistic=True, seed=0)),
)


def reproduce_cases(scenario: ScenarioSpec, log_every: int = REPRODUCE_LOG_EVERY) -> list[Case]:
    """Every controller of REPRODUCE_CONTROLLERS on every plant of REPRODUCE_VARIANTS."""
    cases = []
    for key, description, plant in REPRODUCE_VARIANTS:
        for c in REPRODUCE_CONTROLLERS:
            extra = {"variant": key, "variant_description": description}
            cases.append(Case(f"{key}_{c.kind}", c, plant, scenario, extra, log_every=log_every))
    return cases



#: N_p of the computation-time comparison inside reproduce (and with --quick). N_p = 20 is left
#: out by default: the derivative-free classical NMPC takes seconds per step there, minutes for
#: the comparison's 50 steps; ``--timing-horizons 1,5,10,20`` or ``veloce-rt timing``
#: includes it.
TIMING_HORIZONS = (1, 5, 10)
TIMING_HORIZONS_QUICK = (1, 5)

#: timing.json's "source": the NLopt comparison, or the fallback on bench's timings (whose
#: Fig. 4 ``veloce-rt plot`` redraws with plots.fig4_timing_fallback).
TIMING_SOURCE = "veloce_rt.timing.compare"
FALLBACK_SOURCE = "veloce_rt.bench (fallback)"


def computation_time(
    out_dir: Path, quick: bool, progress: bool = True, horizons: Sequence[int] | None = None
) -> dict[str, Any]:
    """Fig. 4: ``veloce_rt.timing.compare`` (the NLopt comparison) with its quick settings; when
    that fails, the PD/Ex-Fast timings of ``bench`` with a note saying so. Always writes
    timing.json, timing.md and fig4_timing.png. Returns {'source', 'note', 'data'}."""
    horizons = tuple(horizons) if horizons else (TIMING_HORIZONS_QUICK if quick else TIMING_HORIZONS)
    try:
        data = timing.compare(out_dir, horizons=horizons, quick=True)
        if (out_dir / "timing.json").exists() and (out_dir / "fig4_timing.png").exists():
            note = (
                f"Fig. 4 from veloce_rt.timing.compare with its quick settings at N_p = {', '.join(map(str, horizons))}: "
                f"Ex-Fast runs of {data.get('duration_fast_s', '?')} s, NLopt runs of {data.get('duration_slow_s', '?')} s "
                "from t = 0, each against a paired Ex-Fast run; the full comparison is "
                "`veloce-rt timing --out DIR`"
            )
            return {"source": TIMING_SOURCE, "note": note, "data": data}
        reason = "veloce_rt.timing.compare did not write timing.json and fig4_timing.png"
    except Exception as e:  # a failed comparison must not stop the experiment: Fig. 4 falls back
        reason = f"veloce_rt.timing.compare failed ({type(e).__name__}: {e}); Fig. 4 shows PD and Ex-Fast NMPC-PD only"
    b = bench(horizons, ScenarioSpec("short", duration=1.0 if quick else 2.0), progress=progress)
    data = {"source": FALLBACK_SOURCE, "fallback_reason": reason, **b}
    atomic.write_json(out_dir / "timing.json", plain(data))
    md = ["# Computation time per control step (Fig. 4)", "", f"Note: {reason}.", "", bench_markdown(b), b["note"]]
    atomic.write_text(out_dir / "timing.md", "\n".join(md) + "\n")
    plots.fig4_timing_fallback(data, out_dir / "fig4_timing.png")
    return {"source": data["source"], "note": reason, "data": data}


def harness_run(out_dir: Path, quick: bool) -> dict[str, Any]:
    """A real-time harness run through ``veloce_rt.harness.run``; when the binary is missing or
    fails, a note. Writes harness.json (the report, or the reason there is none)."""
    duration = 0.5 if quick else 5.0
    result: dict[str, Any]
    try:
        rt_report = harness.run(controller="exfast", duration_s=duration)
        result = {"ran": True, "note": "", "duration_s": duration, "report": rt_report}
    except Exception as e:  # a missing binary or a refused scheduler: say so, keep going
        result = {"ran": False, "note": f"no harness run: {type(e).__name__}: {e}"}
    atomic.write_json(out_dir / "harness.json", plain(result), default=str)
    return result


def harness_summary(rt_report: Any) -> dict[str, Any]:
    """A few figures of a harness report (schema veloce-rt-harness/1), {} for anything else."""
    if not isinstance(rt_report, Mapping):
        return {}
    try:
        return {
            "policy": rt_report["realtime"]["policy"],
            "tet_p50_us": rt_report["tet_us"]["p50"],
            "tet_p99_9_us": rt_report["tet_us"]["p99_9"],
            "tet_max_us": rt_report["tet_us"]["max"],
            "latency_p99_us": rt_report["latency_us"]["p99"],
            "deadline_miss_rate": rt_report["deadline"]["miss_rate"],
        }
    except (KeyError, TypeError):
        return {}


def reproduce(
    out_dir: Any,
    quick: bool = False,
    progress: bool = True,
    harness: bool = True,
    workers: int | None = None,
    seed: int = 0,
    timing_horizons: Sequence[int] | None = None,
    log: Callable[[str], None] = print,
) -> dict[str, Any]:
    """The paper's experiment (the defaults of docs/model.md) end to end; see docs/experiments.md.

    quick: the short scenario (3 s) instead of the 13 s one, the shortest timing settings and
    a brief harness run, for tests and smoke runs. Returns the manifest.

    Every file is written atomically and manifest.json last; an interrupted or failed run
    leaves an INCOMPLETE file instead of a manifest (``veloce-rt plot`` refuses it)."""
    out = prepare_out_dir(out_dir)
    return write_or_mark(out, lambda: _reproduce(out, quick, progress, harness, workers, seed, timing_horizons, log))


def _reproduce(
    out: Path,
    quick: bool,
    progress: bool,
    harness: bool,
    workers: int | None,
    seed: int,
    timing_horizons: Sequence[int] | None,
    log: Callable[[str], None],
) -> dict[str, Any]:
    (out / "logs").mkdir(exist_ok=True)
    stages: dict[str, float] = {}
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
    atomic.write_json(out / "table3.json", plain(table))
    atomic.write_text(out / "table3.md", table3_markdown(table))
    main_runs = ["nominal_pd", "nominal_exfast"]

    t0 = time.perf_counter()
    log("reproduce: figures 5-12")
    by_name = {lg.name: lg for lg in logs}
    drawn = plots.figure_logs([by_name[n] for n in main_runs])
    for lg in logs:  # saved, tabled and reduced: nothing below reads the arrays (the report reads the files)
        lg.arrays = {}
    figures = plots.paper_figures(drawn, out, table=table)
    del drawn
    stages["figures_s"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    log("reproduce: computation time (Fig. 4)")
    fig4 = computation_time(out, quick, progress, timing_horizons)
    stages["timing_s"] = time.perf_counter() - t0
    if fig4["source"] != TIMING_SOURCE:
        log(f"reproduce: note: {fig4['note']}")

    t0 = time.perf_counter()
    log("reproduce: the fair evaluation (tuned baselines, realistic robot, test set)")
    fair_entry = fair.reproduce_stage(out, quick, workers=workers or default_workers(), progress=progress)
    stages["fair_s"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    log("reproduce: the ablation (each effect of the realistic robot alone, the compensation switched)")
    ablation_entry = ablation.reproduce_stage(out, quick, workers=workers or default_workers())
    stages["ablation_s"] = time.perf_counter() - t0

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
        "git_commit": git_commit(),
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
        "ablation": ablation_entry,
        "timing": {"source": fig4["source"], "note": fig4["note"]},
        "harness": {"ran": h["ran"], "note": h["note"], **harness_summary(h.get("report"))},
        "stages": stages,
        # What a faulted or stopped run means for the result (the command line exits 5 or 3):
        # the Table III runs by name, the fair evaluation's and the ablation's runs by count.
        "stopped_early": [{"run": lg.name, "reason": lg.meta["error"]} for lg in logs if lg.meta["error"]],
        "faults": [{"run": lg.name, "reason": str(lg.meta.get("fault_reason") or "status fault")} for lg in faulted_runs(logs)]
        + [{"run": f"{what} ({n} run{'s' if n > 1 else ''})", "reason": "a controller faulted (fault column of its table)"}
           for what, n in (("the fair evaluation", fair_entry.get("faults", 0)), ("the ablation", ablation_entry.get("faults", 0))) if n],
    }
    stages["total_s"] = time.perf_counter() - t_all
    report.write_report(out, manifest)
    stages["total_s"] = time.perf_counter() - t_all
    write_manifest(out, manifest)  # last: the directory is complete
    return manifest

