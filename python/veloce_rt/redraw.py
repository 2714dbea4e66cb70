"""``veloce-rt plot DIR``: every figure of a result directory drawn again from its saved logs
and JSON, without running anything, then the report of a reproduce directory.

Works on the output of reproduce, compare, simulate and sweep; refuses an incomplete
directory (``resultdir.check_complete``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Callable

from . import plots, report, sweep
from .jsonable import read_json
from .reproduce import FALLBACK_SOURCE
from .resultdir import check_complete, load_logs

#: timing.json sources whose Fig. 4 is the fallback on bench's timings ("veloce_rt.experiments..."
#: in directories written before the Python layer was split).
FALLBACK_SOURCES = (FALLBACK_SOURCE, "veloce_rt.experiments.bench")


def redraw(out_dir: Any, log: Callable[[str], None] = print) -> list[Path]:
    """Re-draws every figure of a result directory from its saved logs and JSON (no run), then
    the report. Returns the paths of the figures."""
    out = Path(out_dir)
    if out.is_dir() and (out / "sweep.json").exists() and not (out / "logs").is_dir():
        check_complete(out, "plot")
        figures = sweep.plot_results(read_json(out / "sweep.json", "plot"), out)
        log(f"plot: redrew {len(figures)} figures in {out}")
        return figures
    manifest = check_complete(out, "plot")
    if not (out / "logs").is_dir() or not any((out / "logs").glob("*.npz")):
        raise ValueError(f"plot: {out} has no logs/*.npz (the output of veloce-rt reproduce, compare or simulate)")
    main = manifest.get("main_runs")
    logs = load_logs(out, main) if main else load_logs(out)
    table = read_json(out / "table3.json", "plot") if (out / "table3.json").exists() else None
    figures = plots.paper_figures(logs, out, table=table)
    tj = out / "timing.json"
    if tj.exists():
        data = read_json(tj, "plot")
        if str(data.get("source", "")).startswith(FALLBACK_SOURCES):
            figures.append(plots.fig4_timing_fallback(data, out / "fig4_timing.png"))
        elif "runs" in data:  # the NLopt comparison of veloce_rt.timing
            figures.append(plots.fig4_timing(data, out / "fig4_timing.png"))
        else:
            figures.append(plots.fig4_timing_generic(data, out / "fig4_timing.png"))
    sweep_json = out / "sweep.json"
    if sweep_json.exists():
        figures += sweep.plot_results(read_json(sweep_json, "plot"), out)
    if manifest.get("command") == "reproduce":
        report.write_report(out)
    log(f"plot: redrew {len(figures)} figures in {out}")
    return figures
