"""The names ``veloce_rt.experiments`` had before it was split into one module per concept;
new code imports them from where they live:

- ``veloce_rt.runs``: one run, its log and several runs in parallel;
- ``veloce_rt.tables``: Table III and the comparison table, and their Markdown;
- ``veloce_rt.bench``: per-step computation times from closed-loop runs;
- ``veloce_rt.reproduce``: the paper's experiment end to end;
- ``veloce_rt.comparison``: simulate and compare;
- ``veloce_rt.resultdir``: the output directory, its manifest and INCOMPLETE marker;
- ``veloce_rt.redraw``: ``veloce-rt plot``;
- ``veloce_rt.machine``: the machine a result came from.
"""

from __future__ import annotations

from .bench import bench, bench_markdown
from .comparison import compare, unique_names
from .machine import git_commit, machine_info
from .redraw import redraw
from .reproduce import (
    REPRODUCE_CONTROLLERS,
    REPRODUCE_LOG_EVERY,
    REPRODUCE_VARIANTS,
    TIMING_HORIZONS,
    TIMING_HORIZONS_QUICK,
    computation_time,
    harness_run,
    harness_summary,
    reproduce,
    reproduce_cases,
)
from .resultdir import INCOMPLETE, check_complete, load_logs, mark_incomplete, prepare_out_dir, read_manifest, write_manifest
from .runs import (
    IMPROVEMENT_FLOOR,
    LOG_ARRAYS,
    LOG_DERIVED,
    LOG_FLOAT32,
    METRIC_LABELS,
    METRICS,
    SHORT,
    Case,
    RunLog,
    compute_stats,
    default_workers,
    improvement_pct,
    run,
    run_many,
)
from .tables import (
    PAPER_ROTATION_NOTE,
    PAPER_TABLE3,
    SIMULATION_NOTE,
    comparison_markdown,
    comparison_rows,
    controller_row,
    table3,
    table3_markdown,
)

__all__ = [
    "IMPROVEMENT_FLOOR", "INCOMPLETE", "LOG_ARRAYS", "LOG_DERIVED", "LOG_FLOAT32", "METRICS", "METRIC_LABELS", "PAPER_ROTATION_NOTE",
    "PAPER_TABLE3", "REPRODUCE_CONTROLLERS", "REPRODUCE_LOG_EVERY", "REPRODUCE_VARIANTS", "SHORT", "SIMULATION_NOTE",
    "TIMING_HORIZONS", "TIMING_HORIZONS_QUICK", "Case", "RunLog", "bench", "bench_markdown", "check_complete",
    "compare", "comparison_markdown", "comparison_rows", "computation_time", "compute_stats", "controller_row",
    "default_workers", "git_commit", "harness_run", "harness_summary", "improvement_pct", "load_logs", "machine_info",
    "mark_incomplete", "prepare_out_dir", "read_manifest", "redraw", "reproduce", "reproduce_cases", "run", "run_many",
    "table3", "table3_markdown", "unique_names", "write_manifest",
]  # fmt: skip
