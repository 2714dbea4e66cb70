"""``veloce-rt plot DIR``: every figure of a result directory drawn again from its saved logs
and JSON, without running anything, then the report of a reproduce directory.

Works on the output of reproduce, compare, simulate and sweep; refuses an incomplete
directory (``resultdir.check_complete``).
"""

from __future__ import annotations

import contextlib
import sys
import warnings
from collections.abc import Iterator
from pathlib import Path
from typing import Any, Callable

import numpy as np

from . import plots, report, sweep
from .jsonable import read_json
from .reproduce import FALLBACK_SOURCE
from .resultdir import check_complete, listed_logs
from .runs import RunLog

#: timing.json sources whose Fig. 4 is the fallback on bench's timings ("veloce_rt.experiments..."
#: in directories written before the Python layer was split).
FALLBACK_SOURCES = (FALLBACK_SOURCE, "veloce_rt.experiments.bench")


def _stderr(line: str) -> None:
    print(line, file=sys.stderr)


def _manifest_logs(out: Path, manifest: dict[str, Any]) -> list[RunLog]:
    """The logs to draw: those the manifest names (main_runs, else every run), each one checked
    a valid log inside the directory (check_complete checked where they lie)."""
    if not manifest.get("runs"):
        raise ValueError(f"plot: {out}/manifest.json lists no runs; the directory is corrupted: run the command again")
    by_name = {r.get("name", Path(r["file"]).stem): r["file"] for r in manifest["runs"] if "file" in r}
    main = manifest.get("main_runs") or list(by_name)
    if not isinstance(main, list) or any(not isinstance(n, str) or n not in by_name for n in main):
        raise ValueError(f"plot: {out}/manifest.json: main_runs {main!r:.80} names a run it does not list; the directory "
                         "is corrupted: run the command again")  # fmt: skip
    listed = listed_logs(out, manifest)  # resolved, each inside out (ValueError otherwise)
    files = dict(zip([r["file"] for r in manifest["runs"] if "file" in r], listed))
    return [RunLog.load(files[by_name[n]]) for n in main]


def _finite_or_warned(logs: list[RunLog], warn: Callable[[str], None]) -> list[RunLog]:
    """Logs holding NaN or inf (a diverged run) are drawn with gaps there, after one warning
    line: an inf would otherwise stretch an axis to nothing, and numpy warn on every figure."""
    bad = {lg.name: lg.nonfinite_columns() for lg in logs}
    bad = {n: cols for n, cols in bad.items() if cols}
    if not bad:
        return logs
    what = "; ".join(f"{n} ({', '.join(cols)})" for n, cols in bad.items())
    warn(f"veloce-rt plot: warning: non-finite values (NaN or inf) drawn as gaps in {what}")
    out = []
    for lg in logs:
        arrays = {k: np.where(np.isfinite(a), a, np.nan) if a.dtype.kind == "f" else a for k, a in lg.arrays.items()}
        out.append(RunLog(lg.name, lg.meta, arrays) if lg.name in bad else lg)
    return out


@contextlib.contextmanager
def _quiet_numpy() -> Iterator[None]:
    """No numpy RuntimeWarning lines (all-NaN slices, inf - inf) under the one warning above."""
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        yield


def redraw(out_dir: Any, log: Callable[[str], None] = print, warn: Callable[[str], None] = _stderr) -> list[Path]:
    """Re-draws every figure of a result directory from its saved logs and JSON (no run), then
    the report. Returns the paths of the figures. The logs drawn are those the manifest lists,
    inside the directory and valid logs (ValueError otherwise); one with non-finite values is
    drawn with gaps after one ``warn`` line."""
    if isinstance(out_dir, (str, bytes)) and not out_dir:  # Path("") is ".": an empty DIR is a mistake
        raise ValueError("plot: the result directory is empty (''); give the directory a command wrote")
    out = Path(out_dir)
    if out.is_dir() and (out / "sweep.json").exists() and not (out / "logs").is_dir():
        check_complete(out, "plot")
        figures = sweep.plot_results(read_json(out / "sweep.json", "plot"), out)
        log(f"plot: redrew {len(figures)} figures in {out}")
        return figures
    manifest = check_complete(out, "plot")
    if not (out / "logs").is_dir() or not any((out / "logs").glob("*.npz")):
        raise ValueError(f"plot: {out} has no logs/*.npz (the output of veloce-rt reproduce, compare or simulate)")
    logs = _manifest_logs(out, manifest)
    table = read_json(out / "table3.json", "plot") if (out / "table3.json").exists() else None
    with _quiet_numpy():
        figures = plots.paper_figures(_finite_or_warned(logs, warn), out, table=table)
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
