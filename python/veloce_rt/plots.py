"""The figures, drawn from saved run logs and JSON only (matplotlib).

The paper's figures: Fig. 5 (desired trajectory in 3D), Fig. 6 (Cartesian and joint
tracking), Fig. 7-8 (Cartesian and joint errors), Fig. 9-10 (their zoom on [7.5, 12] s),
Fig. 11 (torques of each controller) and Fig. 4 (computation time); plus Fig. 12, the
extra rows of Table III (ablation and robustness) as bars.

Every function takes logs (``runs.RunLog``) or plain dicts and a path, writes one PNG
and returns its path. Long series are drawn through a min/max envelope (veloce_rt.reductions,
with the RMS and moving mean of the legends and Fig. 11) so that a 13 s run
at 10 kHz keeps its peaks without drawing 130 000 points per line. ``paper_figures`` first
reduces each log to what Fig. 5-11 draw (``figure_log``: min/max envelopes of every drawn
line, the 10 ms torque mean and the RMS in the legends computed on the whole log), so a caller
can free a long log before matplotlib is imported and the figures are drawn. Figures are
``matplotlib.figure.Figure`` objects saved directly (no pyplot, no backend to choose), drawn
inside ``matplotlib.rc_context(STYLE)``: importing this module changes no global setting.
Also here: ``fig4_timing`` (the NLopt comparison of veloce_rt.timing), the fair evaluation's
Fig. 13-14, and the building blocks ``subplots``, ``save`` and ``styled`` (used by sweep.py).
"""

from __future__ import annotations

import functools
import gc
import math
import textwrap
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, TypeVar

import numpy as np

from .atomic import atomic_path
from .reductions import MAX_POINTS, decimate, envelope, moving_mean, rms_of, segments, stride  # noqa: F401 - plots.MAX_POINTS stays a name
from .runs import METRIC_LABELS, METRICS, RunLog

if TYPE_CHECKING:
    from matplotlib.figure import Figure

DPI = 110
#: Colours per controller kind; other runs take the next colours of the cycle.
COLORS = {"pd": "tab:orange", "exfast": "tab:blue", "pd_observer": "tab:green", "nlopt": "tab:purple", "classical": "tab:brown"}
CYCLE = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown", "tab:pink", "tab:gray"]
#: The zoom window of the paper's Fig. 9 and 10 [s], within its 13 s scenario.
ZOOM = (7.5, 12.0)
PAPER_DURATION = 13.0
#: Points per line of Fig. 6-11 (``figure_log``): 2 000 min/max pairs over the run, and as many
#: again inside the zoom window; more than the ~1 400 pixel columns of the widest axes, so every
#: spike keeps its pixel. A 600 000-row log becomes 8 000 rows a line.
FIGURE_POINTS = 4000
#: Real samples of the desired path kept for the 3D Fig. 5 (a stride, not an envelope: its
#: points must lie on the path).
PATH_POINTS = 20000
#: The control period of the 10 kHz loop [us], drawn as a line on Fig. 4.
PERIOD_US = 100.0

CART_NAMES = ("x [mm]", "y [mm]", "z [mm]", "alpha [deg]")
CART_ERR_NAMES = ("e_x [mm]", "e_y [mm]", "e_z [mm]", "e_alpha [deg]")
TO_MM_DEG = np.array([1e3, 1e3, 1e3, 180.0 / math.pi])

#: The style of every figure, applied only while one is drawn (``styled``): importing this
#: module changes no global matplotlib setting, and no backend is needed (figures are
#: ``matplotlib.figure.Figure`` objects saved directly, never pyplot's).
STYLE = {
    "figure.dpi": DPI,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "axes.titlesize": 11,
    "axes.labelsize": 9,
    "xtick.labelsize": 8,
    "ytick.labelsize": 8,
    "legend.fontsize": 8,
    "lines.linewidth": 1.0,
}

F = TypeVar("F", bound=Callable[..., Any])


def styled(draw: F) -> F:
    """Decorates a drawing function: it runs inside ``matplotlib.rc_context(STYLE)``."""

    @functools.wraps(draw)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        # matplotlib is imported where a figure is drawn, not with the package: it is most of
        # the command line's start-up time and 40 MB of its memory, and most commands draw nothing.
        import matplotlib

        with matplotlib.rc_context(STYLE):
            return draw(*args, **kwargs)

    return wrapper  # type: ignore[return-value]


def subplots(nrows: int = 1, ncols: int = 1, *, figsize: tuple[float, float], **kwargs: Any) -> tuple[Figure, Any]:
    """A new figure and its axes (what ``pyplot.subplots`` returns, without pyplot's state)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize)
    return fig, fig.subplots(nrows, ncols, **kwargs)


def save(fig: Figure, path: Path, dpi: float = DPI) -> Path:
    """Writes the figure atomically, in the format of the path's suffix (png by default)."""
    path = Path(path)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format=path.suffix.lstrip(".") or "png")
    # A Figure and its artists form reference cycles, so a drawn figure (and the arrays its
    # lines hold) would wait for the cyclic collector: a command drawing seven figures of a
    # long run grew by 40 MB a figure. Clearing it frees them now.
    fig.clear()
    gc.collect()
    return path


def _colors(logs: Sequence[Any]) -> list[str]:
    out, used = [], set()
    for lg in logs:
        c = COLORS.get(lg.meta.get("controller", {}).get("kind", ""))
        if c is None or c in used:
            c = next(x for x in CYCLE if x not in used) if len(used) < len(CYCLE) else "black"
        used.add(c)
        out.append(c)
    return out


def zoom_window(logs: Sequence[Any]) -> tuple[float, float]:
    """[7.5, 12] s on runs that reach 12 s; the same fraction of a shorter run otherwise."""
    t_end = max(float(lg["t"][-1]) for lg in logs)
    if t_end >= ZOOM[1]:
        return ZOOM
    return (ZOOM[0] / PAPER_DURATION * t_end, ZOOM[1] / PAPER_DURATION * t_end)


def _column(lg: Any, key: str, j: int) -> np.ndarray:
    """Column j of a log's array, one column at a time (``RunLog.column``: a derived X, or an
    old log's error, is not built whole)."""
    return lg.column(key, j)


def figure_log(lg: Any, window: tuple[float, float] | None, max_points: int = FIGURE_POINTS) -> RunLog:
    """What Fig. 5-11 draw of one log, small: the min/max envelope (``reductions.decimate``) of t, X_d,
    q_d, X, q, their errors, tau and its 10 ms moving mean, on common rows, finer inside
    ``window`` (the zoom of Fig. 9-10); a stride of the desired path for Fig. 5; and in
    meta["figure"] the window, the legends' RMS per coordinate over the whole run and over the
    window, computed in float64 on every row of the log. Drawing from it is drawing from the
    log, to a pixel; the log itself may then be freed."""
    t = np.asarray(lg["t"])
    seg = segments(t, window, max_points)
    inside = (seg[1][0], seg[1][1]) if window is not None else (0, len(t))  # the rows in the window
    period = float(lg.meta.get("period", t[1] - t[0] if len(t) > 1 else 1e-4))
    mean_window = max(1, int(round(TORQUE_MEAN_WINDOW / period)))
    arrays: dict[str, np.ndarray] = {"t": decimate(t, seg, times=True)}
    rms: dict[str, dict[str, list[float]]] = {}
    for key in ("X_d", "q_d", "X", "q", "X_error", "q_error", "tau", "tau_mean"):
        cols = []
        for j in range(4):
            y = moving_mean(lg["tau"][:, j], mean_window) if key == "tau_mean" else _column(lg, key, j)
            if key.endswith("_error"):
                part = rms.setdefault(key, {"all": [], "window": []})
                part["all"].append(rms_of(y, 0, len(y)))
                part["window"].append(rms_of(y, *inside))
            cols.append(decimate(y, seg))
            del y  # before the next column is formed: one full column alive at a time
        arrays[key] = np.column_stack(cols)
    Xd = lg["X_d"]
    arrays["X_d_path"] = np.array(stride(Xd, PATH_POINTS))
    meta = {**lg.meta, "figure": {"window": list(window) if window is not None else None, "rms": rms, "rows": len(t)}}
    return RunLog(lg.name, meta, arrays)


def figure_logs(logs: Sequence[Any], max_points: int = FIGURE_POINTS) -> list[Any]:
    """``figure_log`` of each log not reduced yet, all on the zoom window of the set."""
    w = zoom_window(logs)
    return [lg if "figure" in lg.meta else figure_log(lg, w, max_points) for lg in logs]


def _mask(t: np.ndarray, window: tuple[float, float] | None) -> np.ndarray:
    if window is None:
        return np.ones_like(t, dtype=bool)
    return (t >= window[0]) & (t <= window[1])


def _scenario_caption(logs: Sequence[Any]) -> str:
    sc = logs[0].meta.get("scenario", {})
    plant = logs[0].meta.get("plant", {}).get("description", "")
    return f"{sc.get('description', '')}; {plant}"


# --- Fig. 5 -----------------------------------------------------------------------------


@styled
def fig5_desired_trajectory(log: Any, path: Path) -> Path:
    """The desired Cartesian trajectory in 3D, coloured by the rotation alpha, with its waypoints."""
    from matplotlib.figure import Figure
    from mpl_toolkits.mplot3d import Axes3D  # noqa: F401  (registers the 3d projection)

    # The desired path is smooth at the log's rate: a stride to ~20 000 points draws the same
    # line, and keeps matplotlib's 3D projection of a 600 000-row log from costing 100 MB.
    Xd = log.arrays["X_d_path"] if "X_d_path" in log.arrays else stride(log["X_d"], PATH_POINTS)
    Xd = Xd * TO_MM_DEG
    fig = Figure(figsize=(7.5, 6.2))
    ax = fig.add_subplot(111, projection="3d")
    ax.plot(Xd[:, 0], Xd[:, 1], Xd[:, 2], color="0.6", lw=0.8, zorder=1)
    dots = stride(Xd, 1500)
    sc = ax.scatter(dots[:, 0], dots[:, 1], dots[:, 2], c=dots[:, 3], cmap="viridis", s=4, zorder=2)
    # None for a generated preset (pick_and_place, contour): no waypoints to mark.
    wps = np.asarray(log.meta.get("scenario", {}).get("waypoints_mm_deg") or [], dtype=float)
    preset = log.meta.get("scenario", {}).get("preset", "")
    if wps.size:
        seen: dict[tuple, str] = {}
        for i, w in enumerate(wps):
            key = tuple(np.round(w, 6))
            if key in seen:
                continue
            name = ("S0" if i == 0 else f"W{i}") if preset == "paper" else f"P{i}"
            if preset == "short":
                name = ["S0", "W1", "W3", "W1"][i] if i < 4 else f"P{i}"
            seen[key] = name
            ax.scatter([w[0]], [w[1]], [w[2]], color="red", s=25, depthshade=False, zorder=3)
            ax.text(w[0], w[1], w[2] + 6, f"{name} ({w[3]:g} deg)", fontsize=8)
    ax.view_init(elev=24, azim=-35)
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_zlabel("z [mm]")
    ax.set_title("Fig. 5: desired trajectory in Cartesian space (point-to-point)")
    cb = fig.colorbar(sc, ax=ax, shrink=0.6, pad=0.1)
    cb.set_label("alpha [deg]")
    fig.tight_layout()
    return save(fig, path)


# --- Fig. 6 -----------------------------------------------------------------------------


@styled
def fig6_tracking(logs: Sequence[Any], path: Path) -> Path:
    """Desired and measured Cartesian pose (left) and joint angles (right) against time."""
    colors = _colors(logs)
    fig, axes = subplots(4, 2, figsize=(12, 9), sharex=True)
    ref = logs[0]
    t = ref["t"]
    for j in range(4):  # one column at a time: no full-size scaled copy of a log
        ax = axes[j, 0]
        ax.plot(*envelope(t, ref["X_d"][:, j] * TO_MM_DEG[j]), "k--", lw=1.4, label="desired")
        ax.set_ylabel(CART_NAMES[j])
        ax2 = axes[j, 1]
        ax2.plot(*envelope(t, np.degrees(ref["q_d"][:, j])), "k--", lw=1.4, label="desired")
        ax2.set_ylabel(f"q{j + 1} [deg]")
        for lg, c in zip(logs, colors):
            ax.plot(*envelope(lg["t"], lg["X"][:, j] * TO_MM_DEG[j]), color=c, lw=0.9, label=lg.label)
            ax2.plot(*envelope(lg["t"], np.degrees(lg["q"][:, j])), color=c, lw=0.9, label=lg.label)
    axes[0, 0].set_title("Cartesian space (measured: forward kinematics of the encoders)")
    axes[0, 1].set_title("Joint space (measured: encoders)")
    axes[-1, 0].set_xlabel("time [s]")
    axes[-1, 1].set_xlabel("time [s]")
    fig.legend(*axes[0, 0].get_legend_handles_labels(), loc="upper right", ncol=len(logs) + 1)
    fig.suptitle(f"Fig. 6: trajectory tracking versus time\n{_scenario_caption(logs)}", fontsize=11)
    fig.tight_layout()
    return save(fig, path)


# --- Fig. 7-10 --------------------------------------------------------------------------


def _errors(lg: Any, joint: bool, j: int, mask: np.ndarray) -> np.ndarray:
    """Error = desired - measured of coordinate j on the masked samples, in mm or deg (the
    log's stored error; an old log's is desired - measured)."""
    if joint:
        return np.degrees(np.asarray(_column(lg, "q_error", j)[mask], dtype=np.float64))
    return np.asarray(_column(lg, "X_error", j)[mask], dtype=np.float64) * TO_MM_DEG[j]


def _rms(lg: Any, joint: bool, j: int, window: tuple[float, float] | None, e: np.ndarray) -> float:
    """The legend's RMS over the window: figure_log's, from every row of the log, when it was
    reduced on this window; else that of the drawn samples e."""
    fig = lg.meta.get("figure")
    if fig is not None and (window is None or fig.get("window") == list(window)):
        value = fig["rms"]["q_error" if joint else "X_error"]["window" if window is not None else "all"][j]
        return math.degrees(value) if joint else value * float(TO_MM_DEG[j])
    return rms_of(e, 0, e.size)


def _error_figure(logs: Sequence[Any], path: Path, joint: bool, window: tuple[float, float] | None, title: str) -> Path:
    colors = _colors(logs)
    fig, axes = subplots(4, 1, figsize=(13, 9), sharex=True)
    names = [f"e_q{j + 1} [deg]" for j in range(4)] if joint else CART_ERR_NAMES
    for j in range(4):
        ax = axes[j]
        for lg, c in zip(logs, colors):
            m = _mask(lg["t"], window)
            e = _errors(lg, joint, j, m)
            rms = _rms(lg, joint, j, window, e)
            ax.plot(*envelope(lg["t"][m], e), color=c, lw=0.8, label=f"{lg.label} (RMS {rms:.3g})")
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_ylabel(names[j])
        ax.legend(loc="upper left", bbox_to_anchor=(1.005, 1.0), title="RMS over the window", title_fontsize=7)
    axes[-1].set_xlabel("time [s]")
    if window is not None:
        axes[-1].set_xlim(*window)
    fig.suptitle(f"{title}\n{_scenario_caption(logs)}; error = desired - measured", fontsize=11)
    fig.tight_layout()
    return save(fig, path)


@styled
def fig7_cartesian_errors(logs: Sequence[Any], path: Path) -> Path:
    return _error_figure(logs, path, False, None, "Fig. 7: Cartesian tracking errors versus time")


@styled
def fig8_joint_errors(logs: Sequence[Any], path: Path) -> Path:
    return _error_figure(logs, path, True, None, "Fig. 8: joint tracking errors versus time")


@styled
def fig9_cartesian_errors_zoom(logs: Sequence[Any], path: Path) -> Path:
    w = zoom_window(logs)
    return _error_figure(logs, path, False, w, f"Fig. 9: Cartesian tracking errors, zoom on [{w[0]:.3g}, {w[1]:.3g}] s")


@styled
def fig10_joint_errors_zoom(logs: Sequence[Any], path: Path) -> Path:
    w = zoom_window(logs)
    return _error_figure(logs, path, True, w, f"Fig. 10: joint tracking errors, zoom on [{w[0]:.3g}, {w[1]:.3g}] s")


# --- Fig. 11 ----------------------------------------------------------------------------


#: Window of the bold moving mean of Fig. 11 [s].
TORQUE_MEAN_WINDOW = 0.010


@styled
def fig11_torques(logs: Sequence[Any], path: Path) -> Path:
    """The commanded torques, one column per controller and one row per joint: every sample
    (light, min/max envelope) and their 10 ms moving mean (bold), with the saturation."""
    n = len(logs)
    fig, axes = subplots(4, n, figsize=(6.0 * n, 9.5), sharex=True, sharey=True, squeeze=False)
    joint_colors = ["tab:blue", "tab:orange", "tab:green", "tab:red"]
    for col, lg in enumerate(logs):
        tau = lg["tau"]
        t = lg["t"]
        period = float(lg.meta.get("period", t[1] - t[0] if len(t) > 1 else 1e-4))
        window = max(1, int(round(TORQUE_MEAN_WINDOW / period)))
        limit = lg.meta.get("controller_settings", {}).get("torque_limit")
        for j in range(4):
            ax = axes[j, col]
            ax.plot(*envelope(t, tau[:, j]), color=joint_colors[j], lw=0.5, alpha=0.3, label="every sample")
            mean = lg.arrays["tau_mean"][:, j] if "tau_mean" in lg.arrays else moving_mean(tau[:, j], window)
            ax.plot(*envelope(t, mean), color=joint_colors[j], lw=1.1, label=f"{TORQUE_MEAN_WINDOW * 1e3:g} ms mean")
            if isinstance(limit, (int, float)) and math.isfinite(limit):
                for sgn in (-1, 1):
                    ax.axhline(sgn * limit, color="k", ls=":", lw=1.0)
            if col == 0:
                ax.set_ylabel(f"tau{j + 1} [N m]")
            if j == 0:
                ax.set_title(f"{lg.label}: max |tau| = {np.max(np.abs(tau)):.2f} N m")
                ax.legend(loc="lower right", ncol=2)
        axes[-1, col].set_xlabel("time [s]")
    limits = [lg.meta.get("controller_settings", {}).get("torque_limit") for lg in logs]
    lim_text = f"; dotted: the controllers' saturation +/-{limits[0]:g} N m" if isinstance(limits[0], (int, float)) else ""
    fig.suptitle(f"Fig. 11: control inputs (commanded torques){lim_text}\n{_scenario_caption(logs)}", fontsize=11)
    fig.tight_layout()
    return save(fig, path)


# --- Fig. 12: the extra rows of Table III -----------------------------------------------------


@styled
def fig12_variants(table: Mapping[str, Any], path: Path) -> Path:
    """Grouped bars (log scale): each plant variant, each controller, the three RMSE figures."""
    variants = table["variants"]
    keys = list(variants)
    kinds: list[str] = []
    for v in variants.values():
        for kind in v["controllers"]:
            if kind not in kinds:
                kinds.append(kind)
    metrics = [(k, METRIC_LABELS[k]) for k in METRICS]
    fig, axes = subplots(1, 3, figsize=(15, 5.2))
    width = 0.8 / max(1, len(kinds))
    x = np.arange(len(keys))
    for ax, (metric, label) in zip(axes, metrics):
        for i, kind in enumerate(kinds):
            vals = [variants[k]["controllers"].get(kind, {}).get(metric, np.nan) for k in keys]
            vals = [v if v is not None else np.nan for v in vals]
            lbl = next((variants[k]["controllers"][kind]["label"] for k in keys if kind in variants[k]["controllers"]), kind)
            ax.bar(x + (i - (len(kinds) - 1) / 2) * width, vals, width, label=lbl, color=COLORS.get(kind, CYCLE[i % len(CYCLE)]))
        ax.set_yscale("log")
        ax.set_xticks(x)
        ax.set_xticklabels([k.replace("_", " ") for k in keys], rotation=15)
        ax.set_ylabel(label + " (log scale)")
        ax.set_title(label)
    axes[0].legend(loc="upper right")
    fig.suptitle("Fig. 12: Table III's extra rows: ablation (PD on observer) and robustness variants", fontsize=11)
    fig.tight_layout()
    return save(fig, path)


# --- Fig. 4 -----------------------------------------------------------------------------


@styled
def fig4_timing(data: Mapping[str, Any], path: Path) -> Path:
    """Log-scale bars of the median per-step time (whiskers to p99), grouped by N_p, with the
    control period as a line: the spirit of the paper's Fig. 4. ``data``: what
    ``veloce_rt.timing.compare`` writes to timing.json."""
    runs = [r for r in data["runs"] if not r["error"] and r["steps"] > 0]
    horizons = sorted({r["horizon"] for r in runs})
    keys: list[tuple] = []
    for r in runs:
        k = (r["family"], r["solver"])
        if k not in keys:
            keys.append(k)
    order = {"exfast": 0, "nlopt_parameterized": 1, "classical": 2}
    algorithms = list(data.get("algorithms") or [])
    keys.sort(key=lambda k: (order.get(k[0], 9), algorithms.index(k[1]) if k[1] in algorithms else 99, k[1]))
    import matplotlib

    blues = matplotlib.colormaps["Blues"](np.linspace(0.45, 0.9, max(1, sum(k[0] == "nlopt_parameterized" for k in keys))))
    reds = matplotlib.colormaps["Oranges"](np.linspace(0.45, 0.9, max(1, sum(k[0] == "classical" for k in keys))))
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
    fig, ax = subplots(figsize=(min(13.0, max(8.5, 3.2 + 0.25 * len(keys) * len(horizons))), 4.8))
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
    return save(fig, path, dpi=150)


@styled
def fig4_timing_fallback(data: Mapping[str, Any], path: Path) -> Path:
    """Per-step computation time (median bar, p99 and max marks, log scale) from bench rows."""
    rows = data["rows"]
    labels = [r["controller"] + (f"\nN_p={r['horizon']}" if r.get("horizon") else "") for r in rows]
    med = np.array([r["median_us"] for r in rows])
    p99 = np.array([r["p99_us"] for r in rows])
    mx = np.array([r["max_us"] for r in rows])
    fig, ax = subplots(figsize=(9, 5))
    x = np.arange(len(rows))
    colors = [COLORS.get(r.get("kind", ""), "tab:gray") for r in rows]
    ax.bar(x, med, 0.6, color=colors, label="median")
    ax.scatter(x, p99, marker="_", s=400, color="k", label="p99", zorder=3)
    ax.scatter(x, mx, marker="x", color="tab:red", label="max", zorder=3)
    ax.axhline(100.0, color="k", ls="--", lw=1.0)
    ax.text(x[-1] + 0.35, 100.0, "period 100 us", va="bottom", ha="right", fontsize=8)
    ax.axhspan(4.7, 5.9, color="tab:blue", alpha=0.12, label="paper: Ex-Fast 4.7-5.9 us")
    ax.set_yscale("log")
    ax.set_xticks(x)
    ax.set_xticklabels(labels, fontsize=8)
    ax.set_ylabel("computation time per control step [us] (log scale)")
    ax.set_title("Fig. 4: computation time per control step\n(paper: classical NMPC > 117 s per step, not shown)")
    ax.legend(loc="upper left")
    note = data.get("fallback_reason") or data.get("note", "")
    if note:
        fig.text(0.01, 0.01, "\n".join(textwrap.wrap(note, 150)), fontsize=7, color="0.3", va="bottom")
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    return save(fig, path)


@styled
def fig4_timing_generic(data: Mapping[str, Any], path: Path) -> Path:
    """Fig. 4 from a timing.json whose rows carry a median (any schema with 'rows' or 'results')."""
    rows = data.get("rows") or data.get("results") or []
    rows = [r for r in rows if isinstance(r, Mapping) and any(k in r for k in ("median_us", "median"))]
    if not rows:
        fig, ax = subplots(figsize=(8, 3))
        ax.axis("off")
        ax.text(0.5, 0.5, "timing.json has no rows with a median to draw", ha="center")
        return save(fig, path)
    norm = []
    for r in rows:
        name = str(r.get("controller") or r.get("name") or r.get("algorithm") or "?")
        if r.get("algorithm") and r.get("algorithm") not in name:
            name += f" {r['algorithm']}"
        norm.append(
            {
                "controller": name,
                "horizon": r.get("horizon"),
                "kind": r.get("kind", ""),
                "median_us": float(r.get("median_us", r.get("median", np.nan))),
                "p99_us": float(r.get("p99_us", r.get("p99", np.nan))),
                "max_us": float(r.get("max_us", r.get("max", np.nan))),
            }
        )
    return fig4_timing_fallback({"rows": norm, "note": data.get("note", "")}, path)


# --- all of them --------------------------------------------------------------------------


def paper_figures(logs: Sequence[Any], out_dir: Path, table: Mapping[str, Any] | None = None) -> list[Path]:
    """Fig. 5-11 from the given runs (the paper compares two: PD and Ex-Fast NMPC-PD), and
    Fig. 12 when a Table III with variants is given. Returns the paths. The runs are reduced
    to ``figure_log`` first (those already reduced are drawn as they are)."""
    out = Path(out_dir)
    logs = figure_logs(logs)
    paths = [
        fig5_desired_trajectory(logs[0], out / "fig5_desired_trajectory.png"),
        fig6_tracking(logs, out / "fig6_tracking.png"),
        fig7_cartesian_errors(logs, out / "fig7_cartesian_errors.png"),
        fig8_joint_errors(logs, out / "fig8_joint_errors.png"),
        fig9_cartesian_errors_zoom(logs, out / "fig9_cartesian_errors_zoom.png"),
        fig10_joint_errors_zoom(logs, out / "fig10_joint_errors_zoom.png"),
        fig11_torques(logs, out / "fig11_torques.png"),
    ]
    if table is not None and len(table.get("variants", {})) > 0:
        paths.append(fig12_variants(table, out / "fig12_variants.png"))
    return paths


# --- the fair evaluation ------------------------------------------------------------------

FAIR_COLORS = {"pd": "tab:orange", "pd_ff": "tab:green", "exfast": "tab:blue", "exfast_ff": "tab:purple"}


@styled
def fig_pareto(tuned: Mapping[str, Any], path: Path) -> Path:
    """Tracking score against torque chatter of every tuning trial, each kind's Pareto front,
    its selected point and the selection's chatter budget (tuning set)."""
    fig, ax = subplots(figsize=(8.5, 5.2))
    budget = tuned.get("protocol", {}).get("chatter_budget_nm")
    labels = {"pd": "PD", "pd_ff": "PD + feedforward", "exfast": "Ex-Fast NMPC-PD", "exfast_ff": "Ex-Fast NMPC-PD + feedforward"}
    for kind, label in labels.items():
        if kind not in tuned:
            continue
        t = tuned[kind]
        c = FAIR_COLORS[kind]
        trials = t["all_trials"]
        faulted = trials.get("faulted", [False] * len(trials["tripped"]))  # (files tuned before faults were recorded)
        ok = [not (x or f) for x, f in zip(trials["tripped"], faulted)]
        ax.scatter(np.array(trials["chatter_nm"])[ok], np.array(trials["score"])[ok], s=9, color=c, alpha=0.25)
        ax.plot(t["front"]["chatter_nm"], t["front"]["score"], "-o", color=c, ms=3.5, label=f"{label}: Pareto front")
        ax.plot([t["chatter_nm"]], [t["score"]], "*", color=c, ms=14, mec="black", label=f"{label}: selected")
    if budget:
        ax.axvline(budget, color="gray", ls="--", lw=1, label=f"chatter budget {budget:g} N m")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("torque chatter: RMS of the torque change per period [N m] (log)")
    ax.set_ylabel("tracking score (1 = Table II's PD; true-state RMSE) (log)")
    ax.set_title("Error against chatter of every tuning trial (tuning set, realistic robot)")
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5))
    fig.tight_layout()
    return save(fig, path)


@styled
def fig_convergence(tuned: Mapping[str, Any], path: Path) -> Path:
    """Each kind's best score within the chatter budget against the number of trials: where the
    search flattened (tuning.convergence)."""
    fig, ax = subplots(figsize=(8.5, 4.8))
    labels = {"pd": "PD", "pd_ff": "PD + feedforward", "exfast": "Ex-Fast NMPC-PD", "exfast_ff": "Ex-Fast NMPC-PD + feedforward"}
    for kind, label in labels.items():
        conv = tuned.get(kind, {}).get("convergence")
        if not conv:
            continue
        curve = np.asarray(conv["best_within_budget"], dtype=float)
        n = np.arange(1, curve.size + 1)
        flat = "flattened" if conv["flattened"] else "not flattened"
        ax.step(n, curve, where="post", color=FAIR_COLORS[kind], label=f"{label} ({flat}; within 1 % from trial {conv['trials_needed']})")
    ax.set_yscale("log")
    ax.set_xlabel("trials")
    ax.set_ylabel("best score within the chatter budget (log)")
    ax.set_title("Convergence of the tuning searches (tuning set, realistic robot)")
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    return save(fig, path)


@styled
def fig_speed(table: Mapping[str, Any], path: Path) -> Path:
    """True-state RMSE_tra of each controller, and the candidate's improvement over each tuned
    baseline above the floor (95 % CI, what the verdict judges), against the peak acceleration
    of the pick-and-place cycle: the paper's
    ±8 N m series (solid) and, where the table has it, the series with the drives' real torque
    (dashed, its own tuned controllers)."""
    fig, (a1, a2) = subplots(1, 2, figsize=(12, 4.6))
    fast = table.get("fast_series") or {}
    all_series = [("±8 N m", "-", table["speed"], table["labels"])]
    if fast.get("speed"):
        all_series.append((f"±{fast['torque_limit_nm']:g} N m", "--", fast["speed"], fast["labels"]))
    colors: dict[str, str] = {}
    for tag, ls, speeds, labels in all_series:
        g = np.array([s["peak_acceleration_g"] for s in speeds])
        names = list(speeds[0]["summary"]["controllers"]) if speeds else []
        for n in names:
            c = colors.setdefault(n, CYCLE[len(colors) % len(CYCLE)])
            y = [s["summary"]["controllers"][n]["true_rmse_tra_mm"]["mean"] for s in speeds]
            y = [np.nan if v is None else v for v in y]
            trips = [s["summary"]["controllers"][n]["trips"] for s in speeds]
            a1.plot(g, y, ls, marker="o", color=c, label=f"{labels[n]}, {tag}")
            for gx, yv, tr in zip(g, y, trips):
                if tr:
                    a1.annotate(f"{tr} trip(s)", (gx, yv if np.isfinite(yv) else 0), fontsize=7, color=c)
        pairs = [(cand, b) for cand in table["candidates"] for b in ("pd_tuned", "pd_ff_tuned")]
        for j, (cand, b) in enumerate(pairs):
            m, lo, hi = [], [], []
            for s in speeds:
                ci = s["summary"]["improvement_pct"].get(cand, {}).get(b, {}).get("above_floor_rmse_tra_mm", {})
                m.append(np.nan if ci.get("mean") is None else ci["mean"])
                lo.append(np.nan if ci.get("lo") is None else ci["lo"])
                hi.append(np.nan if ci.get("hi") is None else ci["hi"])
            if all(np.isnan(m)):
                continue
            m, lo, hi = map(np.array, (m, lo, hi))
            err = np.vstack([np.nan_to_num(m - lo), np.nan_to_num(hi - m)])
            a2.errorbar(g + 0.02 * j, m, yerr=err, fmt=ls, marker="o", capsize=3, label=f"{labels[cand]} over {labels[b]}, {tag}")
    a1.set_yscale("log")
    a1.set_xlabel("peak acceleration of the cycle [g]")
    a1.set_ylabel("true-state RMSE_tra [mm] (log)")
    a1.set_title("Tracking error against speed")
    a1.legend(fontsize=6)
    for goal in table.get("goals", {}).values():
        a2.axhline(goal, color="gray", ls=":", lw=1)
    a2.axhline(0.0, color="black", lw=0.8)
    a2.set_xlabel("peak acceleration of the cycle [g]")
    a2.set_ylabel("improvement of RMSE_tra above the floor [%] (95 % CI)")
    a2.set_title("Improvement of the tuned Ex-Fast NMPC-PD (paired per seed)")
    a2.legend(fontsize=6)
    fig.tight_layout()
    return save(fig, path)
