"""veloce-rt: real-time fast NMPC for the 4-DOF VELOCE parallel robot.

The C++ core (model, plant simulator, controllers) lives in the extension
``veloce_rt._core``; this package re-exports it. Arrays are numpy float64 in SI units:
pose ``X = (x, y, z, alpha)`` [m, m, m, rad], joint angles ``q`` [rad], torques [N m].
Bad arguments raise ``ValueError`` naming the argument.
"""

from ._core import (
    Controller,
    ControllerStatus,
    ExFastNmpcPd,
    ExFastSettings,
    PD,
    PdSettings,
    Reference,
    SimResult,
    Trajectory,
    paper_scenario,
    paper_scenario_waypoints,
    simulate,
    ForwardKinematicsInfo,
    ForwardKinematicsSettings,
    JointDynamics,
    ModelConstants,
    ModelStatus,
    Plant,
    PlantOptions,
    Veloce,
    VeloceParams,
    __version__,
)

__all__ = [
    "Controller",
    "ControllerStatus",
    "ExFastNmpcPd",
    "ExFastSettings",
    "PD",
    "PdSettings",
    "Reference",
    "SimResult",
    "Trajectory",
    "paper_scenario",
    "paper_scenario_waypoints",
    "simulate",
    "ForwardKinematicsInfo",
    "ForwardKinematicsSettings",
    "JointDynamics",
    "ModelConstants",
    "ModelStatus",
    "Plant",
    "PlantOptions",
    "Veloce",
    "VeloceParams",
    "__version__",
]
