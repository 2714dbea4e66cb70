"""The baselines, scenarios and metrics of issue 9 through the bindings, mirroring
cpp/tests/test_pd_feedforward.cpp, test_sampled_trajectory.cpp and test_run_metrics.cpp:
PDFeedforward, Trajectory.from_samples, the contour and pick-and-place scenarios,
peak_acceleration_g and SimResult.metrics()."""

from __future__ import annotations

import math

import numpy as np
import pytest

import veloce_rt as vr
from veloce_rt import config

G0 = 9.80665


@pytest.fixture(scope="module")
def scenario():
    return vr.paper_scenario()


# --- PD + feedforward -----------------------------------------------------------------


def test_pd_ff_tracks_the_ideal_plant_at_integration_accuracy(scenario):
    ff = vr.simulate(vr.PDFeedforward(), scenario, vr.Plant.ideal()).metrics()
    pd = vr.simulate(vr.PD(), scenario, vr.Plant.ideal()).metrics()
    assert ff["max_abs_torque_nm"] < 8.0  # the feedforward never needs the limit here
    assert ff["true_rmse_tra_mm"] < 1e-4 and ff["max_err_tra_mm"] < 1e-3
    assert ff["true_rmse_q_deg"] < 1e-5
    for key in ("true_rmse_tra_mm", "true_rmse_rot_deg", "true_rmse_q_deg"):
        assert ff[key] < 1e-3 * pd[key], (key, ff[key], pd[key])


def test_pd_ff_is_the_saturated_sum_of_inverse_dynamics_and_pd(scenario):
    c = vr.PDFeedforward(kp=3000.0, kd=90.0, feedforward_scale=0.5)
    t = 0.1
    s = scenario.sample(t)
    q = s["q"] + np.array([1e-4, -2e-4, 0.0, 5e-5])
    qd = s["qd"] + np.array([0.01, 0.0, -0.02, 0.0])
    torque, info = c.step(q, qd, scenario, t)
    assert info["status"] == "ok"
    tau_id = vr.Veloce().inverse_dynamics(s["X"], s["Xd"], s["Xdd"])
    expected = np.clip(0.5 * tau_id + 3000.0 * (s["q"] - q) + 90.0 * (s["qd"] - qd), -8.0, 8.0)
    np.testing.assert_allclose(torque, expected, atol=1e-12)
    np.testing.assert_allclose(c.feedforward_torque, 0.5 * tau_id, atol=1e-12)


def test_pd_ff_settings_and_faults(scenario):
    s = vr.PdFeedforwardSettings(kp=100.0, feedforward_scale=0.0)
    c = vr.PDFeedforward(s)
    assert c.settings.kp == 100.0 and c.settings.feedforward_scale == 0.0 and c.name == "pd_ff"
    assert "feedforward_scale" in vr.PdFeedforwardSettings.field_names
    with pytest.raises(ValueError, match="feedforward_scale"):
        vr.PDFeedforward(feedforward_scale=-1.0)
    with pytest.raises(ValueError, match="kd"):
        vr.PDFeedforward(kd=-1.0)
    with pytest.raises(ValueError):
        vr.PDFeedforward(settings=vr.PdSettings())  # wrong settings type
    torque, info = c.step(np.array([np.nan, 0, 0, 0]), np.zeros(4), scenario, 0.0)
    assert info["status"] == "fault" and c.faulted and not torque.any()
    c.reset()
    assert not c.faulted


def test_pd_ff_is_a_controller_kind():
    assert "pd_ff" in config.available_kinds()
    assert config.canonical_kind("pd-ff") == "pd_ff"
    spec = config.parse_controller("pd_ff:kp=5000,feedforward_scale=0.9")
    c = spec.build()
    assert isinstance(c, vr.PDFeedforward) and c.settings.kp == 5000.0
    assert spec.resolved_settings()["feedforward_scale"] == 0.9
    # Its model can differ from the plant's robot, as for the NMPC controllers: a model that
    # knows a payload gives a different feedforward.
    traj = vr.paper_scenario()
    s = traj.sample(0.1)
    nominal = config.ControllerSpec("pd_ff").build()
    loaded = config.ControllerSpec("pd_ff", {}, {"payload_mass": 0.5}).build()
    nominal.step(s["q"], s["qd"], traj, 0.1)
    loaded.step(s["q"], s["qd"], traj, 0.1)
    assert np.abs(loaded.feedforward_torque - nominal.feedforward_torque).max() > 1e-3


# --- Trajectory.from_samples ----------------------------------------------------------

X0 = np.array([0.0, 0.0, -0.62, 0.0])
A = np.array([0.08, -0.05, 0.03, 0.5])


def curve(t, T=1.0):
    """X0 + A sin^2(pi t / T) and its two derivatives: at rest at both ends."""
    t = np.asarray(t)[:, None]
    w = math.pi / T
    return X0 + A * np.sin(w * t) ** 2, A * w * np.sin(2 * w * t), A * 2 * w * w * np.cos(2 * w * t)


def test_from_samples_interpolates_pose_velocity_and_acceleration():
    t = np.linspace(0.0, 1.0, 101)
    traj = vr.Trajectory.from_samples(t, curve(t)[0])
    assert isinstance(traj, vr.SampledTrajectory) and isinstance(traj, vr.Reference)
    assert traj.duration == 1.0 and traj.end == "rest"
    np.testing.assert_array_equal(traj.t, t)
    tt = np.linspace(0.0, 1.0, 1429)
    X, Xd, Xdd = curve(tt)
    got = [traj.sample(x) for x in tt]
    np.testing.assert_allclose([g["X"] for g in got], X, atol=1e-7)
    np.testing.assert_allclose([g["Xd"] for g in got], Xd, atol=2e-5)
    np.testing.assert_allclose([g["Xdd"] for g in got], Xdd, atol=1e-2)
    # The joint part follows the model: q = IK(X).
    robot = vr.Veloce()
    np.testing.assert_allclose(got[700]["q"], robot.inverse_kinematics(got[700]["X"]), atol=1e-12)


def test_from_samples_is_c2_at_the_knots():
    t = np.array([0.0, 0.1, 0.25, 0.5, 0.6, 1.0])
    traj = vr.Trajectory.from_samples(t, curve(t)[0])
    eps = 1e-9
    for tk in t[1:-1]:
        a, b = traj.sample(tk - eps), traj.sample(tk + eps)
        np.testing.assert_allclose(a["X"], b["X"], atol=1e-8)
        np.testing.assert_allclose(a["Xd"], b["Xd"], atol=1e-7)
        np.testing.assert_allclose(a["Xdd"], b["Xdd"], atol=1e-6)
    np.testing.assert_allclose(traj.sample(0.0)["Xd"], 0.0, atol=1e-15)
    np.testing.assert_allclose(traj.sample(1.0)["Xd"], 0.0, atol=1e-15)
    natural = vr.Trajectory.from_samples(t, curve(t)[0], end="natural")
    np.testing.assert_allclose(natural.sample(1e-12)["Xdd"], 0.0, atol=1e-9)


GOOD = np.array([[0.0, 0.0, -0.6, 0.0], [0.05, 0.0, -0.62, 0.2], [0.0, 0.0, -0.6, 0.0]])


@pytest.mark.parametrize(
    "t, X, match",
    [
        ([0.0], GOOD[:1], r"^t: need at least two"),
        ([[0.0, 1.0, 2.0]], GOOD, r"^t: expected shape \(n,\)"),
        ([0.0, 1.0, 2.0], GOOD[:, :3], r"^X: expected shape \(n, 4\)"),
        ([0.0, 1.0], GOOD, r"^X: has 3 rows but t has 2"),
        ([0.0, 2.0, 1.0], GOOD, r"^t: must be strictly increasing"),
        ([0.0, 1.0, 1.0], GOOD, r"^t: must be strictly increasing"),
        ([0.0, np.nan, 2.0], GOOD, r"^t\[1\]"),
        ([0.0, 1.0, np.inf], GOOD, r"^t\[2\]"),
        ([-0.5, 1.0, 2.0], GOOD, r"^t\[0\]"),
        ([0.0, 1.0, 2.0], np.where(np.eye(3, 4, 1) > 0, np.nan, GOOD), r"^X\[0\]"),
        ([0.0, 1.0, 2.0], GOOD + np.array([0.0, 0.0, -1.5, 0.0]) * np.eye(3)[:, [1]], r"^X\[1\]: "),
        ([0.0, 0.01, 1.0], GOOD[[0, 1, 1]], r"^X: the spline between samples 1 and 2"),
        ("abc", GOOD, r"^t"),
        ([0.0, 1.0, 2.0], "xyz", r"^X"),
    ],
    ids=["one_sample", "t_2d", "X_3_columns", "length_mismatch", "decreasing", "repeated", "t_nan", "t_inf",
         "t_negative", "X_nan", "X_unreachable", "unreachable_between_samples", "t_not_numbers", "X_not_numbers"],
)
def test_from_samples_rejects_bad_input_naming_it(t, X, match):
    with pytest.raises(ValueError, match=match):
        vr.Trajectory.from_samples(t, X)


def test_from_samples_rejects_an_unknown_end_condition():
    with pytest.raises(ValueError, match="^end: "):
        vr.Trajectory.from_samples([0.0, 1.0], GOOD[:2], end="periodic")


def test_contour_scenario_follows_its_ellipse_from_rest_to_rest():
    traj = vr.contour_scenario(radius_x=0.07, radius_y=0.05, laps=1, lap_time=1.5)
    assert traj.duration == pytest.approx(1.5)
    tt = np.linspace(0.0, traj.duration, 1501)
    X = np.array([traj.sample(t)["X"] for t in tt])
    np.testing.assert_allclose((X[:, 0] / 0.07) ** 2 + (X[:, 1] / 0.05) ** 2, 1.0, atol=2e-3)
    np.testing.assert_allclose(traj.sample(0.0)["Xd"], 0.0, atol=1e-15)
    np.testing.assert_allclose(traj.sample(traj.duration)["Xd"], 0.0, atol=1e-12)
    with pytest.raises(ValueError, match="radius_x"):
        vr.contour_scenario(radius_x=1.0)  # outside the workspace
    with pytest.raises(ValueError, match="laps"):
        vr.contour_scenario(laps=0)


def test_a_contour_is_tracked_by_pd_ff_on_the_ideal_plant():
    traj = vr.contour_scenario(laps=1)
    m = vr.simulate(vr.PDFeedforward(), traj, vr.Plant.ideal()).metrics()
    assert m["true_rmse_tra_mm"] < 1e-3


# --- pick and place -------------------------------------------------------------------


@pytest.mark.parametrize("move_time", [0.4, 0.2, 0.1])
def test_pick_and_place_peak_acceleration_is_the_quintics(move_time):
    traj = vr.pick_and_place(move_time)
    w = np.asarray(traj.waypoints)
    assert w.shape == (1 + 6 * 3, 4) and traj.move_time == move_time
    np.testing.assert_allclose(w[0], [-0.1, 0.0, -0.65, 0.0])
    np.testing.assert_allclose(w[2], [0.1, 0.0, -0.60, math.pi / 6])
    expected = 10 / math.sqrt(3) * 0.2 / move_time**2 / G0  # the 0.2 m across move
    assert vr.peak_acceleration_g(traj, step=1e-5) == pytest.approx(expected, rel=1e-4)


def test_pick_and_place_rejects_bad_values():
    with pytest.raises(ValueError, match="move_time"):
        vr.pick_and_place(0.0)
    with pytest.raises(ValueError, match="cycles"):
        vr.pick_and_place(0.3, cycles=0)
    with pytest.raises(ValueError):
        vr.pick_and_place(0.3, z=-2.0)
    with pytest.raises(ValueError, match="step"):
        vr.peak_acceleration_g(vr.paper_scenario(), step=-1.0)


# --- metrics ----------------------------------------------------------------------------


def numpy_metrics(r, limit=8.0, km=4.0):
    """The metrics from the full log; the true velocity is the log's qd on an exact-velocity plant."""
    dt = r.period
    e = r.X_d - r.X_true
    em = r.X_d - r.X
    tau, tau_applied, qd = (np.asarray(a, dtype=np.float64) for a in (r.tau, r.tau_applied, r.qd))
    dtau = np.diff(tau, axis=0)
    deg = 180 / math.pi
    return {
        "steps": r.steps,
        "rmse_tra_mm": 1e3 * np.sqrt(np.mean(np.sum(em[:, :3] ** 2, axis=1))),
        "true_rmse_tra_mm": 1e3 * np.sqrt(np.mean(np.sum(e[:, :3] ** 2, axis=1))),
        "true_rmse_rot_deg": deg * np.sqrt(np.mean(e[:, 3] ** 2)),
        "true_rmse_q_deg": deg * np.sqrt(np.mean(np.sum((r.q_d - r.q_true) ** 2, axis=1))),
        "max_err_tra_mm": 1e3 * np.max(np.linalg.norm(e[:, :3], axis=1)),
        "max_err_rot_deg": deg * np.max(np.abs(e[:, 3])),
        "max_err_q_deg": deg * np.max(np.linalg.norm(r.q_d - r.q_true, axis=1)),
        "chatter_rms_nm": np.sqrt(np.mean(dtau**2)),
        "torque_tv_nm_per_s": np.sum(np.abs(dtau)) / (r.steps * dt),
        "saturation_share": np.mean(np.max(np.abs(tau), axis=1) >= limit * (1 - 1e-9)),
        "max_abs_torque_nm": np.max(np.abs(tau)),
        "energy_mech_j": np.sum(np.abs(tau_applied * qd)) * dt,
        "energy_elec_j": np.sum(tau_applied**2) / km**2 * dt,
    }


@pytest.mark.parametrize("kind", ["pd", "pd_ff", "exfast"])
def test_metrics_agree_with_numpy_over_the_full_log(scenario, kind):
    plant = vr.Plant(velocity="exact", velocity_filter_hz=0.0)  # encoders kept, q̇ exact
    r = vr.simulate(config.ControllerSpec(kind).build(), scenario, plant, duration=1.5)
    m = r.metrics()
    expected = numpy_metrics(r)
    # The log keeps q̇ and the torques as float32 (docs/scenarios.md): the torque figures agree
    # with it to float32's resolution; the pose and joint errors as float32 too (docs/experiments.md,
    # "Logs"), exact to 2^-24 of each error: the error figures agree to a few 1e-8.
    torque_keys = {"chatter_rms_nm", "torque_tv_nm_per_s", "max_abs_torque_nm", "energy_mech_j", "energy_elec_j"}
    for key, value in expected.items():
        rel = 1e-6 if key in torque_keys else 2e-7
        assert m[key] == pytest.approx(value, rel=rel, abs=1e-12), key
    assert m["duration_s"] == pytest.approx(1.5)
    assert set(r.rmse()) == {"rmse_tra_mm", "rmse_rot_deg", "rmse_q_deg", "max_abs_torque"}
    # rmse() sums the log's float32 errors in double; metrics() the loop's double errors
    assert r.rmse()["rmse_tra_mm"] == pytest.approx(m["rmse_tra_mm"], rel=2e-7)
    assert r.rmse(use_true_state=True)["rmse_q_deg"] == pytest.approx(m["true_rmse_q_deg"], rel=2e-7)


def test_metrics_saturation_and_motor_constant_are_settable(scenario):
    pd = vr.PD(torque_limit=5.0)
    r = vr.simulate(pd, scenario, duration=0.5)  # the controller's limit is taken: 5 N m
    assert r.metrics()["saturation_share"] == pytest.approx(numpy_metrics(r, limit=5.0)["saturation_share"])
    assert r.metrics()["saturation_share"] > 0.0
    r2 = vr.simulate(pd, scenario, duration=0.5, saturation_torque=math.inf, motor_constant=2.0)
    assert r2.metrics()["saturation_share"] == 0.0
    assert r2.metrics()["energy_elec_j"] == pytest.approx(4.0 * r.metrics()["energy_elec_j"], rel=1e-12)
    with pytest.raises(ValueError, match="motor_constant"):
        vr.simulate(pd, scenario, duration=0.1, motor_constant=0.0)
    with pytest.raises(ValueError, match="saturation_torque"):
        vr.simulate(pd, scenario, duration=0.1, saturation_torque=-1.0)


def test_the_harness_runs_pd_ff_and_reports_its_settings():
    from veloce_rt import harness

    report = harness.run("pd_ff", duration_s=0.2, priority=0, cpu_dma_latency_us=-1)
    assert report["controller"]["name"] == "pd_ff"
    settings = report["controller"]["settings"]
    assert settings["pd"]["kp"] == 4000 and settings["pd"]["kd"] == 110 and settings["feedforward_scale"] == 1
    assert report["faults"]["fault_cycles"] == 0 and report["tracking"]["max_abs_torque_nm"] > 0


def test_veloce_rt_simulate_runs_pd_ff(capsys):
    from veloce_rt import cli

    argv = ["simulate", "--controller", "pd_ff:kp=3000", "--scenario", "short", "--duration", "0.5",
            "--ideal-plant", "--no-progress", "--no-figures"]
    assert cli.main(argv) == 0
    assert "PD + feedforward" in capsys.readouterr().out
