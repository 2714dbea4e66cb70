"""The result records' dicts come from their C++ field lists (docs/architecture.md, "Where to add a
result field"): every field of RunMetrics, TimeScalingMetrics, StepInfo and TrackingMetrics is a key
of its dict with the record's value, the docstrings (and so the stub) list them, and the log's
saved columns (runs.LOG_ARRAYS, LOG_FLOAT32) are the C++ log's. The harness report's side is
rt_harness/tests/test_harness_time_scaling.cpp and test_harness_statistics.cpp."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import veloce_rt as vr
from veloce_rt import _core, harness, runs

#: The checked-in stub, which scripts/stubgen.sh generates from the module (--check in CI).
STUB = Path(__file__).resolve().parents[1] / "veloce_rt" / "_core.pyi"


@pytest.fixture(scope="module")
def governed() -> object:
    return vr.simulate(vr.ExFastNmpcPd(), vr.paper_scenario(), duration=0.05, time_scaling=True)


def _same(a: object, b: object) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a):
        return math.isnan(b)
    return a == b


def test_every_run_metrics_field_is_in_metrics_or_step_statistics(governed: object) -> None:
    names = _core.SimResult.run_metrics_fields
    assert "rmse_tra_mm" in names and "status_counts" in names and "compute_p99_9_us" in names
    metrics, steps = governed.metrics(), governed.step_statistics()
    for name in names:
        assert name in metrics or name in steps, name
    # metrics() stays numbers only (runs.run reads every value as a float)
    assert all(isinstance(v, (int, float)) for v in metrics.values())
    # the legacy keys are still there, beside the generated ones
    assert {"fault_steps", "faulted", "time_scaled", "time_lost_s", "min_path_speed", "slowed_share"} <= set(metrics)
    assert set(steps["compute"]) == {"median_us", "p99_us", "p99_9_us", "max_us", "mean_us"}
    assert steps["compute"]["median_us"] == steps["compute_p50_us"]
    assert steps["compute"]["mean_us"] == steps["compute_mean_us"]
    assert sum(steps["status_counts"].values()) == metrics["steps"] == steps["steps"]
    assert set(steps["status_counts"]) <= set(vr.ControllerStatus.__members__)


def test_the_time_scaling_dict_is_its_field_list(governed: object) -> None:
    ts = governed.time_scaling
    assert tuple(ts) == _core.SimResult.time_scaling_fields
    assert ts["enabled"] is True and ts["compute_p50_us"] <= ts["compute_max_us"]
    assert _same(governed.metrics()["time_lost_s"], ts["time_lost_s"])


def test_the_step_info_dict_is_its_field_list() -> None:
    c = vr.PD()
    _, info = c.step(np.zeros(4), np.zeros(4), vr.paper_scenario(), 0.0)
    assert tuple(info) == _core.Controller.step_info_fields
    assert info["status"] == "ok" and info["iterations"] == 0


def test_the_rmse_dict_keeps_its_keys(governed: object) -> None:
    assert set(governed.rmse()) == {"rmse_tra_mm", "rmse_rot_deg", "rmse_q_deg", "max_abs_torque"}


def test_the_docstrings_and_the_stub_list_every_field() -> None:
    stub = STUB.read_text()
    for name in _core.SimResult.run_metrics_fields:
        doc = _core.SimResult.metrics.__doc__ + _core.SimResult.step_statistics.__doc__
        assert f"{name}:" in doc, name
        assert f"{name}:" in stub, name
    for name in _core.SimResult.time_scaling_fields:
        assert f"{name}:" in _core.SimResult.time_scaling.__doc__, name
    for name in _core.Controller.step_info_fields:
        assert f"{name}:" in _core.Controller.step.__doc__, name


def test_the_controller_status_enum_is_spelled_by_cpp() -> None:
    assert list(vr.ControllerStatus.__members__) == ["OK", "MAX_ITERATIONS", "TIME_LIMIT", "SOLVER_FAILURE", "FAULT"]
    assert [int(s) for s in vr.ControllerStatus.__members__.values()] == [0, 1, 2, 3, 4]


def test_the_log_columns_are_the_cpp_logs() -> None:
    columns = _core.SimResult.log_columns
    assert runs.LOG_ARRAYS == ("t", *columns)
    assert set(runs.LOG_FLOAT32) == {name for name, dtype in columns.items() if dtype == "float32"}
    assert set(runs.LOG_FLOAT32) == {"qd", "tau", "tau_applied", "compute_us", "cost", "X_error", "X_true_error", "q_error", "q_true_error"}
    r = vr.simulate(vr.PD(), vr.paper_scenario(), duration=0.001)
    for name, dtype in columns.items():
        assert getattr(r, name).dtype == np.dtype(dtype), name
    assert "iteration_bound" not in columns  # kept by SimResult, not saved in run logs


def test_the_harness_report_has_every_time_scaling_field() -> None:
    # The same field list writes the report's time_scaling object (the C++ test compares values).
    report = harness.run("pd_ff", duration_s=0.05, time_scaling=True, priority=0, cpu_dma_latency_us=-1)
    ts = report["time_scaling"]
    for name in _core.SimResult.time_scaling_fields:
        assert name in ts, name
    assert ts["compute_p50_us"] == ts["step_us"]["median"] and ts["compute_max_us"] == ts["step_us"]["max"]
    for name in ("latency_us", "tet_us", "plant_us", "response_us", "jitter_us"):
        assert set(report[name]) == {"count", "min", "mean", "p50", "p99", "p99_9", "p99_99", "max"}, name
    counts = report["controller_stats"]["status_counts"]
    assert list(counts) == [name.lower() for name in vr.ControllerStatus.__members__]
