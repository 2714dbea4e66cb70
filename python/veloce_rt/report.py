"""report.html: one self-contained page (tables, and figures embedded as base64 PNG) that
puts a ``veloce-rt reproduce`` directory together; it opens offline, with nothing beside it.

It is rebuilt from the files of the directory only (table3.md/json, fair_table.md, timing.md/json,
harness.json, manifest.json, the PNGs), so ``veloce-rt plot DIR`` can redo it.
"""

from __future__ import annotations

import base64
import html
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from .atomic import write_text
from .formatting import fmt_number
from .jsonable import read_json
from .resultdir import check_complete

#: Figures in the order of the page, with captions.
#: The fair evaluation's figures (veloce_rt.fair), shown with its table.
FAIR_FIGURES = (
    ("fig13_pareto.png", "Fig. 13: tracking score against torque chatter of every tuning trial, each controller's Pareto front and its selected point."),
    ("fig14_speed.png", "Fig. 14: tracking error, and the improvement above the floor, against the pick-and-place cycle's peak acceleration, in both torque series (95 % CI)."),
    ("fig15_convergence.png", "Fig. 15: each kind's best tuning score within the chatter budget against the number of trials."),
)

FIGURES = (
    ("fig5_desired_trajectory.png", "Fig. 5: desired trajectory in Cartesian space (3D point-to-point)."),
    ("fig6_tracking.png", "Fig. 6: trajectory tracking versus time; left Cartesian space, right joint space."),
    ("fig7_cartesian_errors.png", "Fig. 7: Cartesian tracking errors versus time."),
    ("fig8_joint_errors.png", "Fig. 8: joint tracking errors versus time."),
    ("fig9_cartesian_errors_zoom.png", "Fig. 9: zoom of the Cartesian tracking errors."),
    ("fig10_joint_errors_zoom.png", "Fig. 10: zoom of the joint tracking errors."),
    ("fig11_torques.png", "Fig. 11: control inputs of both controllers."),
    ("fig12_variants.png", "Fig. 12 (not in the paper): ablation and robustness rows of Table III."),
    ("fig4_timing.png", "Fig. 4: computation time per control step."),
)

#: Widest the page may be [px]: the body's max-width plus its padding, within a 1300 px window
#: (a test reads the CSS: no width above PAGE_MAX_PX, and every image shrinks to the page).
PAGE_MAX_PX = 1300

CSS = """
*, *::before, *::after { box-sizing: border-box; }
body { font-family: -apple-system, 'Segoe UI', Helvetica, Arial, sans-serif; max-width: 1200px; margin: 2em auto;
       padding: 0 1em; color: #222; line-height: 1.45; overflow-wrap: break-word; }
img { max-width: 100%; height: auto; }
h1 { border-bottom: 2px solid #ccc; padding-bottom: .2em; }
h2 { border-bottom: 1px solid #ddd; padding-bottom: .1em; margin-top: 1.8em; }
table { border-collapse: collapse; margin: .8em 0; font-size: 0.9em; display: block; overflow-x: auto; max-width: 100%; }
th, td { border: 1px solid #ccc; padding: .25em .6em; }
th { background: #f3f3f3; }
td.num, td[style*="right"] { text-align: right; font-variant-numeric: tabular-nums; }
figure { margin: 1.2em 0; }
figure { max-width: 100%; }
figure img { max-width: 100%; height: auto; border: 1px solid #eee; }
figcaption { font-size: 0.9em; color: #555; }
.note { background: #fff8e1; border-left: 4px solid #f0c040; padding: .4em .8em; }
code, pre { background: #f6f6f6; }
code { overflow-wrap: anywhere; }
pre { padding: .6em; overflow-x: auto; font-size: 0.85em; }
"""


def _inline(text: str) -> str:
    t = html.escape(text)
    t = re.sub(r"`([^`]+)`", r"<code>\1</code>", t)
    t = re.sub(r"\*\*([^*]+)\*\*", r"<b>\1</b>", t)
    return t


def markdown_to_html(md: str, heading_offset: int = 1) -> str:
    """Our .md files (headings, pipe tables, bullets, paragraphs) as HTML, by Python-Markdown
    with its ``tables`` extension; headings move ``heading_offset`` levels down (a file's
    ``#`` under the page's own ``<h1>``). Imported here: only the report needs it."""
    import markdown
    from markdown.extensions import Extension
    from markdown.treeprocessors import Treeprocessor

    class ShiftHeadings(Treeprocessor):
        def run(self, root: Any) -> None:
            for el in root.iter():
                if re.fullmatch(r"h[1-6]", el.tag):
                    el.tag = f"h{min(6, int(el.tag[1]) + heading_offset)}"

    class Headings(Extension):
        def extendMarkdown(self, md: Any) -> None:  # noqa: N802 (Python-Markdown's name)
            md.treeprocessors.register(ShiftHeadings(md), "veloce_shift_headings", 0)

    return markdown.markdown(md, extensions=["tables", Headings()], output_format="html")


def _image(path: Path) -> str:
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    return f'<img alt="{html.escape(path.name)}" src="data:image/png;base64,{data}">'


def _flatten(d: Any, prefix: str = "", out: dict[str, Any] = None, depth: int = 0) -> dict[str, Any]:
    out = {} if out is None else out
    if isinstance(d, Mapping) and depth < 3:
        for k, v in d.items():
            _flatten(v, f"{prefix}.{k}" if prefix else str(k), out, depth + 1)
    elif isinstance(d, (str, int, float, bool)) or d is None:
        out[prefix] = d
    return out


HARNESS_STATS = (
    ("latency_us", "wake-up latency"),
    ("tet_us", "controller execution time (TET)"),
    ("plant_us", "plant simulation time"),
    ("response_us", "response time (latency + TET)"),
    ("jitter_us", "period jitter"),
)


def _num(x: Any, digits: int = 2) -> str:
    return fmt_number(x, digits) if isinstance(x, (int, float)) and not isinstance(x, bool) else html.escape(str(x))


def _harness_section(h: Mapping[str, Any]) -> str:
    if not h.get("ran"):
        return f'<p class="note">{_inline(h.get("note") or "no harness run")}</p>'
    rep = h.get("report", {})
    parts = [
        f"<p>A {h.get('duration_s', '?')} s run of Ex-Fast NMPC-PD against the plant in the real-time harness "
        "(<code>veloce_rt.harness.run</code>, period 100 us); the whole report is in <code>harness.json</code>.</p>"
    ]
    if all(k in rep for k, _ in HARNESS_STATS):
        cols = ("min", "p50", "p99", "p99_9", "p99_99", "max")
        head = "".join(f"<th>{c.replace('_', '.')} [us]</th>" for c in cols)
        body = "".join(
            f"<tr><td>{html.escape(label)}</td>" + "".join(f'<td class="num">{_num(rep[k].get(c))}</td>' for c in cols) + "</tr>"
            for k, label in HARNESS_STATS
        )
        parts.append(f"<table><tr><th>quantity</th>{head}</tr>{body}</table>")
        rt = rep.get("realtime", {})
        dl = rep.get("deadline", {})
        sysinfo = rep.get("system", {})
        facts = [
            ("scheduling", f"{rt.get('policy', '?')} priority {rt.get('priority', '?')}, mlockall "
                           f"{'ok' if rt.get('mlockall', {}).get('ok') else 'refused'}"),
            ("warnings", "; ".join(rt.get("warnings", [])) or "none"),
            ("kernel", f"{sysinfo.get('kernel', {}).get('release', '?')} ({sysinfo.get('preemption_model', '?')})"),
            ("CPU", f"{sysinfo.get('cpu_model', '?')}, {sysinfo.get('online_cpus', '?')} online"),
            ("cycles", str(rep.get("cycles", {}).get("executed", "?"))),
            ("deadline misses", f"{dl.get('misses', '?')} (rate {_num(dl.get('miss_rate'), 4)}, longest run "
                                f"{dl.get('longest_miss_run', '?')}), overruns {dl.get('overruns', '?')}"),
        ]  # fmt: skip
        parts.append("<table>" + "".join(f"<tr><th>{html.escape(k)}</th><td>{html.escape(v)}</td></tr>" for k, v in facts) + "</table>")
        parts.append(
            "<p>This is a VM shared with other work, not an xPC target: the tails of latency and jitter are the "
            "machine's, the TET is the controller's.</p>"
        )
        return "\n".join(parts)
    flat = _flatten(rep)
    rows = list(flat)[:60]
    body = "".join(f"<tr><td>{html.escape(k)}</td><td>{html.escape(str(flat[k]))}</td></tr>" for k in rows)
    parts.append(f"<table><tr><th>entry</th><th>value</th></tr>{body}</table>")
    return "\n".join(parts)


def build_report(out_dir: Any, manifest: Mapping[str, Any] | None = None) -> str:
    """The page as a string. ``manifest``: that of a run being written (its manifest.json
    comes last); None reads manifest.json of a complete directory (ValueError otherwise)."""
    out = Path(out_dir)
    if manifest is None:
        manifest = check_complete(out, "report")
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        "<title>veloce-rt: reproduction of the Ex-Fast NMPC-PD experiment</title>",
        f"<style>{CSS}</style></head><body>",
        "<h1>veloce-rt: Ex-Fast NMPC-PD vs standard PD on the VELOCE robot</h1>",
        "<p>Reproduction of Kouki, Chemori, Bouani, <i>A New Fast NMPC Scheme for Parallel Kinematic "
        "Manipulators</i>, on the simulated robot of docs/model.md (the C++ model and plant of this project), "
        "with the controller settings of the paper's Table II.</p>",
    ]
    m = manifest.get("machine", {})
    meta_rows = [
        ("created", manifest.get("created", "")),
        ("veloce_rt", m.get("veloce_rt", "")),
        ("git commit", manifest.get("git_commit", "")),
        ("machine", f"{m.get('cpu', '')}, {m.get('cores', '')} cores, {m.get('platform', '')}"),
        ("quick run", str(manifest.get("quick", False))),
        ("scenario", manifest.get("scenario", {}).get("description", "")),
        ("wall time", f"{manifest.get('stages', {}).get('total_s', float('nan')):.1f} s"),
    ]
    parts.append("<table>" + "".join(f"<tr><th>{html.escape(k)}</th><td>{html.escape(str(v))}</td></tr>" for k, v in meta_rows) + "</table>")

    if (out / "table3.md").exists():
        parts.append('<h2 id="table3">Tracking performance (Table III)</h2>')
        parts.append(markdown_to_html((out / "table3.md").read_text(), heading_offset=2))

    if (out / "fair_table.md").exists():
        parts.append('<h2 id="fair">The fair evaluation: tuned baselines, realistic robot</h2>')
        parts.append(markdown_to_html((out / "fair_table.md").read_text(), heading_offset=2))
        for name, caption in FAIR_FIGURES:
            if (out / name).exists():
                parts.append(f"<figure>{_image(out / name)}<figcaption>{html.escape(caption)}</figcaption></figure>")

    parts.append('<h2 id="figures">Figures</h2>')
    for name, caption in FIGURES:
        p = out / name
        if p.exists():
            parts.append(f"<figure>{_image(p)}<figcaption>{html.escape(caption)}</figcaption></figure>")

    parts.append('<h2 id="timing">Computation time (Fig. 4)</h2>')
    if (out / "timing.md").exists():
        parts.append(markdown_to_html((out / "timing.md").read_text(), heading_offset=2))
    else:
        parts.append('<p class="note">timing.md is missing.</p>')
    note = manifest.get("timing", {}).get("note")
    if note:
        parts.append(f'<p class="note">{_inline(note)}</p>')

    parts.append('<h2 id="harness">Real-time harness</h2>')
    h = read_json(out / "harness.json", "report") if (out / "harness.json").exists() else {"ran": False, "note": "harness.json is missing"}
    parts.append(_harness_section(h))

    runs = manifest.get("runs", [])
    if runs:
        parts.append('<h2 id="runs">Runs and logs</h2>')
        parts.append(
            "<p>Each run's arrays (t, X_d, q_d, the tracking errors X_error = X_d - X, X_true_error, q_error, "
            "q_true_error, qd, tau, tau_applied, iterations, compute_us, cost, status; RunLog.load rebuilds X, "
            "X_true, q, q_true from them) and its specs are in <code>logs/&lt;name&gt;.npz</code>; "
            "<code>veloce-rt plot DIR</code> redraws every figure from them.</p>"
        )
        rows = "".join(
            f"<tr><td><code>{html.escape(r['file'])}</code></td><td>{html.escape(str(r.get('variant', '')))}</td>"
            f"<td>{html.escape(r['label'])}</td><td class=\"num\">{r['metrics']['rmse_tra_mm']:.4f}</td>"
            f"<td class=\"num\">{r.get('wall_s', float('nan')):.2f}</td></tr>"
            for r in runs
        )
        parts.append(f"<table><tr><th>log</th><th>plant</th><th>controller</th><th>RMSE_tra [mm]</th><th>wall [s]</th></tr>{rows}</table>")
        stages = manifest.get("stages", {})
        if stages:
            parts.append(
                "<p>Stages: " + ", ".join(f"{html.escape(k[:-2])} {v:.1f} s" for k, v in stages.items() if isinstance(v, (int, float))) + ".</p>"
            )
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"


def write_report(out_dir: Any, manifest: Mapping[str, Any] | None = None) -> Path:
    """Writes report.html atomically; see build_report for ``manifest``."""
    return write_text(Path(out_dir) / "report.html", build_report(out_dir, manifest))
