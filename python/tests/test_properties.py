"""Property-based fuzzing of the public API's input validation (Hypothesis).

For arbitrary shapes, dtypes, magnitudes and NaN/inf, every call either returns finite results
of the documented shape or raises ValueError/TypeError whose message starts with the name of
the argument; it never crashes, never hands back a NaN or an infinity and never silently
accepts a complex, string, bool or object array. The "ci" profile keeps the suite to a few
seconds (few examples, no deadline: the first call of a module may be slow); set
HYPOTHESIS_PROFILE=nightly for a longer search (the profiles: conftest.py).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import veloce_rt as vr

# Magnitudes like 1e300 are cast to float16/float32 before they are drawn into such arrays
# (magnitudes_of): they become inf there on purpose, and the cast warns of the overflow.
pytestmark = pytest.mark.filterwarnings("ignore:overflow encountered in cast:RuntimeWarning")


MODEL = vr.Veloce()
HOME = MODEL.home_pose()
TRAJ = vr.paper_scenario()

finite = st.floats(allow_nan=False, allow_infinity=False, width=64)
any_float = st.floats(allow_nan=True, allow_infinity=True, width=64)
magnitudes = st.sampled_from([0.0, 1e-300, 1e-3, 0.1, 1.0, 1e3, 1e150, 1e300, -1e300, math.nan, math.inf, -math.inf])



def magnitudes_of(dtype):
    """The magnitudes as values of dtype: 1e300 is inf in float32 and 1e-300 is 0. An element
    that the array's cast would change is invalid for Hypothesis (newer releases refuse it)."""
    return magnitudes.map(lambda v: float(np.asarray(v, dtype=np.float64).astype(dtype)))


# Arrays of any of the dtypes numpy has, of shapes near the right one.
shapes = st.sampled_from([(), (1,), (3,), (4,), (5,), (4, 1), (1, 4), (4, 4), (2, 4), (0,)])
real_dtypes = st.sampled_from([np.float64, np.float32, np.float16, np.int64, np.int32, np.uint8])
bad_dtypes = st.sampled_from([np.complex128, np.complex64, np.bool_, "U4", "S4", object])


@st.composite
def real_arrays(draw, shape=None):
    shp = draw(shapes) if shape is None else shape
    dt = draw(real_dtypes)
    if np.issubdtype(dt, np.floating):
        elements = st.one_of(magnitudes_of(dt), st.floats(width=np.dtype(dt).itemsize * 8, allow_nan=True, allow_infinity=True))
    else:
        info = np.iinfo(dt)
        elements = st.integers(int(info.min), int(info.max))
    return draw(hnp.arrays(dt, shp, elements=elements))


@st.composite
def bad_arrays(draw):
    dt = draw(bad_dtypes)
    base = np.array(HOME) if draw(st.booleans()) else np.zeros(4)
    if dt in (np.complex128, np.complex64):
        return (base + 1j * draw(finite)).astype(dt)
    if dt is np.bool_:
        return base.astype(bool)
    if dt is object:
        return base.astype(object)
    return base.astype(dt)


def _is_vec4(a) -> bool:
    a = np.asarray(a)
    return a.shape == (4,)


def _check_error(e: BaseException, name: str) -> None:
    assert isinstance(e, (ValueError, TypeError)), repr(e)
    assert str(e).split(":", 1)[0].split(" ", 1)[0] in (name, "X", "Xd", "Xdd", "q", "qd", "tau", "guess"), str(e)


def _check_finite(result) -> None:
    if isinstance(result, float):
        assert math.isfinite(result)
    else:
        assert np.isfinite(np.asarray(result, dtype=float)).all(), result


ONE_ARG = ["inverse_kinematics", "jacobian", "joint_mass_matrix", "joint_gravity", "potential_energy", "forward_kinematics"]
TWO_ARGS = ["jdot_xdot", "cartesian_velocity", "joint_velocity", "joint_coriolis", "energy"]


@pytest.mark.parametrize("function", ONE_ARG)
@given(x=real_arrays())
def test_one_argument_model_functions(function, x):
    arg = x
    if function == "forward_kinematics" and _is_vec4(x):
        arg = x  # joint angles
    try:
        result = getattr(MODEL, function)(arg)
    except (ValueError, TypeError) as e:
        _check_error(e, "X")
        return
    assert _is_vec4(x), f"{function} accepted shape {x.shape}"
    assert np.isfinite(x.astype(float)).all(), f"{function} accepted {x}"
    _check_finite(result)


@pytest.mark.parametrize("function", TWO_ARGS)
@given(v=real_arrays(), scale=magnitudes)
def test_two_argument_model_functions_never_return_non_finite(function, v, scale):
    X = HOME + np.array([0.01, -0.02, 0.03, 0.1]) * (0.0 if not math.isfinite(scale) else min(abs(scale), 1.0))
    try:
        result = getattr(MODEL, function)(X, v)
    except (ValueError, TypeError) as e:
        _check_error(e, "Xd")
        return
    assert _is_vec4(v) and np.isfinite(v.astype(float)).all()
    _check_finite(result)


@pytest.mark.parametrize("function", ONE_ARG[:3] + TWO_ARGS[:2])
@given(bad=bad_arrays())
def test_complex_string_bool_and_object_arrays_are_refused(function, bad):
    args = (bad,) if function in ONE_ARG else (HOME, bad)
    with pytest.raises((ValueError, TypeError)) as e:
        getattr(MODEL, function)(*args)
    assert str(e.value).split(":", 1)[0] in ("X", "Xd", "qd"), str(e.value)


@given(t=st.one_of(any_float, st.text(max_size=3), st.booleans(), st.complex_numbers(), st.none()))
def test_trajectory_sample_accepts_only_a_finite_real_time(t):
    try:
        s = TRAJ.sample(t)
    except (ValueError, TypeError) as e:
        assert str(e).startswith("t:"), str(e)
        assert not (isinstance(t, float) and math.isfinite(t)), f"refused a finite time {t}"
        return
    assert isinstance(t, float) and math.isfinite(t)
    for v in s.values():
        assert np.isfinite(v).all()


CONTROLLERS = [vr.PD, vr.ExFastNmpcPd]


@pytest.mark.parametrize("make", CONTROLLERS)
@given(q=real_arrays(), qd=real_arrays(), t=st.one_of(any_float, st.booleans(), st.text(max_size=2)))
def test_step_either_refuses_or_returns_a_finite_torque(make, q, qd, t):
    c = make()
    try:
        torque, info = c.step(q, qd, TRAJ, t)
    except (ValueError, TypeError) as e:
        assert str(e).split(":", 1)[0] in ("q", "qd", "t"), str(e)
        return
    assert _is_vec4(q) and _is_vec4(qd) and isinstance(t, float) and math.isfinite(t)
    assert np.isfinite(torque).all()
    if not (np.isfinite(q.astype(float)).all() and np.isfinite(qd.astype(float)).all()):
        assert info["status"] == "fault" and not np.any(torque), info


SETTINGS = {
    vr.PdSettings: None,
    vr.ExFastSettings: None,
}


@pytest.mark.parametrize("cls", list(SETTINGS))
@given(data=st.data())
def test_settings_validation_names_the_keyword(cls, data):
    name = data.draw(st.sampled_from(cls.field_names))
    value = data.draw(
        st.one_of(
            any_float,
            magnitudes,
            st.integers(-10**12, 10**12),
            st.booleans(),
            st.text(max_size=4),
            st.complex_numbers(allow_nan=False),
            real_arrays(),
        )
    )
    try:
        s = cls(**{name: value})
    except (ValueError, TypeError) as e:
        first = str(e).split(" ", 1)[0].rstrip(":")
        assert first == name or first in cls.field_names, f"{cls.__name__}({name}={value!r}): {e}"
        return
    # Accepted: the value must have been a sensible one of the field's kind. The flat value of
    # a keyword is read from to_dict(): the attribute "observer" is the nested ObserverSettings
    # (1:1 with C++), its flat keyword observer.enabled (docs/architecture.md).
    current = cls().to_dict()[name]
    if isinstance(current, bool):
        assert isinstance(value, (bool, np.bool_)) or value in (0, 1)
    elif isinstance(current, str):
        assert isinstance(value, str)
    else:
        assert not isinstance(value, (bool, str, complex)), f"{name}={value!r} accepted"
        got = s.to_dict()[name]
        assert np.isfinite(np.asarray(got, dtype=float)).all() or name in ("torque_limit",), f"{name}={got!r}"


@given(duration=st.one_of(any_float, st.booleans(), st.text(max_size=2), st.integers(-5, 0)),
       log_every=st.one_of(st.integers(-3, 0), st.booleans(), st.floats(), st.text(max_size=1)))  # fmt: skip
def test_simulate_refuses_bad_durations_and_log_every(duration, log_every):
    with pytest.raises((ValueError, TypeError)) as e:
        vr.simulate(vr.PD(), TRAJ, duration=duration, log_every=log_every)
    assert str(e.value).split(":", 1)[0] in ("duration", "log_every"), str(e.value)
