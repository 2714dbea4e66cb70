"""Shared fixtures of the Python tests, which mirror the C++ GoogleTest suite.

veloce_rt is imported unconditionally: if the extension is missing or broken, every test
fails at collection instead of being skipped.

Random samples come from the test workspace of the issue (|x|, |y| <= 0.15 m,
z in [-0.72, -0.52] m, |alpha| <= 45 deg). A test that takes a ``pose`` (or ``state``,
a (pose, velocity) pair) argument is parametrized over ``--samples`` of them (default 25,
more on demand: ``pytest --samples 1000``), seeded by ``--seed`` (default 0) and the
test's name, so that every run sees the same samples unless asked otherwise.

Hypothesis runs under one of two profiles, chosen by HYPOTHESIS_PROFILE: "ci" (the default)
is derandomized, so a commit draws the same examples on every machine and a failure
reproduces; "nightly" draws 50 times as many, afresh each run, for a longer search on a
developer's machine. The Hypothesis release itself is pinned (scripts/constraints.txt): a new
release may validate strategies more strictly (6.177 refuses a float64 value drawn into a
float32 array that the cast would change).
"""

from __future__ import annotations

import os
import zlib

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

import veloce_rt  # noqa: F401  (a failing import must fail the run, never skip it)

settings.register_profile(
    "ci", max_examples=40, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile("nightly", max_examples=2000, deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


def pytest_addoption(parser):
    parser.addoption("--samples", type=int, default=25, help="random workspace samples per test (default 25)")
    parser.addoption("--seed", type=int, default=0, help="seed of the random workspace samples (default 0)")


def random_pose(rng: np.random.Generator) -> np.ndarray:
    return np.array(
        [
            rng.uniform(-0.15, 0.15),
            rng.uniform(-0.15, 0.15),
            rng.uniform(-0.72, -0.52),
            rng.uniform(-np.pi / 4, np.pi / 4),
        ]
    )


def random_velocity(rng: np.random.Generator, scale: float = 1.0) -> np.ndarray:
    return rng.uniform(-scale, scale, 4) * np.array([1.0, 1.0, 1.0, 5.0])


def pytest_generate_tests(metafunc):
    count = metafunc.config.getoption("samples")
    seed = metafunc.config.getoption("seed")
    rng = np.random.default_rng([seed, zlib.crc32(metafunc.function.__name__.encode())])
    if "pose" in metafunc.fixturenames:
        metafunc.parametrize("pose", [random_pose(rng) for _ in range(count)], ids=[f"pose{i}" for i in range(count)])
    elif "state" in metafunc.fixturenames:
        states = [(random_pose(rng), random_velocity(rng)) for _ in range(count)]
        metafunc.parametrize("state", states, ids=[f"state{i}" for i in range(count)])


@pytest.fixture
def model() -> veloce_rt.Veloce:
    return veloce_rt.Veloce()


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)
