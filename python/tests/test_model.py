"""The model through the bindings (mirrors cpp/tests/test_params, test_kinematics,
test_dynamics): parameters, IK/FK, J_m and J_m_dot Xd against finite differences,
dynamics in both forms, gravity, energy, and every bad input as a ValueError naming it."""

from __future__ import annotations

import copy
import math
import pickle
import re
import sys
from pathlib import Path

import numpy as np
import pytest

import veloce_rt
from veloce_rt import ModelStatus, Plant, Veloce, VeloceParams

HOME_Z = -math.sqrt(0.8**2 - (0.3 + 0.3 - 0.1) ** 2)  # docs/model.md section 1: -0.62450 m


# --- version, parameters ---------------------------------------------------------------


def test_version_comes_from_pyproject():
    if sys.version_info >= (3, 11):
        import tomllib
    else:
        import tomli as tomllib
    pyproject = Path(__file__).resolve().parents[2] / "pyproject.toml"
    with open(pyproject, "rb") as f:
        assert veloce_rt.__version__ == tomllib.load(f)["project"]["version"]


def test_params_defaults_are_the_model_table():
    p = VeloceParams()
    assert (p.base_radius, p.arm_length, p.forearm_length, p.plate_radius) == (0.30, 0.30, 0.80, 0.10)
    assert (p.screw_lead, p.upper_offset) == (0.10, 0.0)
    np.testing.assert_allclose(p.actuator_azimuths, np.radians([0, 90, 180, 270]), atol=1e-15)
    assert p.drives_upper == (True, False, True, False)
    assert (p.plate_mass, p.forearm_mass, p.actuator_inertia, p.arm_inertia) == (0.257, 0.080, 0.041, 0.0053)
    assert (p.tool_inertia, p.upper_mass_share, p.payload_mass, p.gravity) == (1e-5, 0.5, 0.0, 9.81)
    assert p.validation_error() == ""
    p.validate()


def test_derived_constants():
    c = Veloce().constants
    assert c.I_tot == pytest.approx(0.0499, abs=1e-12)
    assert c.m_sum == pytest.approx(0.417, abs=1e-12)
    assert c.m_up == pytest.approx(0.2085, abs=1e-12)
    assert c.k == pytest.approx(0.1 / (2 * math.pi), abs=1e-15)
    assert c.gq == pytest.approx((0.3 * 0.04 + 3 * 0.0053 / 0.09 * 0.15) * 9.81, abs=1e-12)
    np.testing.assert_array_equal(c.delta, [1, 0, 1, 0])


def test_params_keyword_construction_repr_copy_pickle():
    p = VeloceParams(payload_mass=0.1, drives_upper=[0, 1, 0, 1], actuator_azimuths=(0.1, 1.6, 3.2, 4.8))
    assert p.payload_mass == 0.1 and p.drives_upper == (False, True, False, True)
    assert p != VeloceParams()
    assert eval(repr(p), {"VeloceParams": VeloceParams}) == p
    assert VeloceParams(**p.to_dict()) == p
    assert pickle.loads(pickle.dumps(p)) == p
    q = copy.deepcopy(p)
    q.payload_mass = 0.2
    assert p.payload_mass == 0.1
    assert VeloceParams.field_names[0] == "base_radius" and len(VeloceParams.field_names) == 16
    assert Veloce(p).params == p


@pytest.mark.parametrize(
    "field, value, names",
    [
        ("base_radius", -0.3, "base_radius"),
        ("arm_length", 0.0, "arm_length"),
        ("forearm_length", float("nan"), "forearm_length"),
        ("forearm_length", 0.4, "forearm_length"),  # impossible geometry: home does not exist
        ("plate_radius", -0.1, "plate_radius"),
        ("screw_lead", 0.0, "screw_lead"),
        ("plate_mass", -1.0, "plate_mass"),
        ("forearm_mass", -0.1, "forearm_mass"),
        ("actuator_inertia", 0.0, "actuator_inertia"),
        ("arm_inertia", -1e-3, "arm_inertia"),
        ("tool_inertia", 0.0, "tool_inertia"),
        ("upper_mass_share", 1.5, "upper_mass_share"),
        ("payload_mass", -2.0, "payload_mass"),
        ("gravity", -9.81, "gravity"),
        ("gravity", float("inf"), "gravity"),
        ("upper_offset", float("inf"), "upper_offset"),
        ("drives_upper", (False, False, False, False), "drives_upper"),
        ("drives_upper", (True, True, True, True), "drives_upper"),
        ("drives_upper", (True, False), "drives_upper"),
        ("drives_upper", (2, 0, 1, 0), "drives_upper"),
        ("actuator_azimuths", [0.0, 1.0, 2.0], "actuator_azimuths"),
        ("actuator_azimuths", [0.0, 1.0, 2.0, float("nan")], "actuator_azimuths"),
        ("base_radius", "wide", "base_radius"),
        ("base_radius", None, "base_radius"),
    ],
)
def test_bad_parameter_raises_value_error_naming_it(field, value, names):
    with pytest.raises(ValueError, match=names):
        VeloceParams(**{field: value})
    # The same through attribute assignment, caught by validate() and by Veloce()/Plant().
    p = VeloceParams()
    try:
        setattr(p, field, value)
    except ValueError as e:  # a type or finiteness problem is caught at assignment
        assert names in str(e)
        return
    with pytest.raises(ValueError, match=names):
        p.validate()
    assert names in p.validation_error()
    with pytest.raises(ValueError, match=names):
        Veloce(p)
    with pytest.raises(ValueError, match=names):
        Plant(p)


def test_unknown_parameter_is_a_type_error():
    with pytest.raises(TypeError, match="unknown field 'base_radiu'"):
        VeloceParams(base_radiu=0.3)


def test_params_argument_must_be_params():
    with pytest.raises(ValueError, match="params"):
        Veloce(params={"base_radius": 0.3})


# --- kinematics ------------------------------------------------------------------------


def test_home_is_zero_joint_angles(model):
    X = model.home_pose()
    np.testing.assert_allclose(X, [0, 0, HOME_Z, 0], atol=1e-15)
    np.testing.assert_allclose(model.inverse_kinematics(X), np.zeros(4), atol=1e-12)


def test_inverse_then_forward_round_trip(model, pose):
    q = model.inverse_kinematics(pose)
    X, info = model.forward_kinematics_info(q)
    assert info.converged and info.status == ModelStatus.ok and info.iterations <= 12
    assert np.max(np.abs(X - pose)) < 1e-10
    np.testing.assert_array_equal(model.forward_kinematics(q), X)


def test_forward_kinematics_warm_start_needs_few_iterations(model, pose):
    X_next = pose + 2e-4 * np.array([0.5, -0.5, 0.5, 1.0])  # one 10 kHz period at 2 m/s
    X, info = model.forward_kinematics_info(model.inverse_kinematics(X_next), pose)
    assert info.converged and info.iterations <= 3
    assert np.max(np.abs(X - X_next)) < 1e-10


def test_forward_kinematics_settings(model):
    q = model.inverse_kinematics([0.1, -0.05, -0.6, 0.3])
    X, info = model.forward_kinematics_info(q, settings=veloce_rt.ForwardKinematicsSettings(max_iterations=1))
    assert X is None and info.status == ModelStatus.not_converged and info.iterations == 1
    with pytest.raises(ValueError, match=r"q: forward kinematics did not converge \(residual .* after 1 iterations\)"):
        model.forward_kinematics(q, settings=veloce_rt.ForwardKinematicsSettings(max_iterations=1))
    X = model.forward_kinematics(q, settings=veloce_rt.ForwardKinematicsSettings(tolerance=1e-6))
    assert np.max(np.abs(X - [0.1, -0.05, -0.6, 0.3])) < 1e-5


def central_difference(f, x, h=1e-6, direction=None):
    """Columns d f / d x_j, or the directional derivative along `direction`."""
    if direction is not None:
        return (f(x + h * direction) - f(x - h * direction)) / (2 * h)
    return np.column_stack([(f(x + h * e) - f(x - h * e)) / (2 * h) for e in np.eye(len(x))])


def test_jacobian_matches_central_differences(model, pose):
    Jm = model.jacobian(pose)
    assert Jm.shape == (4, 4) and Jm.dtype == np.float64
    fd = central_difference(model.inverse_kinematics, pose)
    np.testing.assert_allclose(Jm, fd, rtol=0, atol=1e-6 * max(1.0, np.abs(Jm).max()))


def test_jdot_xdot_matches_time_derivative_of_jacobian(model, state):
    X, Xd = state
    jdx = model.jdot_xdot(X, Xd)
    fd = central_difference(model.jacobian, X, direction=Xd) @ Xd
    np.testing.assert_allclose(jdx, fd, rtol=0, atol=1e-6 * max(1.0, np.abs(jdx).max()))


def test_jdot_xdot_is_the_joint_acceleration_at_zero_xdd(model, state):
    # q(t) = IK(X + t Xd): q'' = J_m_dot Xd when Xdd = 0.
    X, Xd = state
    h = 1e-4
    qdd = (model.inverse_kinematics(X + h * Xd) - 2 * model.inverse_kinematics(X) + model.inverse_kinematics(X - h * Xd)) / h**2
    np.testing.assert_allclose(model.jdot_xdot(X, Xd), qdd, rtol=0, atol=1e-4 * max(1.0, np.abs(qdd).max()))


def test_cartesian_velocity_inverts_the_jacobian(model, state):
    X, Xd = state
    qd = model.joint_velocity(X, Xd)
    np.testing.assert_allclose(qd, model.jacobian(X) @ Xd, rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(model.cartesian_velocity(X, qd), Xd, rtol=0, atol=1e-10)


# --- dynamics --------------------------------------------------------------------------


def test_joint_mass_matrix_is_symmetric_positive_definite(model, pose):
    M = model.joint_mass_matrix(pose)
    np.testing.assert_allclose(M, M.T, rtol=0, atol=1e-12 * np.linalg.norm(M))
    eig = np.linalg.eigvalsh(M)
    assert eig.min() > 0
    assert eig.min() >= model.constants.I_tot * (1 - 1e-12)  # never lighter than the bare actuators
    np.linalg.cholesky(M)


def test_cartesian_mass_matrix_is_symmetric_positive_definite(model, pose):
    c = model.constants
    Jm = model.jacobian(pose)
    Mc = c.M_tot + c.I_tot * Jm.T @ Jm
    assert np.linalg.eigvalsh(Mc).min() > 0


def test_cartesian_and_joint_forms_agree(model, state, rng):
    X, Xd = state
    tau = rng.uniform(-8, 8, 4)
    Xdd = model.forward_dynamics(X, Xd, tau)
    qdd = model.jacobian(X) @ Xdd + model.jdot_xdot(X, Xd)
    jd = model.joint_dynamics(X, Xd)
    np.testing.assert_array_equal(jd.M, model.joint_mass_matrix(X))
    np.testing.assert_array_equal(jd.Nqd, model.joint_coriolis(X, Xd))
    np.testing.assert_array_equal(jd.G, model.joint_gravity(X))
    tau_joint = jd.M @ qdd + jd.Nqd + jd.G
    np.testing.assert_allclose(tau_joint, tau, rtol=0, atol=1e-9 * max(1.0, np.linalg.norm(tau)))


def test_coriolis_is_quadratic_in_velocity(model, state):
    X, Xd = state
    np.testing.assert_allclose(model.joint_coriolis(X, 2 * Xd), 4 * model.joint_coriolis(X, Xd), rtol=1e-12, atol=1e-14)
    np.testing.assert_array_equal(model.joint_coriolis(X, np.zeros(4)), np.zeros(4))


def test_inverse_dynamics_inverts_forward_dynamics(model, state, rng):
    X, Xd = state
    tau = rng.uniform(-8, 8, 4)
    Xdd = model.forward_dynamics(X, Xd, tau)
    np.testing.assert_allclose(model.inverse_dynamics(X, Xd, Xdd), tau, rtol=0, atol=1e-9)


def test_holding_torque_is_the_joint_gravity(model, pose):
    Xdd = model.forward_dynamics(pose, np.zeros(4), model.joint_gravity(pose))
    np.testing.assert_allclose(Xdd, np.zeros(4), rtol=0, atol=1e-10)


def independent_potential(p: VeloceParams, X: np.ndarray, q: np.ndarray) -> float:
    """Gravity's potential from the parameters alone (docs/model.md section 3), not the C++ energy()."""
    k = p.screw_lead / (2 * math.pi)
    half_forearm = p.forearm_mass / 2
    plate = p.plate_mass + 4 * half_forearm
    m_up = p.upper_mass_share * plate
    m_arm = 3 * p.arm_inertia / p.arm_length**2
    U = p.gravity * ((plate + p.payload_mass) * X[2] + m_up * (p.upper_offset + k * X[3]))
    for qi in q:
        U += p.gravity * half_forearm * (-p.arm_length * math.sin(qi))  # elbow masses
        U += p.gravity * m_arm * (-0.5 * p.arm_length * math.sin(qi))  # arm centres of mass
    return U


@pytest.mark.parametrize(
    "params",
    [VeloceParams(), VeloceParams(payload_mass=0.3), VeloceParams(upper_mass_share=0.3, upper_offset=0.02)],
    ids=["default", "payload", "uneven"],
)
def test_gravity_is_the_gradient_of_the_potential_through_forward_kinematics(params):
    # Independent statics: G(q) = dU/dq, U evaluated at X = FK(q), numerically in joint space.
    model = Veloce(params)
    home = model.home_pose()
    for X0 in (home, np.array([0.08, -0.05, -0.65, 0.4])):
        q0 = model.inverse_kinematics(X0)

        def U(q, X0=X0):
            return independent_potential(params, model.forward_kinematics(q, X0), q)

        h = 1e-6
        dU = np.array([(U(q0 + h * e) - U(q0 - h * e)) / (2 * h) for e in np.eye(4)])
        np.testing.assert_allclose(model.joint_gravity(X0), dU, rtol=0, atol=1e-7)
        np.testing.assert_allclose(model.potential_energy(X0), independent_potential(params, X0, q0), rtol=1e-13, atol=1e-13)


def test_gravity_at_home_is_about_minus_0_68_newton_metre_per_motor(model):
    G = model.joint_gravity(model.home_pose())
    np.testing.assert_allclose(G, np.full(4, G[0]), rtol=0, atol=1e-12)  # symmetric robot
    assert G[0] == pytest.approx(-0.6845, abs=5e-4)


def test_energy_is_kinetic_plus_potential(model, state):
    X, Xd = state
    c = model.constants
    qd = model.jacobian(X) @ Xd
    kinetic = 0.5 * Xd @ c.M_tot @ Xd + 0.5 * c.I_tot * qd @ qd
    assert model.energy(X, Xd) == pytest.approx(kinetic + model.potential_energy(X), rel=1e-13, abs=1e-13)


def test_energy_is_conserved_with_zero_torque():
    # RK4 at 0.1 ms over 0.1 s from a moving start, on a plant with every effect off.
    plant = Plant.ideal()
    X0, Xd0 = np.array([0.02, -0.01, -0.62, 0.1]), np.array([0.2, -0.1, 0.1, 1.0])
    plant.reset(X0, Xd0)
    model = plant.model
    E0 = model.energy(X0, Xd0)
    worst = 0.0
    for _ in range(1000):
        plant.step(np.zeros(4))
        worst = max(worst, abs(model.energy(plant.X, plant.Xd) - E0))
    assert plant.time == pytest.approx(0.1, abs=1e-12)
    assert np.linalg.norm(plant.X - X0) > 1e-3  # it fell and moved: not trivially at rest
    assert worst / abs(E0) < 1e-9


# --- inputs and their errors -----------------------------------------------------------


def test_accepts_array_likes_and_returns_fresh_float64_arrays(model):
    X = model.home_pose()
    for like in (list(X), tuple(X), X.astype(np.float32), np.array([0, 0, -1, 0]) * 0.6):
        q = model.inverse_kinematics(like)
        assert q.shape == (4,) and q.dtype == np.float64
    X_view = np.zeros((2, 4))
    X_view[0] = X
    model.inverse_kinematics(X_view[0])
    model.inverse_kinematics(np.tile(X, 2)[::2] * 0 + X)  # non-contiguous input
    a, b = model.home_pose(), model.home_pose()
    a[0] = 1.0
    assert b[0] == 0.0


def _every_method(model):
    """(method name, keyword arguments) with valid values, for every array-taking method."""
    X = np.array([0.02, 0.01, -0.6, 0.1])
    Xd = np.array([0.1, -0.2, 0.05, 0.5])
    q = model.inverse_kinematics(X)
    return [
        ("inverse_kinematics", {"X": X}),
        ("forward_kinematics", {"q": q, "guess": X}),
        ("forward_kinematics_info", {"q": q, "guess": X}),
        ("jacobian", {"X": X}),
        ("jdot_xdot", {"X": X, "Xd": Xd}),
        ("cartesian_velocity", {"X": X, "qd": q}),
        ("joint_velocity", {"X": X, "Xd": Xd}),
        ("forward_dynamics", {"X": X, "Xd": Xd, "tau": np.ones(4)}),
        ("joint_dynamics", {"X": X, "Xd": Xd}),
        ("joint_mass_matrix", {"X": X}),
        ("joint_coriolis", {"X": X, "Xd": Xd}),
        ("joint_gravity", {"X": X}),
        ("inverse_dynamics", {"X": X, "Xd": Xd, "Xdd": np.ones(4)}),
        ("energy", {"X": X, "Xd": Xd}),
        ("potential_energy", {"X": X}),
    ]


BAD_VALUES = [
    (np.zeros(3), r"expected shape \(4,\), got \(3,\)"),
    (np.zeros(5), r"expected shape \(4,\), got \(5,\)"),
    (np.zeros((4, 1)), r"expected shape \(4,\), got \(4, 1\)"),
    (1.0, r"expected shape \(4,\), got \(\)"),
    ([0.0, float("nan"), 0.0, 0.0], "contains NaN or infinity"),
    ([0.0, 0.0, float("inf"), 0.0], "contains NaN or infinity"),
    ([0.0, 0.0, -float("inf"), 0.0], "contains NaN or infinity"),
    ("abcd", "expected an array of numbers"),
    (None, "expected an array of numbers, got None"),
    ([[1, 2], [3]], "expected an array of numbers"),
]

OPTIONAL_ARGS = {("forward_kinematics", "guess"), ("forward_kinematics_info", "guess"), ("joint_dynamics", "Xd")}
METHOD_ARGS = [(name, arg) for name, kwargs in _every_method(Veloce()) for arg in kwargs]


@pytest.mark.parametrize("name, arg", METHOD_ARGS, ids=[f"{n}-{a}" for n, a in METHOD_ARGS])
@pytest.mark.parametrize("bad, problem", BAD_VALUES, ids=[f"bad{i}" for i in range(len(BAD_VALUES))])
def test_every_bad_array_raises_value_error_naming_the_argument(model, name, arg, bad, problem):
    kwargs = dict(_every_method(model))[name]
    getattr(model, name)(**kwargs)  # valid as given
    if bad is None and (name, arg) in OPTIONAL_ARGS:
        return  # None is a valid value there
    kwargs = {**kwargs, arg: bad}
    with pytest.raises(ValueError, match=f"^{arg}: {problem}"):
        getattr(model, name)(**kwargs)


POSE_METHODS = [name for name, kwargs in _every_method(Veloce()) if "X" in kwargs]


@pytest.mark.parametrize("name", POSE_METHODS)
@pytest.mark.parametrize("X_bad", [[0, 0, -2.0, 0], [1.5, 0, -0.6, 0], [0.7, 0.7, -0.4, 0]], ids=["deep", "wide", "diagonal"])
def test_out_of_reach_pose_raises_value_error(model, name, X_bad):
    kwargs = {**dict(_every_method(model))[name], "X": np.array(X_bad, dtype=float)}
    with pytest.raises(ValueError, match="^X: pose is out of reach of the kinematic chains$"):
        getattr(model, name)(**kwargs)


def _serial_singular_pose(model):
    # Bisect on z for where the chains stretch straight (|G| = rho) and step just inside.
    inside, outside = -0.6, -1.2
    for _ in range(200):
        mid = 0.5 * (inside + outside)
        try:
            model.inverse_kinematics([0, 0, mid, 0])
            inside = mid
        except ValueError:
            outside = mid
    return np.array([0, 0, inside, 0])


@pytest.mark.parametrize("name", [n for n in POSE_METHODS if n != "inverse_kinematics"])
def test_serial_singularity_raises_value_error(model, name):
    X = _serial_singular_pose(model)
    model.inverse_kinematics(X)  # IK itself exists there
    kwargs = {**dict(_every_method(model))[name], "X": X}
    with pytest.raises(ValueError, match=r"^X: serial singularity"):
        getattr(model, name)(**kwargs)


def _parallel_singular_robot():
    # Plate joints further out than the motors (r > R): at q = -acos((r - R) / L_a) every
    # forearm hangs vertically and A loses the x and y directions.
    p = VeloceParams(plate_radius=0.45)
    q_vertical = -math.acos((p.plate_radius - p.base_radius) / p.arm_length)
    X = np.array([0, 0, -p.arm_length * math.sin(q_vertical) - p.forearm_length, 0])
    return Veloce(p), X, q_vertical


@pytest.mark.parametrize("name", [n for n in POSE_METHODS if n != "inverse_kinematics"])
def test_parallel_singularity_raises_value_error(name):
    model, X, q_vertical = _parallel_singular_robot()
    np.testing.assert_allclose(model.inverse_kinematics(X), np.full(4, q_vertical), atol=1e-9)
    kwargs = {**dict(_every_method(Veloce()))[name], "X": X}
    if name == "cartesian_velocity":
        kwargs["qd"] = np.zeros(4)
    with pytest.raises(ValueError, match=r"^X: parallel singularity"):
        getattr(model, name)(**kwargs)
    model.jacobian(X + np.array([0, 0, -0.1, 0]))  # regular away from it


def test_forward_kinematics_failure_names_q(model):
    with pytest.raises(ValueError, match="^q: forward kinematics did not converge"):
        model.forward_kinematics(np.full(4, 3.0))
    X, info = model.forward_kinematics_info(np.full(4, 3.0))
    assert X is None and not info.converged and info.status != ModelStatus.ok


def test_forward_kinematics_from_an_unreachable_guess_restarts_from_home(model):
    q = model.inverse_kinematics([0.05, 0.05, -0.6, 0.2])
    np.testing.assert_allclose(model.forward_kinematics(q, [0, 0, -3, 0]), [0.05, 0.05, -0.6, 0.2], atol=1e-10)


@pytest.mark.parametrize(
    "settings, problem",
    [
        ("fast", "settings: expected a ForwardKinematicsSettings"),
        (dict(max_iterations=-1), "^max_iterations must lie in"),
        (dict(tolerance=0.0), "^tolerance must be positive"),
        (dict(max_iterations=2.5), "max_iterations: expected an integer"),
    ],
)
def test_bad_forward_kinematics_settings(model, settings, problem):
    with pytest.raises(ValueError, match=problem):
        if isinstance(settings, dict):
            settings = veloce_rt.ForwardKinematicsSettings(**settings)
        model.forward_kinematics(np.zeros(4), settings=settings)


def test_model_status_enum_and_messages():
    assert ModelStatus.ok.message == "ok"
    assert re.search("out of reach", ModelStatus.out_of_reach.message)
    assert {s.name for s in ModelStatus.__members__.values()} == {
        "ok", "not_finite", "out_of_reach", "serial_singularity", "parallel_singularity", "not_converged",
    }


def test_model_pickles_and_prints(model):
    clone = pickle.loads(pickle.dumps(Veloce(VeloceParams(payload_mass=0.2))))
    assert clone.params.payload_mass == 0.2
    assert repr(model).startswith("Veloce(VeloceParams(base_radius=0.3")
