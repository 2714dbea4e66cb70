"""The realistic robot through the bindings (mirrors cpp/tests/test_realistic_plant.cpp):
each effect measured from the plant's response, the presets, the model-error draw, the
following-error trip of simulate(), and bad values as ValueErrors naming them."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest

import veloce_rt as vr
from veloce_rt import Plant, PlantOptions, VeloceParams, config, harness

NEW_FIELDS = ("seed", "mass_tolerance", "inertia_tolerance", "length_tolerance", "torque_bandwidth_hz",
              "cogging_torque", "cogging_periods_per_rev", "torque_ripple", "torque_ripple_periods_per_rev",
              "stribeck_friction", "stribeck_velocity", "structural_mode_hz", "structural_damping",
              "following_error_limit")  # fmt: skip


def weightless():
    return VeloceParams(gravity=0.0)


def test_new_fields_are_off_by_default_and_in_ideal():
    for o in (PlantOptions(), PlantOptions.ideal()):
        assert set(NEW_FIELDS) <= set(o.field_names)
        assert (o.mass_tolerance, o.inertia_tolerance, o.length_tolerance) == (0.0, 0.0, 0.0)
        assert (o.torque_bandwidth_hz, o.cogging_torque, o.torque_ripple, o.structural_mode_hz) == (0, 0, 0, 0)
        assert not o.stribeck_friction.any() and math.isinf(o.following_error_limit)
    plant = Plant()
    assert plant.joint_stiffness == 0.0 and plant.true_params == VeloceParams()
    np.testing.assert_array_equal(plant.q_motor, plant.q_true)


def test_realistic_preset_and_overrides():
    o = PlantOptions.realistic(seed=5)
    assert o.seed == 5 and o.one_period_delay and o.encoder_counts_per_rev == 20000
    assert o.structural_mode_hz == 80.0 and o.structural_damping == 0.02 and o.torque_bandwidth_hz == 1000.0
    assert o.following_error_limit == pytest.approx(math.radians(3.0))
    assert PlantOptions.realistic() == PlantOptions.realistic(seed=0)
    assert PlantOptions.realistic(5, structural_mode_hz=0).structural_mode_hz == 0.0
    plant = Plant.realistic(seed=5, payload_mass=0.1)
    assert plant.options == PlantOptions.realistic(5, payload_mass=0.1)
    assert plant.joint_stiffness > 0 and plant.joint_damping > 0
    assert pickle.loads(pickle.dumps(o)) == o and PlantOptions(**o.to_dict()) == o
    assert Plant.realistic(seed=np.int64(5)).options.seed == 5
    assert PlantOptions.realistic(seed=2**64 - 1).seed == 2**64 - 1


def test_true_params_are_reproducible_per_seed_and_within_tolerance():
    nominal = VeloceParams()
    a, b, c = (Plant.realistic(seed=s).true_params for s in (3, 3, 4))
    assert a == b and a != c
    o = PlantOptions.realistic()
    for seed in range(20):
        p = Plant.realistic(seed=seed).true_params
        for name in ("plate_mass", "forearm_mass"):
            assert abs(getattr(p, name) / getattr(nominal, name) - 1) <= o.mass_tolerance
        for name in ("actuator_inertia", "arm_inertia", "tool_inertia"):
            assert abs(getattr(p, name) / getattr(nominal, name) - 1) <= o.inertia_tolerance
        for name in ("base_radius", "arm_length", "forearm_length", "plate_radius"):
            assert abs(getattr(p, name) - getattr(nominal, name)) <= o.length_tolerance + 1e-15
    # the same numbers as the C++ test: the draw is portable
    assert Plant.realistic(seed=0).true_params.plate_mass == pytest.approx(0.24825668943862086, rel=1e-15)
    # the payload rides on top of the drawn robot; the model is the true one
    loaded = Plant.realistic(seed=3, payload_mass=0.1)
    assert loaded.true_params.payload_mass == pytest.approx(0.1)
    assert loaded.model.params == loaded.true_params
    assert loaded.nominal_params == VeloceParams(payload_mass=0.1)


def test_measured_pose_uses_the_nominal_kinematics():
    plant = Plant.realistic(seed=1)
    run = vr.simulate(vr.PD(), vr.paper_scenario(), plant=plant, duration=0.05)
    nominal, true = vr.Veloce(), plant.model
    q, guess = run.q[-1], run.X_d[-1]
    np.testing.assert_allclose(run.X[-1], nominal.forward_kinematics(q, guess=guess), rtol=0, atol=1e-9)
    assert np.linalg.norm(true.forward_kinematics(q, guess=guess)[:3] - run.X[-1][:3]) > 1e-6


def test_structural_mode_frequency_from_an_fft_of_the_free_response():
    plant = Plant.ideal(weightless(), structural_mode_hz=80.0)
    params = plant.true_params
    X = plant.model.home_pose()
    M_load = plant.model.joint_mass_matrix(X) - params.actuator_inertia * np.eye(4)
    mu, shapes = np.linalg.eigh(M_load)
    shape = shapes[:, -1]  # the first mode: the load direction of largest inertia
    f_analytic = math.sqrt(plant.joint_stiffness * (1 / params.actuator_inertia + 1 / mu[-1])) / (2 * math.pi)
    assert f_analytic == pytest.approx(80.0, rel=1e-9)
    plant.step(0.5 * shape)
    n = 10000  # 1 s: 1 Hz bins
    d = np.empty(n)
    for k in range(n):
        plant.step(np.zeros(4))
        d[k] = shape @ (plant.q_motor - plant.q_true)
    spectrum = np.abs(np.fft.rfft(d * np.hanning(n)))
    freqs = np.fft.rfftfreq(n, plant.period)
    k = int(np.argmax(spectrum))
    # parabolic interpolation of the peak between bins
    a, b, c = np.log(spectrum[k - 1 : k + 2])
    peak = freqs[k] + 0.5 * (a - c) / (a - 2 * b + c) * (freqs[1] - freqs[0])
    assert peak == pytest.approx(80.0, abs=0.2)


def test_torque_bandwidth_from_a_step():
    plant = Plant.ideal(weightless(), torque_bandwidth_hz=100.0)
    y = [0.0]
    for _ in range(100):
        plant.step([1.0, 1.0, 1.0, 1.0])
        y.append(plant.motor_torque[0])
    t = np.arange(len(y)) * plant.period
    rise = float(np.interp(1 - math.exp(-1), y, t))
    assert rise == pytest.approx(1 / (2 * math.pi * 100.0), rel=0.01)


def test_cogging_period_in_rotor_angle():
    plant = Plant.ideal(weightless(), cogging_torque=0.1, cogging_periods_per_rev=528)
    plant.reset(plant.model.home_pose(), [0, 0, 0, 4.0])
    theta, tau = [], []
    for _ in range(4000):
        plant.step(np.zeros(4))
        theta.append(plant.q_motor[0])
        tau.append(plant.motor_torque[0])
    theta, tau = np.array(theta), np.array(tau)
    s = np.flatnonzero(np.sign(tau[1:]) != np.sign(tau[:-1]))
    at = theta[s] + (theta[s + 1] - theta[s]) * tau[s] / (tau[s] - tau[s + 1])
    assert len(at) >= 10
    assert 2 * abs(at[-1] - at[0]) / (len(at) - 1) == pytest.approx(2 * math.pi / 528, rel=1e-3)
    assert np.max(np.abs(tau)) == pytest.approx(0.1, abs=0.002)


def test_stribeck_curve_in_steady_state():
    opts = dict(coulomb_friction=0.05, stribeck_friction=0.05, stribeck_velocity=0.02, viscous_friction=5.0)
    for tau1 in (0.09, 0.12, 0.2):
        plant = Plant.ideal(weightless(), **opts)
        for _ in range(2000):
            plant.step([tau1, 0, 0, 0])
        v = plant.qd_true
        assert plant.friction_torque(v)[0] == pytest.approx(tau1, abs=1e-4)
    law = Plant.ideal(**opts)
    v = np.array([0.0, 0.01, 0.02, 0.2])
    expected = (0.05 + 0.05 * np.exp(-((v / 0.02) ** 2))) * np.tanh(v / 1e-3) + 5.0 * v
    np.testing.assert_allclose(law.friction_torque(v), expected, rtol=1e-14, atol=0)


def test_trip_fires_and_is_reported():
    traj = vr.paper_scenario()
    run = vr.simulate(vr.PD(), traj, plant=Plant(following_error_limit=0.02, torque_limit=0.3))
    assert run.tripped and isinstance(run.trip_time, float) and 0 < run.trip_time < 1.0
    assert run.steps == round(run.trip_time / run.period) and "following-error trip" in run.error
    assert np.max(np.abs(run.q_d - run.q)) <= 0.02
    normal = vr.simulate(vr.PD(), traj, plant=Plant.realistic(seed=1), duration=1.0)
    assert not normal.tripped and normal.trip_time is None and normal.error == ""
    off = vr.simulate(vr.PD(), traj, plant=Plant(torque_limit=0.3), duration=1.0)
    assert not off.tripped and off.trip_time is None


@pytest.mark.parametrize(
    ("option", "value"),
    [
        ("seed", -1),
        ("seed", 1.5),
        ("seed", True),
        ("seed", 2**64),
        ("mass_tolerance", 1.0),
        ("inertia_tolerance", -0.1),
        ("length_tolerance", 0.5),
        ("torque_bandwidth_hz", -1.0),
        ("cogging_torque", float("nan")),
        ("cogging_periods_per_rev", 0),
        ("torque_ripple", 2.0),
        ("torque_ripple_periods_per_rev", -3),
        ("stribeck_friction", -0.1),
        ("stribeck_velocity", 0.0),
        ("structural_mode_hz", 5000.0),
        ("structural_damping", 1.0),
        ("following_error_limit", -0.1),
    ],
)
def test_bad_new_option_raises_value_error_naming_it(option, value):
    with pytest.raises(ValueError, match=option):
        Plant.realistic(**{option: value})
    with pytest.raises(ValueError, match=option):
        PlantOptions(**{option: value})


@pytest.mark.parametrize("make", [vr.PD, vr.ExFastNmpcPd], ids=["pd_table2", "ex_fast"])
def test_table2_controllers_run_stably_on_the_realistic_robot(make):
    run = vr.simulate(make(), vr.paper_scenario(), plant=Plant.realistic(seed=2), duration=2.0)
    assert not run.tripped and run.error == "" and run.steps == 20000
    m = run.rmse(use_true_state=True)
    assert m["rmse_q_deg"] < 0.2 and np.all(np.isfinite(run.q_true))


def test_plant_seed_of_a_toml_file_reaches_the_plant_options_as_in_the_harness(tmp_path):
    """``[plant] seed`` is PlantOptions.seed whatever the preset, as the harness reads it: with a
    mass tolerance it draws the true robot (seed 3: plate mass 0.25851 kg, not seed 0's 0.24826),
    realistic or not; the harness's report of the same file has the same true robot."""
    path = tmp_path / "seed.toml"
    path.write_text('[controller]\nkind = "pd"\n\n[plant]\nseed = 3\nmass_tolerance = 0.05\n')
    spec = config.load_toml(path).plant
    assert spec.seed == 3 and "seed" not in spec.options
    plant = spec.build()
    assert plant.options.seed == 3
    expected = Plant(seed=3, mass_tolerance=0.05).true_params.plate_mass
    assert plant.true_params.plate_mass == expected == pytest.approx(0.2585102859333157, rel=1e-12)
    assert expected != Plant(seed=0, mass_tolerance=0.05).true_params.plate_mass
    assert config.PlantSpec(ideal=True, seed=3, options={"mass_tolerance": 0.05}).build().options.seed == 3
    assert config.PlantSpec(options={"seed": 3, "mass_tolerance": 0.05}).seed == 3  # options' seed moves to the field
    assert config.PlantSpec(realistic=True, seed=3).build().true_params == Plant.realistic(seed=3).true_params
    with pytest.raises(ValueError, match="seed given twice"):
        config.PlantSpec(seed=2, options={"seed": 3})
    report = harness.run("pd", config=path, cycles=100, duration_s=None, priority=0, cpu_dma_latency_us=-1)
    assert report["plant"]["options"]["seed"] == 3
    assert report["plant"]["true_params"]["plate_mass"] == pytest.approx(plant.true_params.plate_mass, rel=1e-12)
