"""``veloce-rt plot DIR``: every figure of a result directory drawn again from its saved logs
and JSON, without running anything, then the report of a reproduce directory.

Works on the output of reproduce, compare, simulate and sweep; refuses an incomplete
directory (``resultdir.check_complete``).
"""

from __future__ import annotations

import contextlib
import sys
import warnings
from collections.abc import Iterator, Mapping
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
    # Opened, not loaded: each array is read when a figure's reduction needs it (RunLog.open).
    return [RunLog.open(files[by_name[n]]) for n in main]


class _Finite(Mapping[str, np.ndarray]):
    """A log's arrays with NaN in place of every non-finite value, formed when an array is read
    (an opened log stays one array at a time)."""

    def __init__(self, arrays: Mapping[str, np.ndarray]) -> None:
        self._arrays = arrays

    def __getitem__(self, key: str) -> np.ndarray:
        a = self._arrays[key]
        return np.where(np.isfinite(a), a, np.nan) if a.dtype.kind == "f" else a

    def __contains__(self, key: object) -> bool:
        return key in self._arrays

    def __iter__(self) -> Iterator[str]:
        return iter(self._arrays)

    def __len__(self) -> int:
        return len(self._arrays)


def _finite_or_warned(logs: list[RunLog], warn: Callable[[str], None]) -> list[RunLog]:
    """Logs holding NaN or inf (a diverged run) are drawn with gaps there, after one warning
    line: an inf would otherwise stretch an axis to nothing, and numpy warn on every figure."""
    bad = {lg.name: lg.nonfinite_columns() for lg in logs}
    bad = {n: cols for n, cols in bad.items() if cols}
    if not bad:
        return logs
    what = "; ".join(f"{n} ({', '.join(cols)})" for n, cols in bad.items())
    warn(f"veloce-rt plot: warning: non-finite values (NaN or inf) drawn as gaps in {what}")
    return [RunLog(lg.name, lg.meta, _Finite(lg.arrays)) if lg.name in bad else lg for lg in logs]  # type: ignore[arg-type]


def _reduced(logs: list[RunLog]) -> list[RunLog]:
    """What the figures draw of each log (plots.figure_log, on the set's zoom window), one log
    at a time: each opened log's arrays are let go once it is reduced, before the next is read,
    so that ``plot`` holds at most one log's column arrays, whatever the logs' length."""
    window = plots.zoom_window(logs)
    out = []
    for lg in logs:
        out.append(plots.figure_log(lg, window))
        lg.arrays = {}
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
    logs = _finite_or_warned(_manifest_logs(out, manifest), warn)
    table = read_json(out / "table3.json", "plot") if (out / "table3.json").exists() else None
    with _quiet_numpy():
        drawn = _reduced(logs)
        del logs
        figures = plots.paper_figures(drawn, out, table=table)
    del drawn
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
