"""Table III and the comparison table: rows of RMSE figures and improvements, and their Markdown.

- ``table3(logs)``: Table III (RMSE of seed eq. 14-16 and the improvements over PD) beside the
  paper's figures, with the extra rows (ablation and robustness variants) and the same
  figures against the true state; ``table3_markdown`` writes it as table3.md.
- ``comparison_rows(logs)`` and ``comparison_markdown``: the table of ``veloce-rt compare``
  and ``simulate``, improvements over the first run.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from .formatting import fmt_number, fmt_pct
from .jsonable import finite_or_none
from .runs import METRIC_LABELS, METRICS, SHORT, RunLog, improvement_pct

#: Table III of the seed (real robot): PD, Ex-Fast NMPC-PD and the improvements in %.
#: Table III of the seed (real robot): PD, Ex-Fast NMPC-PD and the improvements in %.
PAPER_TABLE3 = {
    "pd": {"rmse_tra_mm": 3.63, "rmse_rot_deg": 242.18, "rmse_q_deg": 13.29},
    "exfast": {"rmse_tra_mm": 2.33, "rmse_rot_deg": 163.04, "rmse_q_deg": 8.99},
    "improvement_pct": {"rmse_tra_mm": 35.81, "rmse_rot_deg": 32.68, "rmse_q_deg": 32.36},
}
PAPER_ROTATION_NOTE = (
    "The paper's absolute rotation figures (242.18 and 163.04 deg RMSE) are not physical: the platform "
    "rotation of the scenario spans a few tens of degrees, so an RMSE above 180 deg cannot come from "
    "tracking errors; only the paper's improvement (32.68 %) is comparable."
)
SIMULATION_NOTE = (
    "Our figures come from the simulated plant of docs/model.md section 4 (encoders of 5000 pulses/rev x4, "
    "velocity by backward difference with a low pass, friction), not from the real robot: the absolute "
    "errors are far smaller than the paper's; the improvements are what compares."
)


#: Below this reference RMSE (mm or deg) an improvement in % is meaningless (NaN): e.g. the


def controller_row(log: RunLog, reference: RunLog | None) -> dict[str, Any]:
    """A Table III row: the three RMSE figures, the improvements over the reference in %,
    and the same against the true (unquantized) state."""
    m = log.metrics
    row: dict[str, Any] = {"label": log.label, "kind": log.meta["controller"]["kind"], "log": f"logs/{log.name}.npz"}
    for k in METRICS:
        row[k] = float(m[k])
    row["max_abs_torque"] = float(m.get("max_abs_torque", float("nan")))
    for k in METRICS:
        ref = reference.metrics[k] if reference is not None else m[k]
        row[f"improvement_{SHORT[k]}_pct"] = finite_or_none(improvement_pct(ref, m[k]))
    row["true_state"] = {k: float(log.meta["metrics_true"][k]) for k in METRICS}
    row["compute"] = log.meta.get("compute", {})
    row["error"] = log.meta.get("error", "")
    row.update(fault_fields(log))
    ts = log.meta.get("time_scaling") or {}
    if ts.get("enabled"):
        row["time_scaling"] = {**ts, "path_rmse_tra_mm": float(log.meta["run_metrics"]["path_rmse_tra_mm"])}
    return row


def fault_fields(log: RunLog) -> dict[str, Any]:
    """The run's controller faults: steps in ControllerStatus.FAULT, the first one's time and
    reason (a log written before they were recorded: none)."""
    return {
        "fault_steps": int(log.meta.get("fault_steps", 0)),
        "fault_time": log.meta.get("fault_time"),
        "fault_reason": str(log.meta.get("fault_reason", "")),
    }


def faulted_runs(logs: Sequence[RunLog]) -> list[RunLog]:
    """The runs whose controller faulted at least once."""
    return [lg for lg in logs if fault_fields(lg)["fault_steps"] > 0 or lg.meta.get("faulted")]


def table3(logs: Sequence[RunLog]) -> dict[str, Any]:
    """Table III from the logs of reproduce (meta 'variant' and controller kind per log).

    ``controllers``: the nominal plant's rows; ``variants``: every plant's rows (nominal included);
    ``improvement_pct``: Ex-Fast over PD on the nominal plant; ``gain_split``: the share of
    that gain the ablation (PD on the observer, no NMPC) already gets."""
    by_variant: dict[str, dict[str, RunLog]] = {}
    for log in logs:
        by_variant.setdefault(log.meta.get("variant", "nominal"), {})[log.meta["controller"]["kind"]] = log
    variants: dict[str, Any] = {}
    for key, group in by_variant.items():
        ref = group.get("pd")
        variants[key] = {
            "description": next(iter(group.values())).meta.get("variant_description", key),
            "plant": next(iter(group.values())).meta["plant"],
            "controllers": {kind: controller_row(log, ref) for kind, log in group.items()},
        }
    main_key = "nominal" if "nominal" in variants else next(iter(variants))
    main = variants[main_key]["controllers"]
    out: dict[str, Any] = {
        "title": "Table III: performance comparison of the proposed controller and the standard PD",
        "plant": variants[main_key]["plant"],
        "scenario": next(iter(by_variant[main_key].values())).meta["scenario"],
        "controllers": main,
    }
    if "pd" in main and "exfast" in main:
        out["improvement_pct"] = {k: main["exfast"][f"improvement_{SHORT[k]}_pct"] for k in METRICS}
    if {"pd", "exfast", "pd_observer"} <= set(main):
        split = {}
        for k in METRICS:
            gain = main["pd"][k] - main["exfast"][k]
            obs = main["pd"][k] - main["pd_observer"][k]
            split[k] = {
                "observer_share_pct": finite_or_none(100.0 * obs / gain) if gain != 0 else None,
                "nmpc_share_pct": finite_or_none(100.0 * (gain - obs) / gain) if gain != 0 else None,
            }
        out["gain_split"] = split
    out["variants"] = variants
    out["paper"] = {**PAPER_TABLE3, "note": PAPER_ROTATION_NOTE}
    out["notes"] = [SIMULATION_NOTE, PAPER_ROTATION_NOTE]
    return out


def table3_markdown(table: Mapping[str, Any]) -> str:
    """Table III as Markdown: ours beside the paper's, then the extra rows."""
    main = table["controllers"]
    lines = ["# Table III: Ex-Fast NMPC-PD vs standard PD", ""]
    lines.append(f"Scenario: {table['scenario'].get('description', '')}. Plant: {table['plant'].get('description', '')}.")
    lines.append("Errors are desired - measured (forward kinematics of the encoders), eq. (14)-(16).")
    lines.append("")
    if "pd" in main and "exfast" in main:
        lines += [
            "| Performance | Standard PD | Ex-Fast NMPC-PD | Improvement | Paper: PD | Paper: Ex-Fast | Paper: improvement |",
            "|---|---:|---:|---:|---:|---:|---:|",
        ]
        for k in METRICS:
            lines.append(
                f"| {METRIC_LABELS[k]} | {fmt_number(main['pd'][k], 4)} | {fmt_number(main['exfast'][k], 4)} | "
                f"{fmt_pct(main['exfast'][f'improvement_{SHORT[k]}_pct'])} | {PAPER_TABLE3['pd'][k]:.2f} | "
                f"{PAPER_TABLE3['exfast'][k]:.2f} | {PAPER_TABLE3['improvement_pct'][k]:.2f} % |"
            )
        lines.append("")
    lines.append("Notes:")
    lines.append("")
    for note in table.get("notes", []):
        lines.append(f"- {note}")
    if "gain_split" in table:
        g = table["gain_split"]
        shares = ", ".join(
            f"{SHORT[k]} {fmt_number(g[k]['observer_share_pct'], 0)} % / {fmt_number(g[k]['nmpc_share_pct'], 0)} %" for k in METRICS
        )
        lines.append(
            "- Where the gain comes from (share of the PD -> Ex-Fast RMSE reduction obtained by the observer alone, "
            f"i.e. the ablation 'PD on observer', / by the NMPC term on top): {shares}."
        )
    lines += ["", "## Extra rows: ablation and robustness", ""]
    lines.append("Improvements are over the standard PD on the same plant.")
    lines.append("")
    lines += [
        "| Plant | Controller | RMSE_tra [mm] | RMSE_rot [deg] | RMSE_q [deg] | Impr. tra | Impr. rot | Impr. q | max abs torque [N m] | faults |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for v in table["variants"].values():
        for kind, row in v["controllers"].items():
            lines.append(
                f"| {v['description']} | {row['label']} | {fmt_number(row['rmse_tra_mm'], 4)} | {fmt_number(row['rmse_rot_deg'], 4)} | "
                f"{fmt_number(row['rmse_q_deg'], 4)} | {fmt_pct(row['improvement_tra_pct']) if kind != 'pd' else '-'} | "
                f"{fmt_pct(row['improvement_rot_pct']) if kind != 'pd' else '-'} | "
                f"{fmt_pct(row['improvement_q_pct']) if kind != 'pd' else '-'} | {fmt_number(row['max_abs_torque'], 2)} | "
                f"{row.get('fault_steps', 0)} |"
            )
    lines += ["", "## The same against the true state (no encoder quantization in the error)", ""]
    lines += ["| Plant | Controller | RMSE_tra [mm] | RMSE_rot [deg] | RMSE_q [deg] | faults |", "|---|---|---:|---:|---:|---:|"]
    for v in table["variants"].values():
        for row in v["controllers"].values():
            t = row["true_state"]
            lines.append(
                f"| {v['description']} | {row['label']} | {fmt_number(t['rmse_tra_mm'], 5)} | {fmt_number(t['rmse_rot_deg'], 5)} | "
                f"{fmt_number(t['rmse_q_deg'], 5)} | {row.get('fault_steps', 0)} |"
            )
    errors = [(k, kind, row["error"]) for k, v in table["variants"].items() for kind, row in v["controllers"].items() if row["error"]]
    if errors:
        lines += ["", "Runs that stopped early:", ""]
        lines += [f"- {k} / {kind}: {e}" for k, kind, e in errors]
    faults = [(k, kind, row["fault_reason"]) for k, v in table["variants"].items() for kind, row in v["controllers"].items()
              if row.get("fault_steps", 0) > 0]  # fmt: skip
    if faults:
        lines += ["", "Runs whose controller faulted (their figures are of an uncontrolled robot):", ""]
        lines += [f"- {k} / {kind}: {e}" for k, kind, e in faults]
    return "\n".join(lines) + "\n"



def comparison_rows(logs: Sequence[RunLog]) -> list[dict[str, Any]]:
    """One row per run: RMSE figures, improvements over the first run, torque, timing, faults
    (fault_steps: steps the controller was in ControllerStatus.FAULT)."""
    return [controller_row(lg, logs[0]) | {"name": lg.name, "mean_iterations": lg.meta["mean_iterations"]} for lg in logs]


def comparison_markdown(rows: Sequence[Mapping[str, Any]], reference_label: str) -> str:
    """The table of compare and simulate: one row per run, improvements over the first."""
    lines = [
        "| controller | RMSE_tra [mm] | RMSE_rot [deg] | RMSE_q [deg] | impr. tra | impr. rot | impr. q | max abs torque [N m] | median step [us] | p99 step [us] | mean iterations | faults |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for i, r in enumerate(rows):
        imp = ["-"] * 3 if i == 0 else [fmt_pct(r[f"improvement_{SHORT[k]}_pct"]) for k in METRICS]
        c = r.get("compute", {})
        lines.append(
            f"| {r['label']} | {fmt_number(r['rmse_tra_mm'], 4)} | {fmt_number(r['rmse_rot_deg'], 4)} | {fmt_number(r['rmse_q_deg'], 4)} | "
            f"{imp[0]} | {imp[1]} | {imp[2]} | {fmt_number(r['max_abs_torque'], 2)} | {fmt_number(c.get('median_us'), 2)} | "
            f"{fmt_number(c.get('p99_us'), 2)} | {fmt_number(r['mean_iterations'], 2)} | {r.get('fault_steps', 0)} |"
        )
    if len(rows) > 1:
        lines.append("")
        lines.append(f"Improvements are over {reference_label}, (reference - other) / reference.")
    scaled = [r for r in rows if "time_scaling" in r]
    if scaled:
        lines += ["", "Time scaling (docs/time_scaling.md): the errors above are against the governed reference.", "",
                  "| controller | time lost [s] | cycle / time-optimal bound [s] | min s' | slowed [%] | path error RMS [mm] | governor step p50 [us] |",
                  "|---|---:|---:|---:|---:|---:|---:|"]  # fmt: skip
        for r in scaled:
            t = r["time_scaling"]
            cycle = t["nominal_duration_s"] + t["time_lost_s"]
            lines.append(f"| {r['label']} | {fmt_number(t['time_lost_s'], 4)} | {fmt_number(cycle, 4)} / {fmt_number(t['time_optimal_duration_s'], 4)} | "
                         f"{fmt_number(t['min_path_speed'], 3)} | {fmt_number(100.0 * t['slowed_share'], 3)} | "
                         f"{fmt_number(t['path_rmse_tra_mm'], 3)} | {fmt_number(t['compute_p50_us'], 2)} |")  # fmt: skip
    return "\n".join(lines) + "\n"

