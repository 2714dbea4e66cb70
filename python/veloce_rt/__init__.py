"""veloce-rt: real-time fast NMPC for the 4-DOF VELOCE parallel robot.

The C++ core (model, plant simulator, controllers) lives in the extension
``veloce_rt._core``; this package re-exports it. Arrays are numpy float64 in SI units:
pose ``X = (x, y, z, alpha)`` [m, m, m, rad], joint angles ``q`` [rad], torques [N m].
Bad arguments raise ``ValueError`` naming the argument.
"""

# The settings structs nested in the controllers' settings, 1:1 with C++ (docs/architecture.md).
from ._core import (
    PD,
    ClassicalNmpc,
    ClassicalNmpcSettings,
    Controller,
    ControllerStatus,
    ExFastNmpcPd,
    ExFastSettings,
    FastGradientSettings,
    ForwardKinematicsInfo,
    ForwardKinematicsSettings,
    JointDynamics,
    ModelConstants,
    ModelStatus,
    NloptNmpcSettings,
    NloptParameterizedNmpc,
    NloptSettings,
    NmpcCostSettings,
    ObserverSettings,
    ParameterizationSettings,
    PDFeedforward,
    PdFeedforwardSettings,
    PdSettings,
    Plant,
    PlantOptions,
    Reference,
    SampledTrajectory,
    SimResult,
    TimeScaling,
    TimeScalingSettings,
    TimeScalingStatus,
    TorqueSequenceSettings,
    Trajectory,
    Veloce,
    VeloceParams,
    __version__,
    compare_solvers,
    contour_scenario,
    loop_state_timing,
    nlopt_algorithms,
    paper_scenario,
    paper_scenario_waypoints,
    peak_acceleration_g,
    pick_and_place,
    simulate,
)

__all__ = [
    "ClassicalNmpc",
    "ClassicalNmpcSettings",
    "NloptNmpcSettings",
    "NloptParameterizedNmpc",
    "NloptSettings",
    "compare_solvers",
    "loop_state_timing",
    "nlopt_algorithms",
    "Controller",
    "ControllerStatus",
    "ExFastNmpcPd",
    "ExFastSettings",
    "PD",
    "PdSettings",
    "PDFeedforward",
    "PdFeedforwardSettings",
    "SampledTrajectory",
    "contour_scenario",
    "peak_acceleration_g",
    "pick_and_place",
    "Reference",
    "SimResult",
    "TimeScaling",
    "TimeScalingSettings",
    "TimeScalingStatus",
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
    "tune",
    "FastGradientSettings",
    "NmpcCostSettings",
    "ObserverSettings",
    "ParameterizationSettings",
    "TorqueSequenceSettings",
]

# The C++ names of the settings structs whose Python class has another name (both kept).
from ._core import ExFastNmpcPdSettings, NloptParameterizedNmpcSettings, Params  # noqa: E402

__all__ += ["ExFastNmpcPdSettings", "NloptParameterizedNmpcSettings", "Params"]

# The tuning protocol of the fair evaluation (veloce_rt.tuning; docs/experiments.md). Imported
# after the extension: tuning's settings specs use the classes above.
from .tuning import tune  # noqa: E402
