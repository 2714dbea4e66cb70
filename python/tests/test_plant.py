"""The plant simulator through the bindings (mirrors cpp/tests/test_plant.cpp): each
effect does what it says, all off is the model integrated by RK4, determinism, and every
bad option or input as a ValueError naming it."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest

from veloce_rt import ModelStatus, Plant, PlantOptions, Veloce, VeloceParams

START = np.array([0.01, 0.02, -0.60, 0.1])
COUNT = 2 * math.pi / 20000  # one encoder count [rad]


def test_default_options_are_the_reference_robot():
    o = PlantOptions()
    assert (o.period, o.substeps, o.torque_limit, o.encoder_counts_per_rev) == (1e-4, 4, 127.0, 20000)
    assert (o.velocity, o.velocity_filter_hz, o.friction_smoothing) == ("backward_difference", 100.0, 1e-3)
    np.testing.assert_array_equal(o.coulomb_friction, np.full(4, 0.02))
    np.testing.assert_array_equal(o.viscous_friction, np.full(4, 0.005))
    assert (o.payload_mass, o.one_period_delay) == (0.0, False)
    assert Plant().options == o
    o.validate()


def test_ideal_options_switch_every_effect_off():
    o = PlantOptions.ideal()
    assert math.isinf(o.torque_limit) and o.encoder_counts_per_rev == 0 and o.velocity == "exact"
    assert o.velocity_filter_hz == 0.0 and not o.coulomb_friction.any() and not o.viscous_friction.any()
    assert o.payload_mass == 0.0 and not o.one_period_delay
    assert Plant.ideal().options == o
    assert PlantOptions.ideal(substeps=1).substeps == 1


def test_keyword_options_reach_the_plant():
    plant = Plant(VeloceParams(), substeps=8, torque_limit=None, coulomb_friction=[0.01, 0.02, 0.03, 0.04],
                  viscous_friction=0.001, velocity="exact", one_period_delay=True, payload_mass=0.05)
    o = plant.options
    assert o.substeps == 8 and math.isinf(o.torque_limit) and o.velocity == "exact" and o.one_period_delay
    np.testing.assert_array_equal(o.coulomb_friction, [0.01, 0.02, 0.03, 0.04])
    np.testing.assert_array_equal(o.viscous_friction, np.full(4, 0.001))
    assert plant.model.params.payload_mass == pytest.approx(0.05)
    # an options object plus keyword overrides
    plant = Plant(options=PlantOptions.ideal(), substeps=2)
    assert plant.options == PlantOptions.ideal(substeps=2)
    assert pickle.loads(pickle.dumps(o)) == o
    assert PlantOptions(**o.to_dict()) == o


def test_starts_at_rest_at_home():
    plant = Plant()
    np.testing.assert_array_equal(plant.X, plant.model.home_pose())
    np.testing.assert_array_equal(plant.Xd, np.zeros(4))
    np.testing.assert_array_equal(plant.q, np.zeros(4))
    assert plant.time == 0.0 and plant.period == 1e-4


def rk4_step(model, X, Xd, tau, h):
    """Classical RK4 on (X, Xd), written as the C++ plant writes it."""
    a1 = model.forward_dynamics(X, Xd, tau)
    v1 = Xd
    v2 = Xd + 0.5 * h * a1
    a2 = model.forward_dynamics(X + 0.5 * h * v1, v2, tau)
    v3 = Xd + 0.5 * h * a2
    a3 = model.forward_dynamics(X + 0.5 * h * v2, v3, tau)
    v4 = Xd + h * a3
    a4 = model.forward_dynamics(X + h * v3, v4, tau)
    return X + (h / 6.0) * (v1 + 2.0 * v2 + 2.0 * v3 + v4), Xd + (h / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4)


@pytest.mark.parametrize("substeps", [1, 4])
def test_ideal_plant_is_the_model_integrated_by_rk4(substeps):
    plant = Plant.ideal(substeps=substeps)
    plant.reset(START)
    model = Veloce()
    tau = np.array([0.5, -0.3, 0.2, 0.1])
    X, Xd = START.copy(), np.zeros(4)
    h = plant.period / substeps
    for _ in range(50):
        for _ in range(substeps):
            X, Xd = rk4_step(model, X, Xd, tau, h)
        np.testing.assert_array_equal(plant.step(tau), tau)
    np.testing.assert_allclose(plant.X, X, rtol=0, atol=1e-15)
    np.testing.assert_allclose(plant.Xd, Xd, rtol=0, atol=1e-13)
    # ideal sensors report the true joint state exactly
    np.testing.assert_array_equal(plant.q, plant.q_true)
    np.testing.assert_array_equal(plant.qd, plant.qd_true)
    np.testing.assert_allclose(plant.q_true, model.inverse_kinematics(plant.X), rtol=0, atol=0)
    np.testing.assert_allclose(plant.qd_true, model.jacobian(plant.X) @ plant.Xd, rtol=1e-14, atol=1e-14)
    assert plant.time == pytest.approx(50 * plant.period, abs=1e-15)


def test_saturates_at_the_torque_limit():
    plant = Plant.ideal(torque_limit=8.0)
    np.testing.assert_array_equal(plant.step([100, -100, 3, -9]), [8, -8, 3, -8])
    assert Plant().options.torque_limit == 127.0
    np.testing.assert_array_equal(Plant().step([200, 0, 0, -200]), [127, 0, 0, -127])


def test_encoder_quantizes_position():
    plant = Plant.ideal(encoder_counts_per_rev=20000)
    plant.reset(START)
    for _ in range(100):
        plant.step([1, 1, -1, 0.5])
        counts = plant.q / COUNT
        np.testing.assert_allclose(counts, np.round(counts), rtol=0, atol=1e-6)
        assert np.max(np.abs(plant.q - plant.q_true)) <= 0.5 * COUNT + 1e-12


def test_backward_difference_velocity_and_low_pass_filter():
    raw = Plant.ideal(encoder_counts_per_rev=20000, velocity="backward_difference")
    filtered = Plant.ideal(encoder_counts_per_rev=20000, velocity="backward_difference", velocity_filter_hz=200.0)
    raw.reset(START)
    filtered.reset(START)
    T = raw.period
    a = 2 * math.pi * 200.0 * T / (1 + 2 * math.pi * 200.0 * T)  # backward-Euler first-order low pass
    raw_spread = filtered_spread = 0.0
    tau = np.array([0.3, 0.3, -0.3, 0.1])
    for k in range(2000):
        q_prev, qd_filtered_prev, q_filtered_prev = raw.q, filtered.qd, filtered.q
        raw.step(tau)
        filtered.step(tau)
        np.testing.assert_allclose(raw.qd, (raw.q - q_prev) / T, rtol=0, atol=1e-9)
        expected = qd_filtered_prev + a * ((filtered.q - q_filtered_prev) / T - qd_filtered_prev)
        np.testing.assert_allclose(filtered.qd, expected, rtol=0, atol=1e-9)
        if k > 1000:
            raw_spread = max(raw_spread, np.max(np.abs(raw.qd - raw.qd_true)))
            filtered_spread = max(filtered_spread, np.max(np.abs(filtered.qd - filtered.qd_true)))
    assert raw_spread > 0.5  # one count per period is 3.1 rad/s
    assert filtered_spread < 0.5 * raw_spread


def test_exact_velocity_with_quantized_position():
    plant = Plant.ideal(encoder_counts_per_rev=5000, velocity="exact")
    plant.reset(START)
    for _ in range(20):
        plant.step([0.2, 0.1, 0.0, -0.1])
    np.testing.assert_array_equal(plant.qd, plant.qd_true)
    assert np.max(np.abs(plant.q - plant.q_true)) > 0


def test_one_period_delay():
    plant = Plant.ideal(one_period_delay=True)
    np.testing.assert_array_equal(plant.step([1, 2, 3, 4]), np.zeros(4))
    np.testing.assert_array_equal(plant.step([5, 6, 7, 8]), [1, 2, 3, 4])
    np.testing.assert_array_equal(plant.step(np.zeros(4)), [5, 6, 7, 8])


def test_delay_and_saturation_compose():
    plant = Plant.ideal(one_period_delay=True, torque_limit=2.0)
    plant.step([10, -10, 1, 0])
    np.testing.assert_array_equal(plant.step(np.zeros(4)), [2, -2, 1, 0])


def _kinetic_energy(plant):
    return plant.model.energy(plant.X, plant.Xd) - plant.model.potential_energy(plant.X)


def _coast(plant, n):
    # Under the holding torque G(q) gravity cancels: without friction the motion is free.
    kinetic = []
    for _ in range(n):
        plant.step(plant.model.joint_gravity(plant.X))
        kinetic.append(_kinetic_energy(plant))
    return np.array(kinetic)


def test_friction_dissipates_energy():
    Xd0 = np.array([0.3, -0.2, 0.1, 2.0])
    rough = Plant.ideal(coulomb_friction=0.05, viscous_friction=0.01)
    smooth = Plant.ideal()
    rough.reset(START, Xd0)
    smooth.reset(START, Xd0)
    rough_ke, smooth_ke = _coast(rough, 200), _coast(smooth, 200)
    assert np.all(np.diff(rough_ke) < 0)
    assert smooth_ke[-1] == pytest.approx(smooth_ke[0], rel=1e-4)
    assert rough_ke[-1] < 0.99 * smooth_ke[-1]


def test_friction_torque_is_tanh_coulomb_plus_viscous():
    # The plant's RK4 step equals a Python RK4 whose derivative subtracts
    # coulomb * tanh(qd / smoothing) + viscous * qd, qd = J_m(X) Xd, from the torque.
    coulomb, viscous, smoothing = np.array([0.05, 0.04, 0.03, 0.02]), 0.01, 0.1
    plant = Plant.ideal(coulomb_friction=coulomb, viscous_friction=viscous, friction_smoothing=smoothing, substeps=1)
    Xd0 = np.array([0.01, -0.02, 0.005, 0.03])
    plant.reset(START, Xd0)
    model = plant.model
    tau = np.array([0.1, 0.2, -0.1, 0.0])

    class WithFriction:
        def forward_dynamics(self, X, Xd, torque):
            qd = model.jacobian(X) @ Xd
            return model.forward_dynamics(X, Xd, torque - (coulomb * np.tanh(qd / smoothing) + viscous * qd))

    X, Xd = START, Xd0
    for _ in range(20):
        X, Xd = rk4_step(WithFriction(), X, Xd, tau, plant.period)
        plant.step(tau)
    np.testing.assert_allclose(plant.X, X, rtol=0, atol=1e-15)
    np.testing.assert_allclose(plant.Xd, Xd, rtol=0, atol=1e-13)
    # and the friction matters at this speed
    X_free, Xd_free = START, Xd0
    for _ in range(20):
        X_free, Xd_free = rk4_step(model, X_free, Xd_free, tau, plant.period)
    assert np.max(np.abs(Xd_free - Xd)) > 1e-4


def test_payload_makes_the_robot_heavier_on_the_lower_part():
    loaded, bare = Plant.ideal(payload_mass=0.1), Plant.ideal()
    assert loaded.model.constants.m_sum - bare.model.constants.m_sum == pytest.approx(0.1, abs=1e-15)
    assert loaded.model.constants.m_up == bare.model.constants.m_up
    G_loaded = loaded.model.joint_gravity(loaded.X)
    G_bare = bare.model.joint_gravity(bare.X)
    # The payload rides the lower part, which chains 2 and 4 (delta = 0) carry.
    assert G_loaded[1] < G_bare[1] - 0.1 and G_loaded[3] < G_bare[3] - 0.1
    # The same as a payload in the parameters.
    np.testing.assert_allclose(G_loaded, Veloce(VeloceParams(payload_mass=0.1)).joint_gravity(bare.X), rtol=1e-14)
    # A plant payload adds to the parameters' payload.
    assert Plant(VeloceParams(payload_mass=0.2), payload_mass=0.1).model.params.payload_mass == pytest.approx(0.3)


def test_unknown_payload_makes_the_plate_sag():
    plant = Plant.ideal(payload_mass=0.1)
    controller_model = Veloce()  # does not know the payload
    for _ in range(100):
        plant.step(controller_model.joint_gravity(plant.X))
    assert plant.X[2] < plant.model.home_pose()[2] - 1e-6


def test_is_deterministic():
    a, b = Plant(), Plant()
    a.reset(START)
    b.reset(START)
    for k in range(500):
        tau = np.array([math.sin(k * 0.01), math.cos(k * 0.02), 0.5, -0.5])
        np.testing.assert_array_equal(a.step(tau), b.step(tau))
    np.testing.assert_array_equal(a.X, b.X)
    np.testing.assert_array_equal(a.qd, b.qd)


def test_reset_restarts_time_and_state():
    plant = Plant()
    for _ in range(10):
        plant.step(np.ones(4))
    plant.reset(START, [0.1, 0, 0, 0])
    assert plant.time == 0.0
    np.testing.assert_array_equal(plant.X, START)
    np.testing.assert_array_equal(plant.Xd, [0.1, 0, 0, 0])
    np.testing.assert_allclose(plant.qd, plant.qd_true, rtol=0, atol=0)  # no history: the true velocity


# --- bad options and inputs ------------------------------------------------------------


@pytest.mark.parametrize(
    "option, value",
    [
        ("period", 0.0),
        ("period", -1e-4),
        ("period", float("nan")),
        ("period", "fast"),
        ("substeps", 0),
        ("substeps", 1001),
        ("substeps", 2.5),
        ("substeps", True),
        ("torque_limit", 0.0),
        ("torque_limit", -8.0),
        ("torque_limit", float("nan")),
        ("encoder_counts_per_rev", -1),
        ("encoder_counts_per_rev", 5000.0),
        ("velocity", "foo"),
        ("velocity", 1),
        ("velocity_filter_hz", -1.0),
        ("velocity_filter_hz", float("inf")),
        ("coulomb_friction", -0.1),
        ("coulomb_friction", [0.1, 0.1, 0.1]),
        ("coulomb_friction", [0.1, 0.1, -0.1, 0.1]),
        ("viscous_friction", float("nan")),
        ("viscous_friction", [[0.1] * 4]),
        ("friction_smoothing", 0.0),
        ("payload_mass", -1.0),
        ("payload_mass", float("inf")),
        ("one_period_delay", "yes"),
    ],
)
def test_bad_option_raises_value_error_naming_it(option, value):
    with pytest.raises(ValueError, match=option):
        Plant(**{option: value})
    with pytest.raises(ValueError, match=option):
        Plant.ideal(**{option: value})
    with pytest.raises(ValueError, match=option):
        PlantOptions(**{option: value})
    # assigned later: caught by validate() or by the plant
    o = PlantOptions()
    try:
        setattr(o, option, value)
    except ValueError as e:
        assert option in str(e)
        return
    assert option in o.validation_error()
    with pytest.raises(ValueError, match=option):
        o.validate()
    with pytest.raises(ValueError, match=option):
        Plant(options=o)


def test_unknown_option_is_a_type_error():
    with pytest.raises(TypeError, match="unknown option 'substep'"):
        Plant(substep=4)


@pytest.mark.parametrize(
    "kwargs, problem",
    [(dict(params="default"), "^params: expected a VeloceParams"), (dict(options={"substeps": 2}), "^options: expected a PlantOptions")],
)
def test_bad_params_or_options_object(kwargs, problem):
    with pytest.raises(ValueError, match=problem):
        Plant(**kwargs)


@pytest.mark.parametrize(
    "X, Xd, problem",
    [
        ([0, 0, -3.0, 0], None, "^X: pose is out of reach"),
        ([float("nan"), 0, -0.6, 0], None, "^X: contains NaN or infinity"),
        ([0, 0, -0.6], None, r"^X: expected shape \(4,\), got \(3,\)"),
        (START, [0, float("inf"), 0, 0], "^Xd: contains NaN or infinity"),
        (START, np.zeros((2, 2)), r"^Xd: expected shape \(4,\), got \(2, 2\)"),
    ],
)
def test_reset_rejects_bad_states(X, Xd, problem):
    plant = Plant()
    with pytest.raises(ValueError, match=problem):
        plant.reset(X, Xd)
    np.testing.assert_array_equal(plant.X, plant.model.home_pose())  # unchanged


def test_reset_rejects_singular_poses():
    p = VeloceParams(plate_radius=0.45)
    q_vertical = -math.acos((p.plate_radius - p.base_radius) / p.arm_length)
    X = [0, 0, -p.arm_length * math.sin(q_vertical) - p.forearm_length, 0]
    plant = Plant(p)
    with pytest.raises(ValueError, match="^X: parallel singularity"):
        plant.reset(X)


@pytest.mark.parametrize(
    "tau, problem",
    [
        ([1.0, 2.0, 3.0], r"^tau: expected shape \(4,\), got \(3,\)"),
        ([float("nan"), 0, 0, 0], "^tau: contains NaN or infinity"),
        ([0, 0, float("inf"), 0], "^tau: contains NaN or infinity"),
        ("zero", "^tau: expected an array of numbers"),
    ],
)
def test_step_rejects_bad_torques(tau, problem):
    plant = Plant()
    with pytest.raises(ValueError, match=problem):
        plant.step(tau)
    with pytest.raises(ValueError, match=problem):
        plant.try_step(tau)
    assert plant.time == 0.0


def test_runaway_state_raises_and_keeps_the_last_good_state():
    plant = Plant.ideal()
    with pytest.raises(ValueError, match="^plant state: .* the state is kept at its last good value"):
        for _ in range(200000):
            plant.step(np.full(4, -50.0))
    assert np.all(np.isfinite(plant.X)) and np.all(np.isfinite(plant.qd))
    t = plant.time
    status, applied = plant.try_step(np.full(4, -50.0))
    assert status != ModelStatus.ok and plant.time == t
    np.testing.assert_array_equal(applied, np.full(4, -50.0))
    status, _ = Plant.ideal().try_step(np.zeros(4))
    assert status == ModelStatus.ok


def test_model_is_a_copy():
    plant = Plant(payload_mass=0.1)
    m = plant.model
    assert isinstance(m, Veloce) and m.params.payload_mass == pytest.approx(0.1)
    assert "Plant t=0 s" in repr(plant)
