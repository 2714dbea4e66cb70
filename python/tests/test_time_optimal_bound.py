"""The time-scaling governor's time-optimal bound (TimeScaling.time_optimal_time,
time_optimal_duration) against an independent TOPP-RA: the toppra package (Pham and Pham 2018).

The governor computes its bound itself at construction: controllable sets on a grid of path
time with first-order interpolation, then a greedy forward pass (cpp/src/time_scaling.cpp).
Here toppra solves the same problem on its own: the geometric path is the reference in pose
coordinates X(s), s the trajectory's own time (a small geometric-path class that evaluates
reference.sample(s), so both see the same path exactly); the torque limit is toppra's
JointTorqueConstraint with inv_dyn = Veloce().inverse_dynamics and no friction; the cap
s' <= 1 is toppra's JointVelocityConstraintVarying with |Xd_i| <= |X'_i(s)|. The duration is
that of toppra's profile (constant s'' between its grid points, as ParametrizeConstAccel
plays it): the sum of 2 ds / (s'_i + s'_i+1).

The tolerances come from the two discretizations. First-order interpolation keeps the limit at
both ends of each grid step, so it is conservative: its duration converges to the true optimum
from above, in O(ds); collocation (the limit at the grid points only) converges from below.
toppra on a fine grid (4000 steps, ds = 30-37.5 us) brackets the optimum between its two
schemes within 0.02 % (measured: 0.011-0.018 %). The governor's default grid (ds = 1 ms) is
measured 0.26-0.52 % above toppra's fine interpolation, and 0.015-0.037 % at ds = 0.1 ms: the
O(ds) of its scheme. So
the assertions: within 1 % at the default grid, within 0.1 % at 0.1 ms, and never below the
fine collocation value (a bound below the optimum would be wrong, not coarse). On the
governor's own grid, with the same scheme, toppra's controllable sets are the governor's
braking curve to rounding, and so are the durations (to 1e-6): both forward passes keep the
limit at both ends of a step. (The governor's pass once checked the limit at the step's start
only: its profile then passed 8 N m at the far end of some steps, up to 9.04 N m, and its
bound came out 0.045-0.053 % shorter than toppra's on the same grid; this test found it.)
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import toppra
import toppra.algorithm
import toppra.constraint
from toppra.constraint import DiscretizationType
from toppra.interpolator import AbstractGeometricPath

import veloce_rt as vr

LIMIT = 8.0  # N m, the controllers' torque_limit
DWELL = 1e-3  # s
FINE_STEPS = 4000

# name: (waypoints, move_time, whether the move is within the limit at s' = 1)
CASES = {
    # the pick-and-place's across move (pick_up -> place_up, the tool turning by 30 deg): 5.2 g at 0.15 s
    "across-0.15": ([[-0.1, 0.0, -0.6, 0.0], [0.1, 0.0, -0.6, math.pi / 6]], 0.15, False),
    "across-0.12": ([[-0.1, 0.0, -0.6, 0.0], [0.1, 0.0, -0.6, math.pi / 6]], 0.12, False),
    # a vertical stroke of 0.15 m on the axis, up: 6.1 g at 0.12 s
    "stroke-0.12": ([[0.0, 0.0, -0.70, 0.0], [0.0, 0.0, -0.55, 0.0]], 0.12, False),
    # the pick-and-place's lift (0.05 m): 2.0 g at 0.12 s, within the limit
    "lift-0.12": ([[-0.1, 0.0, -0.65, 0.0], [-0.1, 0.0, -0.60, 0.0]], 0.12, True),
}

MODEL = vr.Veloce()


def inverse_dynamics(X, Xd, Xdd):
    return np.asarray(MODEL.inverse_dynamics(X, Xd, Xdd))


class ReferencePath(AbstractGeometricPath):
    """The reference's pose X(s) over s in [0, end] (its own time), exactly as it samples it."""

    def __init__(self, reference, end):
        self.reference = reference
        self.end = end

    @property
    def dof(self):
        return 4

    @property
    def path_interval(self):
        return np.array([0.0, self.end])

    def __call__(self, path_positions, order=0):
        key = ("X", "Xd", "Xdd")[order]
        s = np.asarray(path_positions, dtype=float)
        if s.ndim == 0:
            return np.asarray(self.reference.sample(float(s))[key])
        return np.array([self.reference.sample(float(x))[key] for x in s])


def toppra_instance(path, steps, scheme):
    torque = toppra.constraint.JointTorqueConstraint(
        inverse_dynamics, np.tile([-LIMIT, LIMIT], (4, 1)), np.zeros(4), discretization_scheme=scheme
    )
    # s' <= 1: |Xd_i| = |X'_i| s' <= |X'_i| (no bound where X'_i = 0, as at the move's ends)
    speed_cap = toppra.constraint.JointVelocityConstraintVarying(lambda s: np.outer(np.abs(path(s, 1)), [-1.0, 1.0]))
    grid = np.linspace(0.0, path.end, steps + 1)
    return toppra.algorithm.TOPPRA(
        [torque, speed_cap], path, gridpoints=grid, solver_wrapper="seidel", parametrizer="ParametrizeConstAccel"
    )


def toppra_solve(path, steps, scheme):
    """toppra's time-optimal profile from s' = 1 to s' = 1 (the path rests at both ends: any
    s' is the same state there): (duration, grid, s' at the grid, controllable sets K)."""
    instance = toppra_instance(path, steps, scheme)
    _, sd, _, K = instance.compute_parameterization(1.0, 1.0, return_data=True)
    assert sd is not None and np.all(np.isfinite(sd)), "toppra found no parameterization"
    grid = instance.gridpoints
    return float(np.sum(2.0 * np.diff(grid) / (sd[:-1] + sd[1:]))), grid, sd, K


def governor(reference, grid_step=1e-3, **kwargs):
    return vr.TimeScaling(reference, margin=0.0, torque_limit=LIMIT, grid_step=grid_step, **kwargs)


@pytest.fixture(scope="module", params=list(CASES))
def case(request):
    waypoints, move_time, feasible = CASES[request.param]
    reference = vr.Trajectory.point_to_point(np.array(waypoints), move_time=move_time, dwell=DWELL)
    path = ReferencePath(reference, move_time)
    interpolation, *_ = toppra_solve(path, FINE_STEPS, DiscretizationType.Interpolation)
    collocation, *_ = toppra_solve(path, FINE_STEPS, DiscretizationType.Collocation)
    return {
        "name": request.param, "reference": reference, "path": path, "move_time": move_time, "feasible": feasible,
        "toppra_interpolation": interpolation, "toppra_collocation": collocation,
    }


def test_toppra_brackets_the_optimum_tightly(case):
    # the two schemes on the fine grid: collocation below, interpolation above, within 0.02 %
    lo, hi = case["toppra_collocation"], case["toppra_interpolation"]
    assert lo <= hi * (1.0 + 1e-9)
    assert hi - lo <= 2e-4 * hi, (case["name"], lo, hi)


def test_governor_bound_agrees_with_toppra(case):
    g = governor(case["reference"])
    bound = g.time_optimal_time(case["move_time"])
    # the whole path's bound is the move's plus the dwell (at rest, s' = 1 all the way)
    assert g.time_optimal_duration - DWELL == pytest.approx(bound, rel=1e-9)
    reference_time = case["toppra_interpolation"]
    assert abs(bound - reference_time) <= 0.01 * reference_time, (case["name"], bound, reference_time)
    assert bound >= case["toppra_collocation"] * (1.0 - 1e-6), (case["name"], bound, case["toppra_collocation"])


def test_governor_bound_converges_to_toppra_on_a_finer_grid(case):
    bound = governor(case["reference"], grid_step=1e-4).time_optimal_time(case["move_time"])
    reference_time = case["toppra_interpolation"]
    assert abs(bound - reference_time) <= 1e-3 * reference_time, (case["name"], bound, reference_time)
    assert bound >= case["toppra_collocation"] * (1.0 - 1e-6), (case["name"], bound, case["toppra_collocation"])


def test_both_exceed_the_move_time_exactly_when_the_move_is_infeasible(case):
    bound = governor(case["reference"]).time_optimal_time(case["move_time"])
    move_time = case["move_time"]
    if case["feasible"]:
        assert bound == pytest.approx(move_time, rel=1e-9)
        assert case["toppra_interpolation"] == pytest.approx(move_time, rel=1e-6)
    else:
        # at 8 N m these moves need at least 10 % more time than programmed
        assert bound > 1.1 * move_time
        assert case["toppra_interpolation"] > 1.1 * move_time
        assert case["toppra_collocation"] > 1.1 * move_time


def test_toppra_profile_keeps_the_limit(case):
    # toppra's duration is one a motion achieves: its profile, played at constant s'' between
    # the grid points, stays within the limit (to the interpolation scheme's O(ds)) and ends
    # at the move's end
    instance = toppra_instance(case["path"], 1000, DiscretizationType.Interpolation)
    trajectory = instance.compute_trajectory(1.0, 1.0)
    assert trajectory is not None
    t = np.linspace(0.0, trajectory.duration, 2001)
    X, Xd, Xdd = trajectory(t), trajectory(t, 1), trajectory(t, 2)
    tau = np.array([inverse_dynamics(*state) for state in zip(X, Xd, Xdd)])
    assert np.abs(tau).max() <= LIMIT * (1.0 + 1e-3)
    np.testing.assert_allclose(X[-1], case["path"](case["move_time"]), atol=1e-12)


def test_same_grid_same_controllable_sets_as_toppra(case):
    # on the governor's grid (1 ms) with its scheme and no s'' bound, toppra's controllable
    # sets (capped at s' = 1) are the governor's braking curve to rounding
    g = governor(case["reference"], max_path_acceleration=math.inf)
    steps = round(case["move_time"] / 1e-3)
    duration, grid, _, K = toppra_solve(case["path"], steps, DiscretizationType.Interpolation)
    curve = np.array([g.max_path_speed(s) for s in grid])
    np.testing.assert_allclose(curve, np.sqrt(np.minimum(K[:, 1], 1.0)), rtol=0.0, atol=1e-9)
    # and so are the durations: both forward passes keep the limit at both ends of a step
    bound = g.time_optimal_time(case["move_time"])
    assert bound == pytest.approx(duration, rel=1e-6), (case["name"], bound, duration)


def test_governor_forward_pass_replicated_on_toppra_sets(case):
    # the governor's greedy pass (cpp/src/time_scaling.cpp, forward_times) replayed on toppra's
    # controllable sets and collocation coefficients a, b, c of the same grid: from s' = 1, the
    # largest s'' within the limit at the grid point and at the next one (reached with
    # s'^2 = x + 2 delta s''), s'^2 there clipped to its set; the governor's bound to rounding
    g = governor(case["reference"])
    steps = round(case["move_time"] / 1e-3)
    _, grid, _, K = toppra_solve(case["path"], steps, DiscretizationType.Interpolation)
    torque = toppra.constraint.JointTorqueConstraint(inverse_dynamics, np.tile([-LIMIT, LIMIT], (4, 1)), np.zeros(4))
    a, b, c, *_ = torque.compute_constraint_params(case["path"], grid)
    cap = np.minimum(K[:, 1], 1.0)
    delta = np.diff(grid)
    x, duration = 1.0, 0.0
    for i in range(steps):
        rest = b[i] * x + c[i]
        moving = np.abs(a[i]) >= 1e-12
        u_max = np.min(np.maximum((-LIMIT - rest[moving]) / a[i][moving], (LIMIT - rest[moving]) / a[i][moving]), initial=np.inf)
        a_next = a[i + 1] + 2.0 * delta[i] * b[i + 1]
        rest_next = b[i + 1] * x + c[i + 1]
        ahead = np.abs(a_next) >= 1e-12
        u_max = min(u_max, np.min(np.maximum((-LIMIT - rest_next[ahead]) / a_next[ahead], (LIMIT - rest_next[ahead]) / a_next[ahead]),
                                  initial=np.inf))  # fmt: skip
        x_next = min(max(x + 2.0 * delta[i] * u_max, 0.0), cap[i + 1])
        duration += 2.0 * delta[i] / (math.sqrt(x) + math.sqrt(x_next))
        x = x_next
    assert duration == pytest.approx(g.time_optimal_time(case["move_time"]), rel=1e-9)
