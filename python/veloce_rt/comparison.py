"""``veloce-rt simulate`` and ``compare``: controllers side by side on one plant and scenario.

``compare(controllers, plant, scenario, out_dir)`` runs them (the first is the reference of
the improvements), prints the table and, with ``out_dir``, writes logs/*.npz,
<command>.json, <command>.md, the figures and manifest.json, so that ``veloce-rt plot``
redraws them.
"""

from __future__ import annotations

import datetime as _dt
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, Callable

from . import atomic, plots
from .config import ControllerSpec, PlantSpec, ScenarioSpec
from .jsonable import plain
from .machine import machine_info
from .resultdir import prepare_out_dir, write_manifest, write_or_mark
from .runs import Case, RunLog, build_cases, run_many
from .tables import comparison_markdown, comparison_rows


def unique_names(specs: Sequence[ControllerSpec]) -> list[str]:
    """Run names from the controller kinds: pd, exfast, exfast_2, ..."""
    names: list[str] = []
    for s in specs:
        base = s.kind
        name, i = base, 2
        while name in names:
            name, i = f"{base}_{i}", i + 1
        names.append(name)
    return names



def compare(
    controllers: Sequence[ControllerSpec],
    plant: PlantSpec | None = None,
    scenario: ScenarioSpec | None = None,
    out_dir: Any = None,
    command: str = "compare",
    seed: int = 0,
    progress: bool = True,
    workers: int | None = None,
    figures: bool = True,
    log: Callable[[str], None] = print,
    log_every: int = 1,
    keep_arrays: bool = True,
) -> dict[str, Any]:
    """Runs the controllers side by side on one plant and scenario and prints the table; with
    out_dir, writes logs/*.npz, <command>.json, <command>.md, the figures and manifest.json
    (so ``veloce-rt plot out_dir`` redraws them). Returns {'rows', 'logs', 'markdown'}.
    keep_arrays=False (with out_dir; what the command line passes): the returned logs keep their
    meta only, their arrays are freed once saved and reduced for the figures, before matplotlib
    is imported (docs/experiments.md, "Memory")."""
    if not controllers:
        raise ValueError(f"{command}: no controller given")
    plant = plant or PlantSpec()
    scenario = scenario or ScenarioSpec()
    names = unique_names(controllers)
    cases = [Case(n, c, plant, scenario, log_every=log_every) for n, c in zip(names, controllers)]
    built = build_cases(cases)  # once, and run: a bad setting fails before anything is printed
    out = prepare_out_dir(out_dir) if out_dir is not None else None  # a bad --out fails before the runs
    log(f"{command}: {len(cases)} run(s) on the {scenario.describe()}; plant: {plant.describe()}")
    logs = run_many(cases, workers=workers, progress=progress, desc=command, built=built) if out is None else (
        write_or_mark(out, lambda: run_many(cases, workers=workers, progress=progress, desc=command, built=built)))  # fmt: skip
    rows = comparison_rows(logs)
    md = comparison_markdown(rows, logs[0].label)
    log(md)
    for lg in logs:
        if lg.meta["error"]:
            log(f"{command}: warning: the run of {lg.label} stopped early: {lg.meta['error']}")
    if out is not None:
        write_or_mark(out, lambda: write_comparison(out, command, logs, rows, md, scenario, plant, seed, figures, log, keep_arrays))
    return {"rows": rows, "logs": logs, "markdown": md}


def write_comparison(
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
    keep_arrays: bool = True,
) -> None:
    """The files of compare's out_dir (see the module's doc), manifest.json last. In this
    order, so that a long run's log is freed before the figures are drawn: the logs are saved,
    reduced to what the figures draw (plots.figure_logs), and with keep_arrays=False freed;
    then matplotlib is imported and the figures drawn from the reductions."""
    (out / "logs").mkdir(parents=True, exist_ok=True)
    for lg in logs:
        lg.save(out / "logs" / f"{lg.name}.npz")
    doc = {"scenario": scenario.to_dict(), "plant": plant.to_dict(), "seed": seed, "rows": rows}
    atomic.write_json(out / f"{command}.json", plain(doc))
    atomic.write_text(out / f"{command}.md", f"# veloce-rt {command}\n\n{scenario.describe()}; plant: {plant.describe()}.\n\n{md}")
    drawn = plots.figure_logs(logs) if figures else []
    if not keep_arrays:
        for lg in logs:
            lg.arrays = {}  # the views of the C++ log go, and with them the log itself
    paths = plots.paper_figures(drawn, out) if figures else []
    del drawn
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
