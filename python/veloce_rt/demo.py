"""A short tour of the model and the plant: ``veloce-rt demo`` (``veloce_rt.cli``).

Prints the model at home (pose, joint angles, inverse Jacobian J_m, gravity torque, joint
mass matrix), then runs the default plant (encoders, velocity by difference, friction) from
rest at the scenario's W3 under a gravity-compensating torque computed from the *measured*
joints, printing a few lines of its state.
"""

from __future__ import annotations

import sys
from typing import TextIO

import numpy as np

from ._core import Plant, Veloce, __version__


def _fmt(a: np.ndarray) -> str:
    return np.array2string(np.asarray(a), precision=5, suppress_small=True, max_line_width=100)


def print_model_at_home(model: Veloce, out: TextIO) -> None:
    """The model's kinematics and statics at the home pose q = 0."""
    X = model.home_pose()
    print(f"veloce-rt {__version__}: the VELOCE model at home", file=out)
    print(f"  pose X (x, y, z [m], alpha [rad]): {_fmt(X)}", file=out)
    print(f"  joint angles q [rad]:              {_fmt(model.inverse_kinematics(X))}", file=out)
    print("  inverse Jacobian J_m (qd = J_m Xd):", file=out)
    for row in model.jacobian(X):
        print(f"    {_fmt(row)}", file=out)
    print(f"  gravity torque G(q) [N m]:         {_fmt(model.joint_gravity(X))}", file=out)
    print("  joint mass matrix M(q) [kg m^2]:", file=out)
    for row in model.joint_mass_matrix(X):
        print(f"    {_fmt(row)}", file=out)
    print(f"  potential energy [J]:              {model.potential_energy(X):.6f}", file=out)


#: Where the plant run starts: the scenario's W3 (100, 100, -575 mm, 30 deg), off every symmetry.
START_POSE = np.array([0.1, 0.1, -0.575, np.radians(30.0)])


def simulate_holding_gravity(duration: float, print_every: float, out: TextIO) -> Plant:
    """The default plant at rest at START_POSE, each period commanded the gravity torque G of
    the pose that forward kinematics finds from the encoder readings (no other feedback):
    encoder quantization makes that torque slightly wrong, friction resists the drift."""
    plant = Plant()
    model = plant.model
    X0 = START_POSE
    plant.reset(X0)
    steps = int(round(duration / plant.period))
    every = max(1, int(round(print_every / plant.period)))
    X_est = X0
    print(
        f"\nplant: default options, at rest at X = {_fmt(X0)}, {steps} periods of "
        f"{plant.period * 1e3:g} ms\nunder the gravity torque of the measured joints",
        file=out,
    )
    print("   t [ms]   drift x, y, z [um]       alpha [udeg]   |qd| meas [rad/s]   tau [N m]", file=out)
    for k in range(steps + 1):
        X_est = model.forward_kinematics(plant.q, X_est)
        tau = model.joint_gravity(X_est)
        if k % every == 0 or k == steps:
            drift = (plant.X - X0) * np.array([1e6, 1e6, 1e6, np.degrees(1.0) * 1e6])
            print(
                f"  {plant.time * 1e3:7.2f}   {drift[0]:7.3f} {drift[1]:7.3f} {drift[2]:7.3f}   {drift[3]:12.3f}"
                f"   {np.linalg.norm(plant.qd):12.4f}        {_fmt(tau)}",
                file=out,
            )
        if k < steps:
            plant.step(tau)
    return plant


def run(duration: float = 0.1, print_every: float = 0.02, out: TextIO | None = None) -> int:
    """The whole demo; returns a process exit code."""
    out = sys.stdout if out is None else out
    model = Veloce()
    print_model_at_home(model, out)
    simulate_holding_gravity(duration, print_every, out)
    return 0
