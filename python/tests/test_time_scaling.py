"""The time-scaling governor from Python (docs/time_scaling.md): vr.TimeScaling, simulate's
time_scaling argument, the [scenario] key and the command line, the fair evaluation's rows."""

import math

import numpy as np
import pytest

import veloce_rt as vr
from veloce_rt import fair
from veloce_rt.config import ScenarioSpec, scenario_from_table


def _cycle(move_time):
    return vr.pick_and_place(move_time, cycles=1, dwell=0.1)


def test_a_feasible_motion_is_left_untouched():
    ref = _cycle(0.5)
    plain = vr.simulate(vr.PDFeedforward(), ref, vr.Plant(options=vr.PlantOptions.realistic(2)))
    governed = vr.simulate(vr.PDFeedforward(), ref, vr.Plant(options=vr.PlantOptions.realistic(2)), time_scaling=True)
    assert np.array_equal(plain.tau, governed.tau) and np.array_equal(plain.X_true, governed.X_true)
    assert governed.metrics()["true_rmse_tra_mm"] == plain.metrics()["true_rmse_tra_mm"]
    assert governed.time_lost_s == 0.0 and governed.min_path_speed == 1.0 and governed.slowed_share == 0.0
    assert governed.time_scaling["enabled"] and not plain.time_scaling["enabled"]
    # Without a governor the figures read as a nominal run's.
    m = plain.metrics()
    assert (m["time_scaled"], m["time_lost_s"], m["min_path_speed"], m["slowed_share"]) == (0.0, 0.0, 1.0, 0.0)


def test_an_infeasible_motion_keeps_its_path_instead_of_tripping():
    ref = _cycle(0.15)
    plain = vr.simulate(vr.PDFeedforward(), ref, vr.Plant(options=vr.PlantOptions.realistic(1)))
    assert plain.tripped
    governed = vr.simulate(vr.PDFeedforward(), ref, vr.Plant(options=vr.PlantOptions.realistic(1)), time_scaling=True)
    assert not governed.tripped and governed.error == ""
    ts = governed.time_scaling
    assert ts["completed"] and ts["time_lost_s"] > 0.0 and governed.min_path_speed < 1.0
    # The cycle takes longer than programmed, but not longer than the planned profile plus a period or two.
    assert ref.duration < ref.duration + governed.time_lost_s <= ts["planned_duration_s"] + 2 * governed.period + 1e-9
    assert ts["time_optimal_duration_s"] <= ts["planned_duration_s"]
    assert 0.0 <= ts["compute_p50_us"] <= ts["compute_p99_us"] <= ts["compute_max_us"]  # the governor's own step, timed
    assert governed.metrics()["path_rmse_tra_mm"] <= governed.metrics()["true_rmse_tra_mm"]


def test_the_governed_reference_stays_within_the_limit_and_returns_to_full_speed():
    ref = _cycle(0.15)
    g = vr.TimeScaling(ref, margin=0.25, torque_limit=8.0)
    model = vr.Veloce()
    assert g.feasible and g.planned_duration > ref.duration >= g.time_optimal_duration - 0.1
    speeds, peak = [], 0.0
    for k in range(int(2 * ref.duration / 1e-4)):
        step = g.advance(k * 1e-4)
        speeds.append(step["s_dot"])
        if k % 20 == 0:
            r = g.sample(k * 1e-4)
            peak = max(peak, float(np.max(np.abs(model.inverse_dynamics(r["X"], r["Xd"], r["Xdd"])))))
        if step["s"] >= ref.duration:
            break
    assert peak <= 8.0
    assert min(speeds) < 1.0 and speeds[-1] == 1.0
    assert step["status"] == vr.TimeScalingStatus.NOMINAL


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [({"margin": 1.0}, "margin"), ({"margin": -0.1}, "margin"), ({"margin": math.nan}, "margin"),
     ({"torque_limit": 0.0}, "torque_limit"), ({"grid_step": math.nan}, "grid_step")],
)  # fmt: skip
def test_bad_settings_name_the_argument(kwargs, name):
    with pytest.raises(ValueError, match=name):
        vr.TimeScaling(_cycle(0.5), **kwargs)
    with pytest.raises(ValueError, match=name):
        vr.simulate(vr.PD(), _cycle(0.5), time_scaling=kwargs)


def test_settings_and_keywords_combine_and_an_unknown_one_is_named():
    g = vr.TimeScaling(_cycle(0.5), settings=vr.TimeScalingSettings(margin=0.3), grid_step=2e-3)
    assert (g.settings.margin, g.settings.grid_step) == (0.3, 2e-3)
    with pytest.raises(TypeError, match="bogus"):
        vr.TimeScaling(_cycle(0.5), bogus=1)
    with pytest.raises(TypeError, match="bogus"):
        vr.simulate(vr.PD(), _cycle(0.5), time_scaling={"bogus": 1})


def test_bad_arguments_are_value_errors():
    with pytest.raises(ValueError, match="period"):
        vr.TimeScaling(_cycle(0.5), period=0.0)
    with pytest.raises(ValueError, match="time_scaling"):
        vr.simulate(vr.PD(), _cycle(0.5), time_scaling="yes")
    with pytest.raises(ValueError, match="trajectory: a TimeScaling"):
        vr.simulate(vr.PD(), vr.TimeScaling(_cycle(0.5)))
    with pytest.raises(ValueError, match="time_scaling"):
        ScenarioSpec("pick_and_place", time_scaling=3)
    with pytest.raises(ValueError, match="time_scaling"):
        scenario_from_table({"preset": "pick_and_place", "time_scaling": "on"})


def test_a_path_gravity_cannot_hold_is_reported_not_tripped():
    # Down and out: gravity grows from 0.59 to 0.91 N m along the move; a 0.75 N m limit holds the start only.
    ref = vr.Trajectory.point_to_point([[0.0, 0.0, -0.55, 0.0], [0.15, 0.0, -0.75, 0.0]], move_time=0.5, dwell=0.2)
    r = vr.simulate(vr.PDFeedforward(torque_limit=0.75), ref, time_scaling={"margin": 0.0})
    assert not r.time_scaling["completed"] and r.time_scaling["holding_steps"] > 0
    assert math.isnan(r.time_lost_s)
    assert "gravity alone exceeds" in r.error


def test_the_scenario_key_and_the_command_line_reach_simulate():
    sc = scenario_from_table({"preset": "pick_and_place", "move_time": 0.15, "time_scaling": {"margin": 0.3}})
    assert sc.time_scaling == {"margin": 0.3} and sc.simulate_time_scaling() == {"margin": 0.3}
    assert ScenarioSpec.from_dict(sc.to_dict()) == sc
    assert "time-scaled" in sc.describe()
    assert ScenarioSpec("pick_and_place").simulate_time_scaling() is None


def test_the_cli_runs_a_time_scaled_motion(tmp_path):
    from veloce_rt.cli import main

    assert main(["simulate", "--controller", "pd_ff", "--scenario", "pick_and_place", "--move-time", "0.15", "--duration", "0.6",
                 "--realistic", "--time-scaling", "--no-figures", "--out", str(tmp_path)]) == 0  # fmt: skip


def test_the_fair_rows_count_trips_without_and_with_the_governor():
    specs = {"pd_ff_tuned": fair.controllers(fair.load_tuned())["pd_ff_tuned"]}
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(1) as pool:
        without = fair._speed_case(specs, 0.15, [100], pool, lambda: None)
        scaled = fair._speed_case(specs, 0.15, [100], pool, lambda: None, time_scaling=True)
    row = fair.time_scaling_summary(without, scaled)["controllers"]["pd_ff_tuned"]
    assert row["trips_without"] == 1 and row["trips"] == 0
    assert row["path_rmse_tra_mm"]["mean"] <= fair.TIME_SCALING_GOALS["path_rmse_tra_mm"]
    assert 0.0 < row["over_bound_pct"]["mean"] <= fair.TIME_SCALING_GOALS["over_bound_pct"] and row["met"]
