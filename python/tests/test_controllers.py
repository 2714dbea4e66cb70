"""The controllers through the bindings, mirroring cpp/tests/test_controllers.cpp: the paper's
comparison (Ex-Fast NMPC-PD vs PD on the paper scenario), faults, settings, trajectories."""

from __future__ import annotations

import numpy as np
import pytest

import veloce_rt as vr


@pytest.fixture(scope="module")
def scenario():
    return vr.paper_scenario()


def improvements(pd: dict, other: dict) -> dict:
    return {k: 100.0 * (pd[k] - other[k]) / pd[k] for k in ("rmse_tra_mm", "rmse_rot_deg", "rmse_q_deg")}


@pytest.fixture(scope="module")
def paper_runs(scenario):
    """Full 13 s runs of both controllers on the default plant (about 3 s of C++)."""
    pd = vr.simulate(vr.PD(), scenario)
    ex = vr.simulate(vr.ExFastNmpcPd(), scenario)
    return pd, ex


def test_exfast_improves_all_three_rmse_by_at_least_30_percent(paper_runs):
    pd, ex = paper_runs
    gain = improvements(pd.rmse(), ex.rmse())
    assert all(g >= 30.0 for g in gain.values()), gain
    assert ex.rmse()["max_abs_torque"] <= 8.0
    assert np.abs(ex.tau_applied).max() <= 8.0


@pytest.mark.parametrize(
    "plant_kwargs",
    [dict(payload_mass=0.1), dict(ideal=True), dict(ideal=True, payload_mass=0.1)],
    ids=["payload", "ideal_sensors", "ideal_sensors_payload"],
)
def test_exfast_still_improves_with_an_unknown_payload_and_with_ideal_sensors(scenario, plant_kwargs):
    kwargs = dict(plant_kwargs)
    ideal = kwargs.pop("ideal", False)
    make = (lambda: vr.Plant.ideal(**kwargs)) if ideal else (lambda: vr.Plant(**kwargs))
    pd = vr.simulate(vr.PD(), scenario, plant=make(), duration=6.0)
    ex = vr.simulate(vr.ExFastNmpcPd(), scenario, plant=make(), duration=6.0)
    gain = improvements(pd.rmse(), ex.rmse())
    assert all(g > 0.0 for g in gain.values()), gain
    assert ex.rmse()["max_abs_torque"] <= 8.0


def test_sim_result_arrays_and_rmse(paper_runs):
    pd, ex = paper_runs
    n = ex.steps
    assert n == 130000
    for name in ("X", "X_true", "X_d", "q", "q_true", "q_d", "qd", "tau", "tau_applied"):
        assert getattr(ex, name).shape == (n, 4), name
    assert ex.t.shape == (n,) and ex.iterations.shape == (n,) and ex.compute_us.shape == (n,)
    settings = vr.ExFastSettings()
    assert np.all(ex.iterations <= (settings.max_linearizations - 1) * settings.max_qp_iterations)
    # The fast gradient certificate (docs/controllers.md) holds on every step, and exists on every step.
    assert ex.iteration_bound.shape == (n,)
    assert np.all(ex.iteration_bound >= 0)
    assert np.all(ex.iterations <= ex.iteration_bound)
    assert np.mean(ex.status == 0) >= 0.99  # converged (status OK) on >= 99 % of the steps
    assert np.all(pd.iterations == 0)
    r = ex.rmse()
    e = ex.X_d - ex.X
    assert r["rmse_tra_mm"] == pytest.approx(1e3 * np.sqrt(np.mean(np.sum(e[:, :3] ** 2, axis=1))), rel=1e-12)
    assert r["rmse_rot_deg"] == pytest.approx(np.degrees(np.sqrt(np.mean(e[:, 3] ** 2))), rel=1e-12)
    eq = ex.q_d - ex.q
    assert r["rmse_q_deg"] == pytest.approx(np.degrees(np.sqrt(np.mean(np.sum(eq**2, axis=1)))), rel=1e-12)


def test_ablation_without_the_nmpc_term_runs_no_solver(scenario):
    run = vr.simulate(vr.ExFastNmpcPd(nmpc=False), scenario, duration=0.2)
    assert np.all(run.iterations == 0)


@pytest.mark.parametrize("controller", [vr.PD, vr.ExFastNmpcPd], ids=["pd", "exfast"])
def test_bad_measurement_faults_to_zero_torque_until_reset(scenario, controller):
    c = controller()
    q0 = scenario.sample(0.0)["q"]
    torque, info = c.step(q0, np.zeros(4), scenario, 0.0)
    assert info["status"] != "fault"
    torque, info = c.step(np.array([np.nan, 0, 0, 0]), np.zeros(4), scenario, 1e-4)
    assert info["status"] == "fault" and c.faulted
    assert np.all(np.isfinite(torque)) and np.all(torque == 0.0)
    torque, info = c.step(q0, np.zeros(4), scenario, 2e-4)
    assert info["status"] == "fault"
    c.reset()
    torque, info = c.step(q0, np.zeros(4), scenario, 0.0)
    assert info["status"] != "fault" and not c.faulted


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(kp=-1.0), "kp"),
        (dict(kd=float("nan")), "kd"),
        (dict(torque_limit=0.0), "torque_limit"),
        (dict(lambda_=-180.0), "lambda"),
        (dict(q=0), "q"),
        (dict(delta_max=[0.05, 0.05, -0.05, 0.05]), "delta_max"),
        (dict(delta_max=[0.05, 0.05]), "delta_max"),
        (dict(horizon=0), "horizon"),
        (dict(horizon=1000), "horizon"),
        (dict(settling_time=0.0), "settling_time"),
        (dict(max_iterations=0), "max_iterations"),
        (dict(momentum="heavy-ball"), "momentum"),
        (dict(beta=1.5), "beta"),
        (dict(observer_bandwidth_hz=-1.0), "bandwidth_hz"),
        (dict(move_weight=-1.0), "move_weight"),
    ],
)
def test_bad_exfast_settings_raise_value_error_naming_them(kwargs, name):
    with pytest.raises(ValueError, match=name):
        vr.ExFastNmpcPd(**kwargs)
    with pytest.raises(ValueError, match=name):
        vr.ExFastSettings(**kwargs)


def test_unknown_setting_is_rejected_with_the_list_of_settings():
    with pytest.raises(TypeError, match="horizon"):
        vr.ExFastNmpcPd(horizont=5)


def test_settings_objects_and_keywords_agree():
    s = vr.ExFastSettings(horizon=5, delta_max=0.02, lambda_=150.0)
    c = vr.ExFastNmpcPd(s)
    assert c.settings == s
    assert c.settings.horizon == 5
    np.testing.assert_array_equal(c.settings.delta_max, [0.02] * 4)
    assert vr.ExFastNmpcPd(s, horizon=3).settings.horizon == 3
    assert vr.PD(vr.PdSettings(kp=3000.0)).settings.kp == 3000.0
    assert vr.ExFastSettings().max_iterations == 20


@pytest.mark.parametrize("q", [1, 2])
@pytest.mark.parametrize("horizon", [1, 3])
def test_longer_horizons_and_q_variants_run_and_track(scenario, q, horizon):
    run = vr.simulate(vr.ExFastNmpcPd(q=q, horizon=horizon), scenario, duration=0.6)
    assert run.error == ""
    assert run.rmse()["rmse_q_deg"] < 0.1
    assert np.all(np.isfinite(run.tau))


def test_trajectory_point_to_point_and_paper_scenario(scenario):
    w = vr.paper_scenario_waypoints()
    assert w.shape == (14, 4)
    assert scenario.duration == pytest.approx(13.0)
    np.testing.assert_allclose(scenario.sample(0.0)["X"], [0, 0, -0.58, 0])
    t = vr.Trajectory.point_to_point(w[:3], move_time=0.4, dwell=0.1)
    assert t.duration == pytest.approx(1.0)
    s = t.sample(0.2)
    assert set(s) == {"X", "Xd", "Xdd", "q", "qd", "qdd"}
    np.testing.assert_allclose(vr.Veloce().inverse_kinematics(s["X"]), s["q"], atol=1e-14)


@pytest.mark.parametrize(
    "waypoints, message",
    [
        (np.zeros((1, 4)), "waypoints"),
        (np.zeros((3, 3)), "waypoints"),
        (np.array([[0, 0, -0.6, 0], [0, 0, -3.0, 0]]), "waypoints\\[1\\]"),
        (np.array([[0, 0, -0.6, 0], [np.nan, 0, -0.6, 0]]), "waypoints"),
    ],
)
def test_bad_waypoints_raise_value_error(waypoints, message):
    with pytest.raises(ValueError, match=message):
        vr.Trajectory.point_to_point(waypoints)


def test_bad_timings_and_simulate_arguments(scenario):
    w = vr.paper_scenario_waypoints()
    with pytest.raises(ValueError, match="move_time"):
        vr.Trajectory.point_to_point(w, move_time=0.0)
    with pytest.raises(ValueError, match="dwell"):
        vr.Trajectory.point_to_point(w, dwell=-1.0)
    with pytest.raises(ValueError, match="duration"):
        vr.simulate(vr.PD(), scenario, duration=-1.0)
    with pytest.raises(ValueError, match="plant"):
        vr.simulate(vr.PD(), scenario, plant="robot")
    with pytest.raises(ValueError, match="q"):
        vr.PD().step(np.zeros(3), np.zeros(4), scenario, 0.0)


def test_simulate_refuses_a_controller_built_for_another_period(scenario):
    # T_e is one setting: the controller's period must be the plant's (a PD has none).
    for controller in (vr.ExFastNmpcPd(period=2e-4), vr.ClassicalNmpc(period=2e-4)):
        with pytest.raises(ValueError, match=r"^controller: its period T_e = 2e-04 s differs from the plant's period 1e-04 s"):
            vr.simulate(controller, scenario, duration=0.01)
    slow = vr.Plant(period=2e-4)
    run = vr.simulate(vr.ExFastNmpcPd(period=2e-4), scenario, plant=slow, duration=0.01)
    assert run.steps == 50
    assert vr.simulate(vr.PD(), scenario, plant=vr.Plant(period=2e-4), duration=0.01).steps == 50


def test_active_set_solves_keep_the_certificate_and_are_validated(scenario):
    # The opt-in active-set solves of the box QPs (docs/controllers.md, "Computation time"):
    # the certificate (now including their cap) holds on every step, and most steps converge.
    ex = vr.simulate(vr.ExFastNmpcPd(active_set_solves=8), scenario, duration=1.0)
    assert np.all(ex.iteration_bound >= 0)
    assert np.all(ex.iterations <= ex.iteration_bound)
    # A step with a box QP has a bound of at least the cap + 1 (0: solved at the warm start).
    assert np.all((ex.iteration_bound == 0) | (ex.iteration_bound >= 9))
    assert np.mean(ex.iterations > 1) > 0.1  # the solves are exercised
    assert np.mean(ex.status == 0) >= 0.99
    with pytest.raises(ValueError, match="active_set_solves"):
        vr.ExFastNmpcPd(active_set_solves=65)
    with pytest.raises(ValueError, match="active_set_solves"):
        vr.ExFastNmpcPd(active_set_solves=-1)
