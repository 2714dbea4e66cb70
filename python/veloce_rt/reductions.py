"""The reductions the figures draw through, pure numpy: the min/max decimation of a long series
(``segments``, ``kept_rows``, ``decimate``, ``envelope``), a stride of its real samples
(``stride``), its RMS (``rms_of``) and its centred moving mean (``moving_mean``).

They shape what a figure draws (and the RMS its legend prints), not what a table reports: the
metrics come from the C++ loop (``SimResult.metrics()``). plots.py draws through them; they never
import matplotlib, so a log can be reduced, and freed, before a figure is drawn.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

#: Points per line of an ``envelope`` by default.
MAX_POINTS = 12000


def envelope(t: np.ndarray, y: np.ndarray, max_points: int = MAX_POINTS) -> tuple[np.ndarray, np.ndarray]:
    """At most ~max_points samples of (t, y) keeping each bucket's min and max, in order, at
    their own times (``kept_rows`` on the whole run)."""
    if len(t) <= max_points:
        return t, y
    rows = kept_rows(y, segments(t, None, max_points))
    return t[rows], y[rows]


def segments(t: np.ndarray, window: tuple[float, float] | None, max_points: int) -> list[tuple[int, int, int]]:
    """The segments of the decimation of a run of times t: (first row, end row, rows per bin) of
    the run outside the window, binned for the whole
    run's max_points, and inside it, binned for max_points in the window alone."""
    n = len(t)

    def per_bin(rows: int) -> int:
        return 1 if rows <= max_points else int(math.ceil(2.0 * rows / max_points))

    if window is None:
        return [(0, n, per_bin(n))]
    a, b = int(np.searchsorted(t, window[0], "left")), int(np.searchsorted(t, window[1], "right"))
    return [(0, a, per_bin(n)), (a, b, per_bin(b - a)), (b, n, per_bin(n))]


def kept_rows(y: np.ndarray, segs: Sequence[tuple[int, int, int]], ends: bool = False) -> np.ndarray:
    """The rows the min/max decimation keeps, in order: per bin of each segment of segs, the rows of
    y's min and max in the order they occur (ends: the bin's first and last row); every row
    after the last whole bin of a segment. The one decimator of the figures."""
    out = []
    for lo, hi, k in segs:
        m = (hi - lo) // k if k > 1 else 0
        if m:
            start = lo + k * np.arange(m)
            if ends:
                first, last = start, start + (k - 1)
            else:
                b = y[lo : lo + m * k].reshape(m, k)  # a view, also of a strided column: no copy
                i_min, i_max = b.argmin(axis=1), b.argmax(axis=1)
                first, last = start + np.minimum(i_min, i_max), start + np.maximum(i_min, i_max)
            out.append(np.column_stack([first, last]).ravel())
        out.append(np.arange(lo + m * k, hi))
    return np.concatenate(out) if out else np.zeros(0, dtype=np.intp)


def decimate(y: np.ndarray, segs: Sequence[tuple[int, int, int]], times: bool = False) -> np.ndarray:
    """y decimated (``kept_rows``): per bin of each segment, its first and last time (times) or the min and max of y in the
    order they occur; the rows after the last whole bin of a segment as they are."""
    return y[kept_rows(y, segs, ends=times)]


def stride(y: np.ndarray, points: int) -> np.ndarray:
    """Every k-th row of y, k = len(y) // points (at least 1): up to twice ``points`` real
    samples (every row of a shorter y), for a line whose drawn points must lie on it (a path in
    3D), which an envelope's need not."""
    return y[:: max(1, len(y) // points)]


def rms_of(y: np.ndarray, lo: int, hi: int, chunk: int = 1 << 16) -> float:
    """RMS of y[lo:hi] in float64, 64 k rows at a time (no float64 copy of a float32 column)."""
    if hi <= lo:
        return float("nan")
    total = 0.0
    for a in range(lo, hi, chunk):
        c = np.asarray(y[a : min(a + chunk, hi)], dtype=np.float64)
        total += float(np.dot(c, c))
    return math.sqrt(total / (hi - lo))


def moving_mean(y: np.ndarray, window: int) -> np.ndarray:
    """Centred moving mean over `window` samples (shorter at the ends): the mean of
    y[i - window // 2 : i + window - window // 2]. Differences of one float64 cumulative sum,
    formed on slices (index arrays for the few rows at the ends only): a 600 000-row column
    costs two float64 columns, not eight."""
    n = len(y)
    if window <= 1 or n < window:
        return y
    c = np.empty(n + 1)
    c[0] = 0.0
    np.cumsum(y, dtype=np.float64, out=c[1:])
    half = window // 2
    right = window - half
    out = np.empty(n)
    inner = out[half : n - right + 1]  # full windows: c[i + right] - c[i - half]
    np.subtract(c[window:], c[: n - window + 1], out=inner)
    inner /= window
    ends = np.r_[0:half, n - right + 1 : n]
    lo, hi = np.clip(ends - half, 0, n), np.clip(ends + right, 0, n)
    out[ends] = (c[hi] - c[lo]) / (hi - lo)
    return out
