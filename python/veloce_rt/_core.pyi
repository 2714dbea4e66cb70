"""
    veloce_rt._core: C++ model, plant and controllers of the VELOCE parallel robot.

    Import from veloce_rt, which re-exports everything here. Arrays are numpy float64 in
    SI units: pose X = (x, y, z, alpha) [m, m, m, rad], joints q [rad], torques [N m].
    Every bad argument raises ValueError whose message names the argument.
  
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str] = ['ClassicalNmpc', 'ClassicalNmpcSettings', 'Controller', 'ControllerStatus', 'ExFastNmpcPd', 'ExFastNmpcPdSettings', 'ExFastSettings', 'FastGradientSettings', 'ForwardKinematicsInfo', 'ForwardKinematicsSettings', 'JointDynamics', 'ModelConstants', 'ModelStatus', 'NloptNmpcSettings', 'NloptParameterizedNmpc', 'NloptParameterizedNmpcSettings', 'NloptSettings', 'NmpcCostSettings', 'ObserverSettings', 'PD', 'PDFeedforward', 'ParameterizationSettings', 'Params', 'PdFeedforwardSettings', 'PdSettings', 'Plant', 'PlantOptions', 'Reference', 'SampledTrajectory', 'SimResult', 'TimeScaling', 'TimeScalingSettings', 'TimeScalingStatus', 'TorqueSequenceSettings', 'Trajectory', 'Veloce', 'VeloceParams', 'canonical_kind', 'compare_solvers', 'contour_scenario', 'controller_kind_aliases', 'controller_kinds', 'loop_state_timing', 'nlopt_algorithms', 'paper_scenario', 'paper_scenario_waypoints', 'parse_assignments', 'parse_value', 'peak_acceleration_g', 'pick_and_place', 'read_plant', 'simulate', 'split_assignments']
class ModelStatus:
    """
    Outcome of a kinematic or dynamic evaluation of the model.
    
    Members:
    
      ok : evaluation succeeded, every output is finite
    
      not_finite : an input contained NaN or infinity
    
      out_of_reach : a kinematic chain cannot close
    
      serial_singularity : an arm is aligned with its forearm
    
      parallel_singularity : the forearms lose rank
    
      not_converged : forward kinematics did not converge
    """
    __members__: typing.ClassVar[dict[str, ModelStatus]]
    not_converged: typing.ClassVar[ModelStatus]
    not_finite: typing.ClassVar[ModelStatus]
    ok: typing.ClassVar[ModelStatus]
    out_of_reach: typing.ClassVar[ModelStatus]
    parallel_singularity: typing.ClassVar[ModelStatus]
    serial_singularity: typing.ClassVar[ModelStatus]
    @typing.overload
    def __eq__(self, other: ModelStatus) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: ModelStatus) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def message(self) -> str:
        """
        Human readable description.
        """
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class VeloceParams:
    """
        Physical parameters of the VELOCE robot (docs/model.md sections 1 and 3).
    
        VeloceParams(**fields) starts from the defaults (Table I of the seed for masses and
        inertias, docs/model.md section 1 for the geometry), sets the given fields and validates: a bad value
        raises ValueError naming the field, an unknown field raises TypeError. Assigning an
        attribute later checks its type only; validate() (and Veloce/Plant) check the whole.
      
    """
    __hash__: typing.ClassVar[None] = None
    field_names: typing.ClassVar[tuple] = ('base_radius', 'arm_length', 'forearm_length', 'plate_radius', 'screw_lead', 'upper_offset', 'actuator_azimuths', 'drives_upper', 'plate_mass', 'forearm_mass', 'actuator_inertia', 'arm_inertia', 'tool_inertia', 'upper_mass_share', 'payload_mass', 'gravity')
    @staticmethod
    def read(table: typing.Any, where: str = '') -> dict:
        """
        The settings a table (flat keywords, dotted C++ paths, sub-tables of the nested structs) sets, by flat keyword; ValueError naming the key.
        """
    @staticmethod
    def schema() -> list:
        """
        Every field: keyword, path, name, type, doc, allow_inf, default.
        """
    def __copy__(self) -> VeloceParams:
        ...
    def __deepcopy__(self, memo: typing.Any) -> VeloceParams:
        ...
    def __eq__(self, arg0: typing.Any) -> typing.Any:
        ...
    def __getstate__(self) -> dict:
        ...
    def __init__(self, **kwargs) -> None:
        """
        VeloceParams(**fields): the defaults with the given fields replaced, validated.
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: dict) -> None:
        ...
    def to_dict(self) -> dict:
        """
        The fields as a dict (arrays as numpy arrays); Type(**d) rebuilds the object.
        """
    def validate(self) -> None:
        """
        Raises ValueError naming the first offending field when the robot cannot be built.
        """
    def validation_error(self) -> str:
        """
        An empty string when valid, else the message validate() would raise.
        """
    @property
    def actuator_azimuths(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        theta_i: azimuth of each actuator, shape (4,) [rad]
        """
    @actuator_azimuths.setter
    def actuator_azimuths(self, arg1: collections.abc.Iterable[float]) -> None:
        ...
    @property
    def actuator_inertia(self) -> float:
        """
        I_act: one motor rotor [kg m^2]
        """
    @actuator_inertia.setter
    def actuator_inertia(self, arg1: float | int) -> None:
        ...
    @property
    def arm_inertia(self) -> float:
        """
        I_arm: one arm about the motor axis [kg m^2]
        """
    @arm_inertia.setter
    def arm_inertia(self, arg1: float | int) -> None:
        ...
    @property
    def arm_length(self) -> float:
        """
        L_a: motor axis to elbow [m]
        """
    @arm_length.setter
    def arm_length(self, arg1: float | int) -> None:
        ...
    @property
    def base_radius(self) -> float:
        """
        R: distance of each motor axis from the centre [m]
        """
    @base_radius.setter
    def base_radius(self, arg1: float | int) -> None:
        ...
    @property
    def drives_upper(self) -> tuple[bool, bool, bool, bool]:
        """
        delta_i: whether chain i drives the upper plate part, 4 bools
        """
    @drives_upper.setter
    def drives_upper(self, arg1: collections.abc.Iterable[bool]) -> None:
        ...
    @property
    def forearm_length(self) -> float:
        """
        L_f: elbow to plate joint [m]
        """
    @forearm_length.setter
    def forearm_length(self, arg1: float | int) -> None:
        ...
    @property
    def forearm_mass(self) -> float:
        """
        M_forearm: one forearm [kg]
        """
    @forearm_mass.setter
    def forearm_mass(self, arg1: float | int) -> None:
        ...
    @property
    def gravity(self) -> float:
        """
        g, acting along -z [m/s^2]
        """
    @gravity.setter
    def gravity(self, arg1: float | int) -> None:
        ...
    @property
    def payload_mass(self) -> float:
        """
        extra mass carried by the lower plate part [kg]
        """
    @payload_mass.setter
    def payload_mass(self, arg1: float | int) -> None:
        ...
    @property
    def plate_mass(self) -> float:
        """
        M_tp: travelling plate, both parts [kg]
        """
    @plate_mass.setter
    def plate_mass(self, arg1: float | int) -> None:
        ...
    @property
    def plate_radius(self) -> float:
        """
        r: plate joint distance from the plate centre [m]
        """
    @plate_radius.setter
    def plate_radius(self, arg1: float | int) -> None:
        ...
    @property
    def screw_lead(self) -> float:
        """
        lead of the screw between the plate parts [m/rev]
        """
    @screw_lead.setter
    def screw_lead(self, arg1: float | int) -> None:
        ...
    @property
    def tool_inertia(self) -> float:
        """
        I_tool: rotating tool about z [kg m^2]
        """
    @tool_inertia.setter
    def tool_inertia(self, arg1: float | int) -> None:
        ...
    @property
    def upper_mass_share(self) -> float:
        """
        share of the plate mass M carried by the upper part, in (0, 1) [-]
        """
    @upper_mass_share.setter
    def upper_mass_share(self, arg1: float | int) -> None:
        ...
    @property
    def upper_offset(self) -> float:
        """
        h_0: height of the upper plate part over the lower one at alpha = 0 [m]
        """
    @upper_offset.setter
    def upper_offset(self, arg1: float | int) -> None:
        ...
class ForwardKinematicsSettings:
    """
    Settings of the forward kinematics Newton iteration.
    """
    __hash__: typing.ClassVar[None] = None
    field_names: typing.ClassVar[tuple] = ('max_iterations', 'tolerance')
    @staticmethod
    def read(table: typing.Any, where: str = '') -> dict:
        """
        The settings a table (flat keywords, dotted C++ paths, sub-tables of the nested structs) sets, by flat keyword; ValueError naming the key.
        """
    @staticmethod
    def schema() -> list:
        """
        Every leaf setting: keyword (flat), path (C++), name, type, doc, allow_inf, default, choices.
        """
    def __copy__(self) -> ForwardKinematicsSettings:
        ...
    def __deepcopy__(self, memo: typing.Any) -> ForwardKinematicsSettings:
        ...
    def __eq__(self, arg0: typing.Any) -> typing.Any:
        ...
    def __getstate__(self) -> dict:
        ...
    def __init__(self, **kwargs) -> None:
        """
        Defaults with the given settings replaced, validated (ValueError naming the setting).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: dict) -> None:
        ...
    def to_dict(self) -> dict:
        """
        The fields as a dict (arrays as numpy arrays); Type(**d) rebuilds the object.
        """
    def validation_error(self) -> str:
        """
        An empty string when valid, else why not.
        """
    @property
    def max_iterations(self) -> int:
        """
        Newton cap of the forward kinematics
        """
    @max_iterations.setter
    def max_iterations(self, arg1: int) -> None:
        ...
    @property
    def tolerance(self) -> float:
        """
        forward kinematics tolerance [rad]
        """
    @tolerance.setter
    def tolerance(self, arg1: float | int) -> None:
        ...
class ForwardKinematicsInfo:
    """
    Outcome of forward kinematics by Newton's method.
    """
    def __repr__(self) -> str:
        ...
    @property
    def converged(self) -> bool:
        """
        status == ModelStatus.ok
        """
    @property
    def iterations(self) -> int:
        """
        Newton steps taken
        """
    @property
    def residual(self) -> float:
        """
        max |IK(X) - q| at the returned X [rad]
        """
    @property
    def status(self) -> ModelStatus:
        """
        ModelStatus.ok when converged
        """
class JointDynamics:
    """
    Joint-space dynamics M(q) qdd + N(q, qd) qd + G(q) = tau at one state.
    """
    @property
    def G(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        gravity torque G(q), shape (4,) [N m]
        """
    @property
    def M(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        joint mass matrix (4, 4) [kg m^2]
        """
    @property
    def Nqd(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        N(q, qd) qd, shape (4,) [N m]
        """
class ModelConstants:
    """
    Numbers the model derives once from its parameters (read only).
    """
    @property
    def G_X(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        gravity force on the plate (4,)
        """
    @property
    def I_tool(self) -> float:
        """
        tool inertia about z [kg m^2]
        """
    @property
    def I_tot(self) -> float:
        """
        per-actuator inertia I_act + I_arm + La^2 Mf/2 [kg m^2]
        """
    @property
    def La(self) -> float:
        """
        arm length [m]
        """
    @property
    def Lf(self) -> float:
        """
        forearm length [m]
        """
    @property
    def M_tot(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        plate mass matrix (4, 4)
        """
    @property
    def R(self) -> float:
        """
        base radius [m]
        """
    @property
    def delta(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        delta_i as 0.0/1.0 (4,)
        """
    @property
    def g(self) -> float:
        """
        gravity [m/s^2]
        """
    @property
    def gq(self) -> float:
        """
        (La Mf/2 + m_arm r_G) g, so G_q,i = -gq cos q_i [N m]
        """
    @property
    def h0(self) -> float:
        """
        upper part offset [m]
        """
    @property
    def k(self) -> float:
        """
        screw lead / 2 pi [m/rad]
        """
    @property
    def m_sum(self) -> float:
        """
        plate mass incl. forearm halves and payload [kg]
        """
    @property
    def m_up(self) -> float:
        """
        mass riding the screw (upper part) [kg]
        """
    @property
    def r(self) -> float:
        """
        plate radius [m]
        """
class Veloce:
    """
        The VELOCE robot model: kinematics and simplified dynamics (docs/model.md).
    
        Veloce(params=None) builds the model of VeloceParams (the defaults when None).
        Pose X = (x, y, z, alpha) [m, m, m, rad] is the lower plate part and the tool angle;
        q are the arm angles [rad] (0 horizontal, positive down); torques in N m. Arguments
        are anything numpy reads as float64 of shape (4,); results are new numpy arrays.
        A pose the model rejects (out of reach, singular) raises ValueError naming it.
      
    """
    def __getstate__(self) -> tuple[VeloceParams]:
        ...
    def __init__(self, params: typing.Any = None) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def cartesian_velocity(self, X: typing.Any, qd: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        Xd = J_m^-1 qd at pose X.
        """
    def energy(self, X: typing.Any, Xd: typing.Any) -> float:
        """
        Total mechanical energy, kinetic + potential [J].
        """
    def forward_dynamics(self, X: typing.Any, Xd: typing.Any, tau: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        Xdd from (M_tot + J_m^T I_tot J_m) Xdd = J_m^T (tau - I_tot J_m_dot Xd - G_q) - G_X.
        """
    def forward_kinematics(self, q: typing.Any, guess: typing.Any = None, *, settings: typing.Any = None) -> typing.Any:
        """
                X with IK(X) = q by Newton's method with backtracking, warm-started from guess
                (the home pose when None). Raises ValueError when it does not converge.
        """
    def forward_kinematics_info(self, q: typing.Any, guess: typing.Any = None, *, settings: typing.Any = None) -> tuple[typing.Any, ForwardKinematicsInfo]:
        """
        (X, ForwardKinematicsInfo): like forward_kinematics, but X is None instead of an error.
        """
    def home_pose(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The pose at q = 0: (0, 0, -sqrt(L_f^2 - (R + L_a - r)^2), 0) [m, rad].
        """
    def inverse_dynamics(self, X: typing.Any, Xd: typing.Any, Xdd: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        The torque tau that produces Xdd at (X, Xd) [N m].
        """
    def inverse_kinematics(self, X: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        q = IK(X), elbow-out branch [rad]. ValueError when X is out of reach.
        """
    def jacobian(self, X: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        Inverse Jacobian J_m (4, 4) with qd = J_m Xd.
        """
    def jdot_xdot(self, X: typing.Any, Xd: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        J_m_dot Xd, the velocity product of qdd = J_m Xdd + J_m_dot Xd.
        """
    def joint_coriolis(self, X: typing.Any, Xd: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        N(q, qd) qd = -J_m^-T M_tot J_m^-1 J_m_dot Xd [N m].
        """
    def joint_dynamics(self, X: typing.Any, Xd: typing.Any = None) -> JointDynamics:
        """
        JointDynamics (M, Nqd, G) at (X, Xd); Xd = 0 when None.
        """
    def joint_gravity(self, X: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        G(q) = G_q + J_m^-T G_X [N m]: the torque that holds the robot still at X.
        """
    def joint_mass_matrix(self, X: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        M(q) = I_tot + J_m^-T M_tot J_m^-1 (4, 4) [kg m^2].
        """
    def joint_velocity(self, X: typing.Any, Xd: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        qd = J_m Xd at pose X.
        """
    def potential_energy(self, X: typing.Any) -> float:
        """
        Potential energy of gravity at X, energy(X, 0) [J].
        """
    @property
    def constants(self) -> ModelConstants:
        """
        Derived constants (ModelConstants).
        """
    @property
    def params(self) -> VeloceParams:
        """
        A copy of the VeloceParams of this model.
        """
class PlantOptions:
    """
        Options of the plant simulator; the defaults are the project's reference robot
        (encoders, velocity by backward difference with a low pass, friction, 127 N m limit).
    
        PlantOptions(**options) replaces the given options and validates (ValueError naming
        the option); PlantOptions.ideal(**options) starts from every effect off;
        PlantOptions.realistic(seed=0, **options) from every effect of a real robot on
        (model error, current loop, cogging and ripple, Stribeck friction, the structural
        mode, the delay and the following-error trip: docs/model.md section 6).
      
    """
    __hash__: typing.ClassVar[None] = None
    field_names: typing.ClassVar[tuple] = ('period', 'substeps', 'torque_limit', 'encoder_counts_per_rev', 'velocity', 'velocity_filter_hz', 'coulomb_friction', 'viscous_friction', 'friction_smoothing', 'payload_mass', 'one_period_delay', 'seed', 'mass_tolerance', 'inertia_tolerance', 'length_tolerance', 'torque_bandwidth_hz', 'cogging_torque', 'cogging_periods_per_rev', 'torque_ripple', 'torque_ripple_periods_per_rev', 'stribeck_friction', 'stribeck_velocity', 'structural_mode_hz', 'structural_damping', 'following_error_limit')
    @staticmethod
    def ideal(**kwargs) -> PlantOptions:
        """
        Every effect off (exact sensors, no friction, no limit, no delay, no payload), then the given options.
        """
    @staticmethod
    def read(table: typing.Any, where: str = '') -> dict:
        """
        The settings a table (flat keywords, dotted C++ paths, sub-tables of the nested structs) sets, by flat keyword; ValueError naming the key.
        """
    @staticmethod
    def realistic(seed: typing.Any = 0, **kwargs) -> PlantOptions:
        """
        The default robot with every effect of a real one on (docs/model.md section 6): the true robot drawn from seed, current-loop lag, cogging and ripple, Stribeck friction, the structural mode, the one-period delay and the following-error trip; then the given options.
        """
    @staticmethod
    def schema() -> list:
        """
        Every option: keyword, path, name, type, doc, allow_inf, default.
        """
    def __copy__(self) -> PlantOptions:
        ...
    def __deepcopy__(self, memo: typing.Any) -> PlantOptions:
        ...
    def __eq__(self, arg0: typing.Any) -> typing.Any:
        ...
    def __getstate__(self) -> dict:
        ...
    def __init__(self, **kwargs) -> None:
        """
        PlantOptions(**options): the defaults with the given options replaced, validated.
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: dict) -> None:
        ...
    def to_dict(self) -> dict:
        """
        The fields as a dict (arrays as numpy arrays); Type(**d) rebuilds the object.
        """
    def validate(self) -> None:
        """
        Raises ValueError naming the first invalid option.
        """
    def validation_error(self) -> str:
        """
        An empty string when valid, else why not.
        """
    @property
    def cogging_periods_per_rev(self) -> int:
        """
        cogging periods per motor revolution [-]
        """
    @cogging_periods_per_rev.setter
    def cogging_periods_per_rev(self, arg1: int) -> None:
        ...
    @property
    def cogging_torque(self) -> float:
        """
        amplitude of the current-independent cogging torque [N m]
        """
    @cogging_torque.setter
    def cogging_torque(self, arg1: float | int) -> None:
        ...
    @property
    def coulomb_friction(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Coulomb friction per joint, scalar or (4,) [N m]
        """
    @coulomb_friction.setter
    def coulomb_friction(self, arg1: float | int | collections.abc.Iterable[float]) -> None:
        ...
    @property
    def encoder_counts_per_rev(self) -> int:
        """
        encoder counts per revolution (5000 pulses x4 quadrature); 0: exact position
        """
    @encoder_counts_per_rev.setter
    def encoder_counts_per_rev(self, arg1: int) -> None:
        ...
    @property
    def following_error_limit(self) -> float:
        """
        following-error trip of simulate(): |q_d - q| per joint [rad]; inf, None or 0: off
        """
    @following_error_limit.setter
    def following_error_limit(self, arg1: float | int | None) -> None:
        ...
    @property
    def friction_smoothing(self) -> float:
        """
        qd scale of the tanh Coulomb model [rad/s]
        """
    @friction_smoothing.setter
    def friction_smoothing(self, arg1: float | int) -> None:
        ...
    @property
    def inertia_tolerance(self) -> float:
        """
        true inertias drawn uniformly in nominal * (1 +- tol) [-]
        """
    @inertia_tolerance.setter
    def inertia_tolerance(self, arg1: float | int) -> None:
        ...
    @property
    def length_tolerance(self) -> float:
        """
        true lengths drawn uniformly in nominal +- tol [m]
        """
    @length_tolerance.setter
    def length_tolerance(self, arg1: float | int) -> None:
        ...
    @property
    def mass_tolerance(self) -> float:
        """
        true masses drawn uniformly in nominal * (1 +- tol) [-]
        """
    @mass_tolerance.setter
    def mass_tolerance(self, arg1: float | int) -> None:
        ...
    @property
    def one_period_delay(self) -> bool:
        """
        apply each torque one period late
        """
    @one_period_delay.setter
    def one_period_delay(self, arg1: bool) -> None:
        ...
    @property
    def payload_mass(self) -> float:
        """
        extra mass on the lower plate part that a controller's model may not know [kg]
        """
    @payload_mass.setter
    def payload_mass(self, arg1: float | int) -> None:
        ...
    @property
    def period(self) -> float:
        """
        control period T_e [s]
        """
    @period.setter
    def period(self, arg1: float | int) -> None:
        ...
    @property
    def seed(self) -> int:
        """
        seed of the true robot's draws (model error, ripple phases), in [0, 2**64)
        """
    @seed.setter
    def seed(self, arg1: int) -> None:
        ...
    @property
    def stribeck_friction(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        static minus Coulomb friction F_s - F_c per joint, scalar or (4,) [N m]; 0: none
        """
    @stribeck_friction.setter
    def stribeck_friction(self, arg1: float | int | collections.abc.Iterable[float]) -> None:
        ...
    @property
    def stribeck_velocity(self) -> float:
        """
        qd scale of the Stribeck decay exp(-(qd/v_s)^2) [rad/s]
        """
    @stribeck_velocity.setter
    def stribeck_velocity(self, arg1: float | int) -> None:
        ...
    @property
    def structural_damping(self) -> float:
        """
        damping ratio of that mode [-]
        """
    @structural_damping.setter
    def structural_damping(self, arg1: float | int) -> None:
        ...
    @property
    def structural_mode_hz(self) -> float:
        """
        first structural mode of the nominal robot at home (rotor-arm compliance) [Hz]; 0: rigid
        """
    @structural_mode_hz.setter
    def structural_mode_hz(self, arg1: float | int) -> None:
        ...
    @property
    def substeps(self) -> int:
        """
        RK4 steps per period, in [1, 1000]
        """
    @substeps.setter
    def substeps(self, arg1: int) -> None:
        ...
    @property
    def torque_bandwidth_hz(self) -> float:
        """
        current loop as a first-order lag of this bandwidth [Hz]; 0: off
        """
    @torque_bandwidth_hz.setter
    def torque_bandwidth_hz(self, arg1: float | int) -> None:
        ...
    @property
    def torque_limit(self) -> float:
        """
        motor torque limit, symmetric [N m]; inf or None: none
        """
    @torque_limit.setter
    def torque_limit(self, arg1: float | int | None) -> None:
        ...
    @property
    def torque_ripple(self) -> float:
        """
        relative amplitude of the current-proportional ripple [-]
        """
    @torque_ripple.setter
    def torque_ripple(self, arg1: float | int) -> None:
        ...
    @property
    def torque_ripple_periods_per_rev(self) -> int:
        """
        torque ripple periods per motor revolution [-]
        """
    @torque_ripple_periods_per_rev.setter
    def torque_ripple_periods_per_rev(self, arg1: int) -> None:
        ...
    @property
    def velocity(self) -> str:
        """
        'backward_difference' (from the encoder, as the drive does) or 'exact'
        """
    @velocity.setter
    def velocity(self, arg1: str) -> None:
        ...
    @property
    def velocity_filter_hz(self) -> float:
        """
        cut-off of the first-order low pass on the measured velocity [Hz]; 0: off
        """
    @velocity_filter_hz.setter
    def velocity_filter_hz(self, arg1: float | int) -> None:
        ...
    @property
    def viscous_friction(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        viscous friction per joint, scalar or (4,) [N m s/rad]
        """
    @viscous_friction.setter
    def viscous_friction(self, arg1: float | int | collections.abc.Iterable[float]) -> None:
        ...
class Plant:
    """
        The simulated VELOCE robot: the model integrated by RK4 with the torque held over each
        control period, plus saturation, quantizing encoders, velocity by backward difference
        and a low pass, Coulomb and viscous friction, a payload and an optional one-period
        delay. Deterministic.
    
        Plant(params=None, options=None, **options): params a VeloceParams (defaults when
        None), options a PlantOptions (defaults when None) with the keyword options applied
        on top, e.g. Plant(substeps=8, velocity="exact"). Plant.ideal(...) starts from every
        effect off, Plant.realistic(seed=0, params=None, ...) from the realistic robot, whose
        true parameters (true_params) are drawn from the nominal ones. The plant starts at rest
        at the home pose.
      
    """
    @staticmethod
    def ideal(params: typing.Any = None, **kwargs) -> Plant:
        """
        A plant with every effect off (then the keyword options): the model exactly.
        """
    @staticmethod
    def realistic(seed: typing.Any = 0, params: typing.Any = None, **kwargs) -> Plant:
        """
        A plant of PlantOptions.realistic(seed) (then the keyword options), around the nominal params (defaults when None): the true robot is drawn from them.
        """
    def __init__(self, params: typing.Any = None, options: typing.Any = None, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def friction_torque(self, velocity: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        The actuator friction law at these rotor velocities [N m]: Coulomb, Stribeck, viscous.
        """
    def reset(self, X: typing.Any, Xd: typing.Any = None) -> None:
        """
        Puts the plate at pose X with velocity Xd (at rest when None), time 0. ValueError when X is unreachable or singular.
        """
    def step(self, tau: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        Advances one period under the commanded torque; returns the torque that reached the joints (after delay and saturation). ValueError when the state becomes invalid (it is kept at its last good value).
        """
    def try_step(self, tau: typing.Any) -> tuple[ModelStatus, numpy.typing.NDArray[numpy.float64]]:
        """
        (ModelStatus, applied torque): like step, but reports a failed step instead of raising.
        """
    @property
    def X(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        true pose (x, y, z, alpha) [m, rad]
        """
    @property
    def Xd(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        true pose velocity [m/s, rad/s]
        """
    @property
    def joint_damping(self) -> float:
        """
        damping c of each rotor-arm damper [N m s/rad]; 0 when rigid
        """
    @property
    def joint_stiffness(self) -> float:
        """
        stiffness k of each rotor-arm spring [N m/rad]; 0 when rigid
        """
    @property
    def model(self) -> Veloce:
        """
        A copy of the true robot model (a Veloce; its payload includes the plant's payload_mass).
        """
    @property
    def motor_torque(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        electromagnetic torque at the end of the last period (after the current-loop lag, with ripple) [N m]
        """
    @property
    def nominal_params(self) -> VeloceParams:
        """
        A copy of the nominal VeloceParams the plant was built from (with the payload), before the draw.
        """
    @property
    def options(self) -> PlantOptions:
        """
        A copy of the PlantOptions.
        """
    @property
    def period(self) -> float:
        """
        control period [s]
        """
    @property
    def q(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        measured (encoder) joint angles [rad]
        """
    @property
    def q_motor(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        true rotor angles, which the encoders measure (q_true when the chain is rigid) [rad]
        """
    @property
    def q_true(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        true joint angles [rad]
        """
    @property
    def qd(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        measured joint velocities [rad/s]
        """
    @property
    def qd_motor(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        true rotor velocities [rad/s]
        """
    @property
    def qd_true(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        true joint velocities [rad/s]
        """
    @property
    def time(self) -> float:
        """
        simulated time since the last reset [s]
        """
    @property
    def true_params(self) -> VeloceParams:
        """
        A copy of the true robot's VeloceParams: the nominal ones with the drawn model error and the payload.
        """
class Reference:
    """
    A desired motion a controller tracks; sample(t) at any time.
    """
    def sample(self, t: typing.Any) -> dict:
        """
        Desired X, Xd, Xdd (Cartesian) and q, qd, qdd (joint) at time t [s] as a dict of arrays.
        """
    @property
    def duration(self) -> float:
        """
        [s]
        """
class Trajectory(Reference):
    """
        Straight-line Cartesian point-to-point motions with the quintic rest-to-rest profile,
        each followed by a dwell; joint references from the model's inverse kinematics.
      
    """
    @staticmethod
    def from_samples(t: typing.Any, X: typing.Any, end: str = 'rest', params: typing.Any = None) -> SampledTrajectory:
        """
            A SampledTrajectory through (t[i], X[i]): t of shape (n,) strictly increasing from t[0] >= 0
            [s], X of shape (n, 4) (x, y, z [m], alpha [rad]), n >= 2. A cubic spline per coordinate:
            pose, velocity and acceleration continuous, exact at the samples. end='rest' (default):
            zero velocity at both ends, for a path from rest to rest; end='natural': zero acceleration
            at both ends. Outside [t[0], t[-1]] the end pose is held at rest. ValueError naming t or X
            for bad shapes, NaN, non-monotone times, or a sample or a point of the spline between
            samples that is unreachable or singular.
        """
    @staticmethod
    def point_to_point(waypoints: typing.Any, move_time: typing.Any = 0.5, dwell: typing.Any = 0.5, params: typing.Any = None) -> Trajectory:
        """
        Trajectory through waypoints (shape (n, 4): x, y, z [m], alpha [rad]), starting at rest at waypoints[0]. ValueError when a waypoint or segment is unreachable or singular, or a timing is not positive.
        """
    @property
    def dwell(self) -> float:
        ...
    @property
    def move_time(self) -> float:
        ...
    @property
    def waypoints(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
class SampledTrajectory(Reference):
    """
        A C2-smooth path through sampled poses: a cubic spline per coordinate (x, y, z, alpha)
        that gives pose, velocity and acceleration; joint references from the model. Made by
        Trajectory.from_samples(t, X) (see docs/scenarios.md).
      
    """
    @property
    def X(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        the sampled poses, shape (n, 4)
        """
    @property
    def end(self) -> str:
        ...
    @property
    def t(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        the sample times [s]
        """
class TimeScalingStatus:
    """
    What the time-scaling governor did in a period.
    
    Members:
    
      NOMINAL : s' = 1, s'' = 0: the reference as programmed
    
      SCALED : slowed down or speeding back up, within the margin
    
      SATURATED : following the braking curve needs more than the margin leaves
    
      HOLDING : the path ahead cannot be held at any speed: the reference is held
    """
    HOLDING: typing.ClassVar[TimeScalingStatus]
    NOMINAL: typing.ClassVar[TimeScalingStatus]
    SATURATED: typing.ClassVar[TimeScalingStatus]
    SCALED: typing.ClassVar[TimeScalingStatus]
    __members__: typing.ClassVar[dict[str, TimeScalingStatus]]
    @typing.overload
    def __eq__(self, other: TimeScalingStatus) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: TimeScalingStatus) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class TimeScalingSettings:
    """
        Settings of the time-scaling governor (docs/time_scaling.md): margin (share of the torque
        limit kept for the feedback), torque_limit [N m], grid_step [s], max_path_acceleration [1/s^2],
        max_time_factor.
      
    """
    __hash__: typing.ClassVar[None] = None
    field_names: typing.ClassVar[tuple] = ('margin', 'torque_limit', 'grid_step', 'max_path_acceleration', 'max_time_factor')
    @staticmethod
    def read(table: typing.Any, where: str = '') -> dict:
        """
        The settings a table (flat keywords, dotted C++ paths, sub-tables of the nested structs) sets, by flat keyword; ValueError naming the key.
        """
    @staticmethod
    def schema() -> list:
        """
        Every leaf setting: keyword (flat), path (C++), name, type, doc, allow_inf, default, choices.
        """
    def __copy__(self) -> TimeScalingSettings:
        ...
    def __deepcopy__(self, memo: typing.Any) -> TimeScalingSettings:
        ...
    def __eq__(self, arg0: typing.Any) -> typing.Any:
        ...
    def __getstate__(self) -> dict:
        ...
    def __init__(self, **kwargs) -> None:
        """
        Defaults with the given settings replaced, validated (ValueError naming the setting).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: dict) -> None:
        ...
    def to_dict(self) -> dict:
        """
        The fields as a dict (arrays as numpy arrays); Type(**d) rebuilds the object.
        """
    def validation_error(self) -> str:
        """
        An empty string when valid, else why not.
        """
    @property
    def grid_step(self) -> float:
        """
        path time between the governor's grid points [s]
        """
    @grid_step.setter
    def grid_step(self, arg1: float | int) -> None:
        ...
    @property
    def margin(self) -> float:
        """
        share of the torque limit kept for the feedback, in [0, 1) [-]
        """
    @margin.setter
    def margin(self, arg1: float | int) -> None:
        ...
    @property
    def max_path_acceleration(self) -> float:
        """
        bound on |s''| where the torque does not bound it [1/s^2]; inf: none
        """
    @max_path_acceleration.setter
    def max_path_acceleration(self, arg1: float | int | None) -> None:
        ...
    @property
    def max_time_factor(self) -> float:
        """
        longest governed run, as a multiple of the path's duration [-]
        """
    @max_time_factor.setter
    def max_time_factor(self, arg1: float | int) -> None:
        ...
    @property
    def torque_limit(self) -> float:
        """
        the controllers' output saturation the scaled path respects [N m]
        """
    @torque_limit.setter
    def torque_limit(self, arg1: float | int) -> None:
        ...
class TimeScaling(Reference):
    """
        The time-scaling governor: `reference` at the governed time s(t), slowed down where its nominal
        torque would pass (1 - margin) torque_limit (docs/time_scaling.md).
    
        TimeScaling(reference, settings=None, params=None, period=1e-4, **settings), e.g.
        TimeScaling(vr.pick_and_place(0.15), margin=0.25, torque_limit=8). The reference is kept alive by it.
        simulate(..., time_scaling=...) builds one itself; this class is for planning and inspection:
        time_optimal_duration, planned_duration, max_path_speed(s), nominal_torque(s, s_dot, s_ddot),
        and advance(t) for a loop of one's own.
      
    """
    def __init__(self, reference: Reference, settings: typing.Any = None, params: typing.Any = None, period: typing.Any = 0.0001, **kwargs) -> None:
        ...
    def advance(self, t: typing.Any) -> dict:
        """
        The governor's step for the period starting at t [s], a dict:
          status: the period's TimeScalingStatus
          s: path time at the period's start [s]
          s_dot: s' at the period's start [-]
          s_ddot: s'' over the period [1/s]
          compute_us: wall time of advance() [us]
        """
    def max_path_speed(self, s: typing.Any) -> float:
        """
        The braking curve: the largest s' from which the rest of the path can be followed, at path time s.
        """
    def nominal_torque(self, s: typing.Any, s_dot: typing.Any, s_ddot: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        The nominal torque a(s) s'' + b(s) s'^2 + c(s) of the scaled path, from the grid [N m].
        """
    def reset(self) -> None:
        """
        Starts over: s = 0 at the next advance(), s' = 1.
        """
    def time_optimal_time(self, s: typing.Any) -> float:
        """
        The time-optimal bound of the path up to path time s: the shortest time to reach s at s' <= 1 with the full torque limit, on the governor's grid (linear between its points) [s]; inf from where the path holds.
        """
    @property
    def feasible(self) -> bool:
        """
        True when the path can be followed to its end within the limit (with the margin)
        """
    @property
    def hold_at(self) -> float:
        """
        path time the governor holds before when not feasible [s]; inf otherwise
        """
    @property
    def path(self) -> Reference:
        ...
    @property
    def path_speed(self) -> float:
        """
        s' at the last advance()
        """
    @property
    def path_time(self) -> float:
        """
        s at the last advance() [s]
        """
    @property
    def period(self) -> float:
        ...
    @property
    def planned_duration(self) -> float:
        """
        the governed path's duration planned on the grid with the margin [s]; inf when it holds
        """
    @property
    def settings(self) -> TimeScalingSettings:
        ...
    @property
    def time_lost(self) -> float:
        """
        t - s at the last advance() [s]
        """
    @property
    def time_optimal_duration(self) -> float:
        """
        the time-optimal bound: shortest duration at s' <= 1 with the full torque limit, the same nominal model and grid [s]
        """
class ControllerStatus:
    """
    Outcome of one control step.
    
    Members:
    
      OK
    
      MAX_ITERATIONS
    
      TIME_LIMIT
    
      SOLVER_FAILURE
    
      FAULT
    """
    FAULT: typing.ClassVar[ControllerStatus]
    MAX_ITERATIONS: typing.ClassVar[ControllerStatus]
    OK: typing.ClassVar[ControllerStatus]
    SOLVER_FAILURE: typing.ClassVar[ControllerStatus]
    TIME_LIMIT: typing.ClassVar[ControllerStatus]
    __members__: typing.ClassVar[dict[str, ControllerStatus]]
    @typing.overload
    def __eq__(self, other: ControllerStatus) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: ControllerStatus) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class Controller:
    """
        A torque controller at a fixed period (the C++ real-time interface). step() computes one
        torque from a joint measurement, a reference and the time; simulate() and the real-time
        harness run any Controller.
      
    """
    step_info_fields: typing.ClassVar[tuple] = ('status', 'iterations', 'iteration_bound', 'cost', 'projected_gradient_norm', 'compute_us')
    def reset(self) -> None:
        """
        Forgets warm starts, filters and a latched fault.
        """
    def step(self, q: typing.Any, qd: typing.Any, reference: Reference, t: typing.Any) -> tuple[numpy.typing.NDArray[numpy.float64], dict]:
        """
        (torque, info): one control step. q and qd must have shape (4,); NaN or out-of-range values are accepted on purpose and put the controller in its latched fault state (zero torque), as on the robot. t must be a finite number [s] (ValueError otherwise). info is the step's StepInfo (status spelled 'ok', 'max_iterations', 'time_limit', 'solver_failure' or 'fault'):
          status: the step's ControllerStatus
          iterations: optimizer iterations (0 without optimizer)
          iteration_bound: a-priori bound on iterations (-1: none; 0 without optimizer)
          cost: optimal cost reached (0 without optimizer)
          projected_gradient_norm: first-order optimality at the returned point
          compute_us: wall time of the step [us]
        """
    @property
    def faulted(self) -> bool:
        """
        True while a fault is latched.
        """
    @property
    def name(self) -> str:
        ...
class PdSettings:
    """
    Settings of the joint-space PD (Table II defaults).
    """
    __hash__: typing.ClassVar[None] = None
    field_names: typing.ClassVar[tuple] = ('kp', 'kd', 'torque_limit', 'max_joint_angle', 'max_joint_velocity')
    @staticmethod
    def read(table: typing.Any, where: str = '') -> dict:
        """
        The settings a table (flat keywords, dotted C++ paths, sub-tables of the nested structs) sets, by flat keyword; ValueError naming the key.
        """
    @staticmethod
    def schema() -> list:
        """
        Every leaf setting: keyword (flat), path (C++), name, type, doc, allow_inf, default, choices.
        """
    def __copy__(self) -> PdSettings:
        ...
    def __deepcopy__(self, memo: typing.Any) -> PdSettings:
        ...
    def __eq__(self, arg0: typing.Any) -> typing.Any:
        ...
    def __getstate__(self) -> dict:
        ...
    def __init__(self, **kwargs) -> None:
        """
        Defaults with the given settings replaced, validated (ValueError naming the setting).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: dict) -> None:
        ...
    def to_dict(self) -> dict:
        """
        The fields as a dict (arrays as numpy arrays); Type(**d) rebuilds the object.
        """
    def validation_error(self) -> str:
        """
        An empty string when valid, else why not.
        """
    @property
    def kd(self) -> float:
        """
        derivative gain [N m s/rad]
        """
    @kd.setter
    def kd(self, arg1: float | int) -> None:
        ...
    @property
    def kp(self) -> float:
        """
        proportional gain [N m/rad]
        """
    @kp.setter
    def kp(self, arg1: float | int) -> None:
        ...
    @property
    def max_joint_angle(self) -> float:
        """
        |q| beyond this is a bad measurement (fault) [rad]
        """
    @max_joint_angle.setter
    def max_joint_angle(self, arg1: float | int) -> None:
        ...
    @property
    def max_joint_velocity(self) -> float:
        """
        |qd| beyond this is a bad measurement (fault) [rad/s]
        """
    @max_joint_velocity.setter
    def max_joint_velocity(self, arg1: float | int) -> None:
        ...
    @property
    def torque_limit(self) -> float:
        """
        saturation of the output torque [N m]
        """
    @torque_limit.setter
    def torque_limit(self, arg1: float | int) -> None:
        ...
class ParameterizationSettings:
    """
    The exponential parameterization of the NMPC torque (Table II).
    """
    __hash__: typing.ClassVar[None] = None
    field_names: typing.ClassVar[tuple] = ('lambda_', 'q', 'delta_max', 'torque_limit')
    @staticmethod
    def read(table: typing.Any, where: str = '') -> dict:
        """
        The settings a table (flat keywords, dotted C++ paths, sub-tables of the nested structs) sets, by flat keyword; ValueError naming the key.
        """
    @staticmethod
    def schema() -> list:
        """
        Every leaf setting: keyword (flat), path (C++), name, type, doc, allow_inf, default, choices.
        """
    def __copy__(self) -> ParameterizationSettings:
        ...
    def __deepcopy__(self, memo: typing.Any) -> ParameterizationSettings:
        ...
    def __eq__(self, arg0: typing.Any) -> typing.Any:
        ...
    def __getstate__(self) -> dict:
        ...
    def __init__(self, **kwargs) -> None:
        """
        Defaults with the given settings replaced, validated (ValueError naming the setting).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: dict) -> None:
        ...
    def to_dict(self) -> dict:
        """
        The fields as a dict (arrays as numpy arrays); Type(**d) rebuilds the object.
        """
    def validation_error(self) -> str:
        """
        An empty string when valid, else why not.
        """
    @property
    def delta_max(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        largest NMPC torque change per period, eq. (9), scalar or (4,) [N m]
        """
    @delta_max.setter
    def delta_max(self, arg1: float | int | collections.abc.Iterable[float]) -> None:
        ...
    @property
    def lambda_(self) -> float:
        """
        λ, decay rate of the exponential parameterization [1/s] (Table II: 180)
        """
    @lambda_.setter
    def lambda_(self, arg1: float | int) -> None:
        ...
    @property
    def q(self) -> int:
        """
        ratio of the second exponential's rate: 1 (Table II) or >= 2
        """
    @q.setter
    def q(self, arg1: int) -> None:
        ...
    @property
    def torque_limit(self) -> float:
        """
        bound on the NMPC torque sequence, eq. (7) [N m]
        """
    @torque_limit.setter
    def torque_limit(self, arg1: float | int) -> None:
        ...
class NmpcCostSettings:
    """
    Cost and prediction of the NMPC.
    """
    __hash__: typing.ClassVar[None] = None
    field_names: typing.ClassVar[tuple] = ('horizon', 'prediction_step_periods', 'settling_time', 'pose_weight', 'terminal_weight', 'terminal_pose_weight', 'terminal_velocity_weight', 'move_weight', 'pd_in_prediction', 'reference_feedforward')
    @staticmethod
    def read(table: typing.Any, where: str = '') -> dict:
        """
        The settings a table (flat keywords, dotted C++ paths, sub-tables of the nested structs) sets, by flat keyword; ValueError naming the key.
        """
    @staticmethod
    def schema() -> list:
        """
        Every leaf setting: keyword (flat), path (C++), name, type, doc, allow_inf, default, choices.
        """
    def __copy__(self) -> NmpcCostSettings:
        ...
    def __deepcopy__(self, memo: typing.Any) -> NmpcCostSettings:
        ...
    def __eq__(self, arg0: typing.Any) -> typing.Any:
        ...
    def __getstate__(self) -> dict:
        ...
    def __init__(self, **kwargs) -> None:
        """
        Defaults with the given settings replaced, validated (ValueError naming the setting).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: dict) -> None:
        ...
    def to_dict(self) -> dict:
        """
        The fields as a dict (arrays as numpy arrays); Type(**d) rebuilds the object.
        """
    def validation_error(self) -> str:
        """
        An empty string when valid, else why not.
        """
    @property
    def horizon(self) -> int:
        """
        N_p, prediction steps
        """
    @horizon.setter
    def horizon(self, arg1: int) -> None:
        ...
    @property
    def move_weight(self) -> float:
        """
        move suppression, relative to the first move's curvature [-]
        """
    @move_weight.setter
    def move_weight(self, arg1: float | int) -> None:
        ...
    @property
    def pd_in_prediction(self) -> bool:
        """
        predict under Γ_NMPC + Γ_PD (True) or Γ_NMPC alone
        """
    @pd_in_prediction.setter
    def pd_in_prediction(self, arg1: bool) -> None:
        ...
    @property
    def pose_weight(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        stage weight W on the pose error (x, y, z, alpha) [1/m², 1/rad²]
        """
    @pose_weight.setter
    def pose_weight(self, arg1: float | int | collections.abc.Iterable[float]) -> None:
        ...
    @property
    def prediction_step_periods(self) -> int:
        """
        prediction step h in control periods
        """
    @prediction_step_periods.setter
    def prediction_step_periods(self, arg1: int) -> None:
        ...
    @property
    def reference_feedforward(self) -> bool:
        """
        add the reference's inverse-dynamics torque to Γ_NMPC + Γ_PD (prediction and output)
        """
    @reference_feedforward.setter
    def reference_feedforward(self, arg1: bool) -> None:
        ...
    @property
    def settling_time(self) -> float:
        """
        t_r of the reference filter, eq. (5) [s]
        """
    @settling_time.setter
    def settling_time(self, arg1: float | int) -> None:
        ...
    @property
    def terminal_pose_weight(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        terminal weight W_p on the pose
        """
    @terminal_pose_weight.setter
    def terminal_pose_weight(self, arg1: float | int | collections.abc.Iterable[float]) -> None:
        ...
    @property
    def terminal_velocity_weight(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        terminal weight W_v on the velocity [s²/m², s²/rad²]
        """
    @terminal_velocity_weight.setter
    def terminal_velocity_weight(self, arg1: float | int | collections.abc.Iterable[float]) -> None:
        ...
    @property
    def terminal_weight(self) -> float:
        """
        λ_J, weight of the terminal term [-]
        """
    @terminal_weight.setter
    def terminal_weight(self, arg1: float | int) -> None:
        ...
class ObserverSettings:
    """
        The model-based state observer. Truthy when enabled, so that code reading the flat
        ``settings.observer`` as a bool keeps working.
      
    """
    __hash__: typing.ClassVar[None] = None
    field_names: typing.ClassVar[tuple] = ('enabled', 'bandwidth_hz', 'damping', 'estimate_disturbance', 'inertia_adaptation_hz', 'drive_model', 'drive_delay_periods', 'drive_torque_bandwidth_hz', 'start_from_encoders', 'compensate_delay')
    @staticmethod
    def read(table: typing.Any, where: str = '') -> dict:
        """
        The settings a table (flat keywords, dotted C++ paths, sub-tables of the nested structs) sets, by flat keyword; ValueError naming the key.
        """
    @staticmethod
    def schema() -> list:
        """
        Every leaf setting: keyword (flat), path (C++), name, type, doc, allow_inf, default, choices.
        """
    def __bool__(self) -> bool:
        ...
    def __copy__(self) -> ObserverSettings:
        ...
    def __deepcopy__(self, memo: typing.Any) -> ObserverSettings:
        ...
    def __eq__(self, arg0: typing.Any) -> typing.Any:
        ...
    def __getstate__(self) -> dict:
        ...
    def __init__(self, **kwargs) -> None:
        """
        Defaults with the given settings replaced, validated (ValueError naming the setting).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: dict) -> None:
        ...
    def to_dict(self) -> dict:
        """
        The fields as a dict (arrays as numpy arrays); Type(**d) rebuilds the object.
        """
    def validation_error(self) -> str:
        """
        An empty string when valid, else why not.
        """
    @property
    def bandwidth_hz(self) -> float:
        """
        observer error-dynamics bandwidth [Hz]
        """
    @bandwidth_hz.setter
    def bandwidth_hz(self, arg1: float | int) -> None:
        ...
    @property
    def compensate_delay(self) -> bool:
        """
        the NMPC starts from its start state carried over the drive's delay
        """
    @compensate_delay.setter
    def compensate_delay(self, arg1: bool) -> None:
        ...
    @property
    def damping(self) -> float:
        """
        observer damping (second-order observer only) [-]
        """
    @damping.setter
    def damping(self, arg1: float | int) -> None:
        ...
    @property
    def drive_delay_periods(self) -> int:
        """
        the drive's delay [periods] (datasheet; realistic robot: 1)
        """
    @drive_delay_periods.setter
    def drive_delay_periods(self, arg1: int) -> None:
        ...
    @property
    def drive_model(self) -> bool:
        """
        observer predicts with the torque the drive delivers (delay and current loop)
        """
    @drive_model.setter
    def drive_model(self, arg1: bool) -> None:
        ...
    @property
    def drive_torque_bandwidth_hz(self) -> float:
        """
        the drive's current-loop bandwidth [Hz] (datasheet; realistic robot: 1000; 0: none)
        """
    @drive_torque_bandwidth_hz.setter
    def drive_torque_bandwidth_hz(self, arg1: float | int) -> None:
        ...
    @property
    def enabled(self) -> bool:
        """
        model-based state observer on (True) or the raw measurement
        """
    @enabled.setter
    def enabled(self, arg1: bool) -> None:
        ...
    @property
    def estimate_disturbance(self) -> bool:
        """
        observer estimates an acceleration offset (offset-free prediction)
        """
    @estimate_disturbance.setter
    def estimate_disturbance(self, arg1: bool) -> None:
        ...
    @property
    def inertia_adaptation_hz(self) -> float:
        """
        rate of the observer's rotor-inertia estimate [Hz] (0: off)
        """
    @inertia_adaptation_hz.setter
    def inertia_adaptation_hz(self, arg1: float | int) -> None:
        ...
    @property
    def start_from_encoders(self) -> bool:
        """
        the NMPC starts from the encoders' pose, not the observer's
        """
    @start_from_encoders.setter
    def start_from_encoders(self, arg1: bool) -> None:
        ...
class FastGradientSettings:
    """
    The fast gradient solver (Algorithm 1).
    """
    __hash__: typing.ClassVar[None] = None
    field_names: typing.ClassVar[tuple] = ('max_iterations', 'tolerance', 'momentum', 'beta', 'lipschitz_safety', 'restart', 'diagonal_scaling', 'gauss_newton', 'max_linearizations', 'max_qp_iterations', 'cost_tolerance', 'time_budget_us', 'active_set_solves', 'kink_steps', 'kink_tolerance')
    @staticmethod
    def read(table: typing.Any, where: str = '') -> dict:
        """
        The settings a table (flat keywords, dotted C++ paths, sub-tables of the nested structs) sets, by flat keyword; ValueError naming the key.
        """
    @staticmethod
    def schema() -> list:
        """
        Every leaf setting: keyword (flat), path (C++), name, type, doc, allow_inf, default, choices.
        """
    def __copy__(self) -> FastGradientSettings:
        ...
    def __deepcopy__(self, memo: typing.Any) -> FastGradientSettings:
        ...
    def __eq__(self, arg0: typing.Any) -> typing.Any:
        ...
    def __getstate__(self) -> dict:
        ...
    def __init__(self, **kwargs) -> None:
        """
        Defaults with the given settings replaced, validated (ValueError naming the setting).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: dict) -> None:
        ...
    def to_dict(self) -> dict:
        """
        The fields as a dict (arrays as numpy arrays); Type(**d) rebuilds the object.
        """
    def validation_error(self) -> str:
        """
        An empty string when valid, else why not.
        """
    @property
    def active_set_solves(self) -> int:
        """
        cap on the active-set solves per box QP before the fast gradient iteration, 0..64; 0: none
        """
    @active_set_solves.setter
    def active_set_solves(self, arg1: int) -> None:
        ...
    @property
    def beta(self) -> float:
        """
        constant momentum β in [0, 1) (momentum='constant')
        """
    @beta.setter
    def beta(self, arg1: float | int) -> None:
        ...
    @property
    def cost_tolerance(self) -> float:
        """
        second stopping test: model decrease at most this times |J| [-]
        """
    @cost_tolerance.setter
    def cost_tolerance(self, arg1: float | int) -> None:
        ...
    @property
    def diagonal_scaling(self) -> bool:
        """
        step along the gradient divided by the problem's diagonal majorizer when it has one
        """
    @diagonal_scaling.setter
    def diagonal_scaling(self, arg1: bool) -> None:
        ...
    @property
    def gauss_newton(self) -> bool:
        """
        projected Gauss-Newton with fast-gradient box QPs (True) or Algorithm 1 on the cost
        """
    @gauss_newton.setter
    def gauss_newton(self, arg1: bool) -> None:
        ...
    @property
    def kink_steps(self) -> bool:
        """
        after a rejected step, minimize the larger of the two one-sided models (a kink) instead of halving
        """
    @kink_steps.setter
    def kink_steps(self, arg1: bool) -> None:
        ...
    @property
    def kink_tolerance(self) -> float:
        """
        third stopping test: two-piece model decrease at most this times |J| [-]
        """
    @kink_tolerance.setter
    def kink_tolerance(self, arg1: float | int) -> None:
        ...
    @property
    def lipschitz_safety(self) -> float:
        """
        factor on the Lipschitz estimate [-]
        """
    @lipschitz_safety.setter
    def lipschitz_safety(self, arg1: float | int) -> None:
        ...
    @property
    def max_iterations(self) -> int:
        """
        fast gradient iteration cap
        """
    @max_iterations.setter
    def max_iterations(self, arg1: int) -> None:
        ...
    @property
    def max_linearizations(self) -> int:
        """
        cap on Gauss-Newton models (evaluations with sensitivities) per step
        """
    @max_linearizations.setter
    def max_linearizations(self, arg1: int) -> None:
        ...
    @property
    def max_qp_iterations(self) -> int:
        """
        cap on fast gradient iterations per box QP
        """
    @max_qp_iterations.setter
    def max_qp_iterations(self, arg1: int) -> None:
        ...
    @property
    def momentum(self) -> str:
        """
        'nesterov' (default) or 'constant' (uses beta)
        """
    @momentum.setter
    def momentum(self, arg1: str) -> None:
        ...
    @property
    def restart(self) -> bool:
        """
        gradient restart of the momentum
        """
    @restart.setter
    def restart(self, arg1: bool) -> None:
        ...
    @property
    def time_budget_us(self) -> float:
        """
        solver time budget per step [us]; 0: none (status TIME_LIMIT when hit)
        """
    @time_budget_us.setter
    def time_budget_us(self, arg1: float | int) -> None:
        ...
    @property
    def tolerance(self) -> float:
        """
        fast gradient tolerance on the projected step [decision units]
        """
    @tolerance.setter
    def tolerance(self, arg1: float | int) -> None:
        ...
class PD(Controller):
    """
        The standard joint-space PD of the paper: Sat(Kp (q_d - q) + Kd (qd_d - qd)).
    
        PD(settings=None, **settings), e.g. PD(kp=4000, kd=110, torque_limit=8).
      
    """
    def __init__(self, settings: typing.Any = None, **kwargs) -> None:
        ...
    @property
    def settings(self) -> PdSettings:
        ...
class PdFeedforwardSettings:
    """
    Settings of the PD + feedforward: the PD's (Table II defaults) and feedforward_scale.
    """
    __hash__: typing.ClassVar[None] = None
    field_names: typing.ClassVar[tuple] = ('kp', 'kd', 'torque_limit', 'max_joint_angle', 'max_joint_velocity', 'feedforward_scale', 'structural_mode_hz')
    @staticmethod
    def read(table: typing.Any, where: str = '') -> dict:
        """
        The settings a table (flat keywords, dotted C++ paths, sub-tables of the nested structs) sets, by flat keyword; ValueError naming the key.
        """
    @staticmethod
    def schema() -> list:
        """
        Every leaf setting: keyword (flat), path (C++), name, type, doc, allow_inf, default, choices.
        """
    def __copy__(self) -> PdFeedforwardSettings:
        ...
    def __deepcopy__(self, memo: typing.Any) -> PdFeedforwardSettings:
        ...
    def __eq__(self, arg0: typing.Any) -> typing.Any:
        ...
    def __getstate__(self) -> dict:
        ...
    def __init__(self, **kwargs) -> None:
        """
        Defaults with the given settings replaced, validated (ValueError naming the setting).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: dict) -> None:
        ...
    def to_dict(self) -> dict:
        """
        The fields as a dict (arrays as numpy arrays); Type(**d) rebuilds the object.
        """
    def validation_error(self) -> str:
        """
        An empty string when valid, else why not.
        """
    @property
    def feedforward_scale(self) -> float:
        """
        factor on the inverse-dynamics feedforward (1: full, 0: plain PD) [-]
        """
    @feedforward_scale.setter
    def feedforward_scale(self, arg1: float | int) -> None:
        ...
    @property
    def kd(self) -> float:
        """
        derivative gain [N m s/rad] (pd.kd)
        """
    @kd.setter
    def kd(self, arg1: float | int) -> None:
        ...
    @property
    def kp(self) -> float:
        """
        proportional gain [N m/rad] (pd.kp)
        """
    @kp.setter
    def kp(self, arg1: float | int) -> None:
        ...
    @property
    def max_joint_angle(self) -> float:
        """
        |q| beyond this is a bad measurement (fault) [rad] (pd.max_joint_angle)
        """
    @max_joint_angle.setter
    def max_joint_angle(self, arg1: float | int) -> None:
        ...
    @property
    def max_joint_velocity(self) -> float:
        """
        |qd| beyond this is a bad measurement (fault) [rad/s] (pd.max_joint_velocity)
        """
    @max_joint_velocity.setter
    def max_joint_velocity(self, arg1: float | int) -> None:
        ...
    @property
    def pd(self) -> PdSettings:
        """
        gains, output saturation and plausibility limits
        """
    @pd.setter
    def pd(self, arg1: typing.Any) -> None:
        ...
    @property
    def structural_mode_hz(self) -> float:
        """
        the arm chains' first structural mode [Hz] (datasheet or tap test): the motors track the reference shifted by the deflection it needs; 0: rigid
        """
    @structural_mode_hz.setter
    def structural_mode_hz(self, arg1: float | int) -> None:
        ...
    @property
    def torque_limit(self) -> float:
        """
        saturation of the output torque [N m] (pd.torque_limit)
        """
    @torque_limit.setter
    def torque_limit(self, arg1: float | int) -> None:
        ...
class PDFeedforward(Controller):
    """
        PD plus the inverse-dynamics feedforward of the desired trajectory (computed torque, the
        industrial baseline): Sat(s_ff ID(X_d, Xd_d, Xdd_d) + Kp (q_d - q) + Kd (qd_d - qd)), with
        ID the inverse dynamics of the controller's model at the reference sample.
    
        PDFeedforward(settings=None, params=None, **settings): params the VeloceParams of the
        controller's model (the nominal robot when None), e.g. PDFeedforward(kp=4000, kd=110).
      
    """
    def __init__(self, settings: typing.Any = None, params: typing.Any = None, **kwargs) -> None:
        ...
    @property
    def feedforward_torque(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        s_ff times the inverse-dynamics torque of the last step, before saturation [N m]
        """
    @property
    def settings(self) -> PdFeedforwardSettings:
        ...
class ExFastSettings:
    """
        Settings of the Ex-Fast NMPC-PD, nested as in C++ (pd, parameterization, cost,
        forward_kinematics, observer, solver) and flat as keywords (field_names: horizon,
        lambda_, observer, ...; docs/architecture.md, docs/controllers.md).
      
    """
    __hash__: typing.ClassVar[None] = None
    field_names: typing.ClassVar[tuple] = ('period', 'kp', 'kd', 'torque_limit', 'max_joint_angle', 'max_joint_velocity', 'lambda_', 'q', 'delta_max', 'nmpc_torque_limit', 'horizon', 'prediction_step_periods', 'settling_time', 'pose_weight', 'terminal_weight', 'terminal_pose_weight', 'terminal_velocity_weight', 'move_weight', 'pd_in_prediction', 'reference_feedforward', 'fk_max_iterations', 'fk_tolerance', 'observer', 'observer_bandwidth_hz', 'observer_damping', 'estimate_disturbance', 'inertia_adaptation_hz', 'drive_model', 'drive_delay_periods', 'drive_torque_bandwidth_hz', 'start_from_encoders', 'compensate_delay', 'pd_uses_observer', 'structural_mode_hz', 'nmpc', 'shift_warm_start', 'max_iterations', 'tolerance', 'momentum', 'beta', 'lipschitz_safety', 'restart', 'diagonal_scaling', 'gauss_newton', 'max_linearizations', 'max_qp_iterations', 'cost_tolerance', 'time_budget_us', 'active_set_solves', 'kink_steps', 'kink_tolerance')
    @staticmethod
    def read(table: typing.Any, where: str = '') -> dict:
        """
        The settings a table (flat keywords, dotted C++ paths, sub-tables of the nested structs) sets, by flat keyword; ValueError naming the key.
        """
    @staticmethod
    def schema() -> list:
        """
        Every leaf setting: keyword (flat), path (C++), name, type, doc, allow_inf, default, choices.
        """
    def __copy__(self) -> ExFastSettings:
        ...
    def __deepcopy__(self, memo: typing.Any) -> ExFastSettings:
        ...
    def __eq__(self, arg0: typing.Any) -> typing.Any:
        ...
    def __getstate__(self) -> dict:
        ...
    def __init__(self, **kwargs) -> None:
        """
        Defaults with the given settings replaced, validated (ValueError naming the setting).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: dict) -> None:
        ...
    def to_dict(self) -> dict:
        """
        The fields as a dict (arrays as numpy arrays); Type(**d) rebuilds the object.
        """
    def validation_error(self) -> str:
        """
        An empty string when valid, else why not.
        """
    @property
    def active_set_solves(self) -> int:
        """
        cap on the active-set solves per box QP before the fast gradient iteration, 0..64; 0: none (solver.active_set_solves)
        """
    @active_set_solves.setter
    def active_set_solves(self, arg1: int) -> None:
        ...
    @property
    def beta(self) -> float:
        """
        constant momentum β in [0, 1) (momentum='constant') (solver.beta)
        """
    @beta.setter
    def beta(self, arg1: float | int) -> None:
        ...
    @property
    def compensate_delay(self) -> bool:
        """
        the NMPC starts from its start state carried over the drive's delay (observer.compensate_delay)
        """
    @compensate_delay.setter
    def compensate_delay(self, arg1: bool) -> None:
        ...
    @property
    def cost(self) -> NmpcCostSettings:
        """
        cost and prediction
        """
    @cost.setter
    def cost(self, arg1: typing.Any) -> None:
        ...
    @property
    def cost_tolerance(self) -> float:
        """
        second stopping test: model decrease at most this times |J| [-] (solver.cost_tolerance)
        """
    @cost_tolerance.setter
    def cost_tolerance(self, arg1: float | int) -> None:
        ...
    @property
    def delta_max(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        largest NMPC torque change per period, eq. (9), scalar or (4,) [N m] (parameterization.delta_max)
        """
    @delta_max.setter
    def delta_max(self, arg1: float | int | collections.abc.Iterable[float]) -> None:
        ...
    @property
    def diagonal_scaling(self) -> bool:
        """
        step along the gradient divided by the problem's diagonal majorizer when it has one (solver.diagonal_scaling)
        """
    @diagonal_scaling.setter
    def diagonal_scaling(self, arg1: bool) -> None:
        ...
    @property
    def drive_delay_periods(self) -> int:
        """
        the drive's delay [periods] (datasheet; realistic robot: 1) (observer.drive_delay_periods)
        """
    @drive_delay_periods.setter
    def drive_delay_periods(self, arg1: int) -> None:
        ...
    @property
    def drive_model(self) -> bool:
        """
        observer predicts with the torque the drive delivers (delay and current loop) (observer.drive_model)
        """
    @drive_model.setter
    def drive_model(self, arg1: bool) -> None:
        ...
    @property
    def drive_torque_bandwidth_hz(self) -> float:
        """
        the drive's current-loop bandwidth [Hz] (datasheet; realistic robot: 1000; 0: none) (observer.drive_torque_bandwidth_hz)
        """
    @drive_torque_bandwidth_hz.setter
    def drive_torque_bandwidth_hz(self, arg1: float | int) -> None:
        ...
    @property
    def estimate_disturbance(self) -> bool:
        """
        observer estimates an acceleration offset (offset-free prediction) (observer.estimate_disturbance)
        """
    @estimate_disturbance.setter
    def estimate_disturbance(self, arg1: bool) -> None:
        ...
    @property
    def fk_max_iterations(self) -> int:
        """
        Newton cap of the forward kinematics (forward_kinematics.max_iterations)
        """
    @fk_max_iterations.setter
    def fk_max_iterations(self, arg1: int) -> None:
        ...
    @property
    def fk_tolerance(self) -> float:
        """
        forward kinematics tolerance [rad] (forward_kinematics.tolerance)
        """
    @fk_tolerance.setter
    def fk_tolerance(self, arg1: float | int) -> None:
        ...
    @property
    def forward_kinematics(self) -> ForwardKinematicsSettings:
        """
        measured pose from q
        """
    @forward_kinematics.setter
    def forward_kinematics(self, arg1: typing.Any) -> None:
        ...
    @property
    def gauss_newton(self) -> bool:
        """
        projected Gauss-Newton with fast-gradient box QPs (True) or Algorithm 1 on the cost (solver.gauss_newton)
        """
    @gauss_newton.setter
    def gauss_newton(self, arg1: bool) -> None:
        ...
    @property
    def horizon(self) -> int:
        """
        N_p, prediction steps (cost.horizon)
        """
    @horizon.setter
    def horizon(self, arg1: int) -> None:
        ...
    @property
    def inertia_adaptation_hz(self) -> float:
        """
        rate of the observer's rotor-inertia estimate [Hz] (0: off) (observer.inertia_adaptation_hz)
        """
    @inertia_adaptation_hz.setter
    def inertia_adaptation_hz(self, arg1: float | int) -> None:
        ...
    @property
    def kd(self) -> float:
        """
        derivative gain [N m s/rad] (pd.kd)
        """
    @kd.setter
    def kd(self, arg1: float | int) -> None:
        ...
    @property
    def kink_steps(self) -> bool:
        """
        after a rejected step, minimize the larger of the two one-sided models (a kink) instead of halving (solver.kink_steps)
        """
    @kink_steps.setter
    def kink_steps(self, arg1: bool) -> None:
        ...
    @property
    def kink_tolerance(self) -> float:
        """
        third stopping test: two-piece model decrease at most this times |J| [-] (solver.kink_tolerance)
        """
    @kink_tolerance.setter
    def kink_tolerance(self, arg1: float | int) -> None:
        ...
    @property
    def kp(self) -> float:
        """
        proportional gain [N m/rad] (pd.kp)
        """
    @kp.setter
    def kp(self, arg1: float | int) -> None:
        ...
    @property
    def lambda_(self) -> float:
        """
        λ, decay rate of the exponential parameterization [1/s] (Table II: 180) (parameterization.lambda)
        """
    @lambda_.setter
    def lambda_(self, arg1: float | int) -> None:
        ...
    @property
    def lipschitz_safety(self) -> float:
        """
        factor on the Lipschitz estimate [-] (solver.lipschitz_safety)
        """
    @lipschitz_safety.setter
    def lipschitz_safety(self, arg1: float | int) -> None:
        ...
    @property
    def max_iterations(self) -> int:
        """
        fast gradient iteration cap (solver.max_iterations)
        """
    @max_iterations.setter
    def max_iterations(self, arg1: int) -> None:
        ...
    @property
    def max_joint_angle(self) -> float:
        """
        |q| beyond this is a bad measurement (fault) [rad] (pd.max_joint_angle)
        """
    @max_joint_angle.setter
    def max_joint_angle(self, arg1: float | int) -> None:
        ...
    @property
    def max_joint_velocity(self) -> float:
        """
        |qd| beyond this is a bad measurement (fault) [rad/s] (pd.max_joint_velocity)
        """
    @max_joint_velocity.setter
    def max_joint_velocity(self, arg1: float | int) -> None:
        ...
    @property
    def max_linearizations(self) -> int:
        """
        cap on Gauss-Newton models (evaluations with sensitivities) per step (solver.max_linearizations)
        """
    @max_linearizations.setter
    def max_linearizations(self, arg1: int) -> None:
        ...
    @property
    def max_qp_iterations(self) -> int:
        """
        cap on fast gradient iterations per box QP (solver.max_qp_iterations)
        """
    @max_qp_iterations.setter
    def max_qp_iterations(self, arg1: int) -> None:
        ...
    @property
    def momentum(self) -> str:
        """
        'nesterov' (default) or 'constant' (uses beta) (solver.momentum)
        """
    @momentum.setter
    def momentum(self, arg1: str) -> None:
        ...
    @property
    def move_weight(self) -> float:
        """
        move suppression, relative to the first move's curvature [-] (cost.move_weight)
        """
    @move_weight.setter
    def move_weight(self, arg1: float | int) -> None:
        ...
    @property
    def nmpc(self) -> bool:
        """
        False: no NMPC term (the ablation 'PD on the observer's velocity') (nmpc_enabled)
        """
    @nmpc.setter
    def nmpc(self, arg1: bool) -> None:
        ...
    @property
    def nmpc_enabled(self) -> bool:
        """
        False: no NMPC term (the ablation 'PD on the observer's velocity')
        """
    @nmpc_enabled.setter
    def nmpc_enabled(self, arg1: bool) -> None:
        ...
    @property
    def nmpc_torque_limit(self) -> float:
        """
        bound on the NMPC torque sequence, eq. (7) [N m] (parameterization.torque_limit)
        """
    @nmpc_torque_limit.setter
    def nmpc_torque_limit(self, arg1: float | int) -> None:
        ...
    @property
    def observer(self) -> ObserverSettings:
        """
        model-based state estimate for the prediction
        """
    @observer.setter
    def observer(self, arg1: typing.Any) -> None:
        ...
    @property
    def observer_bandwidth_hz(self) -> float:
        """
        observer error-dynamics bandwidth [Hz] (observer.bandwidth_hz)
        """
    @observer_bandwidth_hz.setter
    def observer_bandwidth_hz(self, arg1: float | int) -> None:
        ...
    @property
    def observer_damping(self) -> float:
        """
        observer damping (second-order observer only) [-] (observer.damping)
        """
    @observer_damping.setter
    def observer_damping(self, arg1: float | int) -> None:
        ...
    @property
    def parameterization(self) -> ParameterizationSettings:
        """
        exponential parameterization of the NMPC torque
        """
    @parameterization.setter
    def parameterization(self, arg1: typing.Any) -> None:
        ...
    @property
    def pd(self) -> PdSettings:
        """
        the PD term and the output limit
        """
    @pd.setter
    def pd(self, arg1: typing.Any) -> None:
        ...
    @property
    def pd_in_prediction(self) -> bool:
        """
        predict under Γ_NMPC + Γ_PD (True) or Γ_NMPC alone (cost.pd_in_prediction)
        """
    @pd_in_prediction.setter
    def pd_in_prediction(self, arg1: bool) -> None:
        ...
    @property
    def pd_uses_observer(self) -> bool:
        """
        the PD term's velocity from the observer (True) or the drive
        """
    @pd_uses_observer.setter
    def pd_uses_observer(self, arg1: bool) -> None:
        ...
    @property
    def period(self) -> float:
        """
        control period T_e [s]: of the parameterization, the prediction and the observer
        """
    @period.setter
    def period(self, arg1: float | int) -> None:
        ...
    @property
    def pose_weight(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        stage weight W on the pose error (x, y, z, alpha) [1/m², 1/rad²] (cost.pose_weight)
        """
    @pose_weight.setter
    def pose_weight(self, arg1: float | int | collections.abc.Iterable[float]) -> None:
        ...
    @property
    def prediction_step_periods(self) -> int:
        """
        prediction step h in control periods (cost.prediction_step_periods)
        """
    @prediction_step_periods.setter
    def prediction_step_periods(self, arg1: int) -> None:
        ...
    @property
    def q(self) -> int:
        """
        ratio of the second exponential's rate: 1 (Table II) or >= 2 (parameterization.q)
        """
    @q.setter
    def q(self, arg1: int) -> None:
        ...
    @property
    def reference_feedforward(self) -> bool:
        """
        add the reference's inverse-dynamics torque to Γ_NMPC + Γ_PD (prediction and output) (cost.reference_feedforward)
        """
    @reference_feedforward.setter
    def reference_feedforward(self, arg1: bool) -> None:
        ...
    @property
    def restart(self) -> bool:
        """
        gradient restart of the momentum (solver.restart)
        """
    @restart.setter
    def restart(self, arg1: bool) -> None:
        ...
    @property
    def settling_time(self) -> float:
        """
        t_r of the reference filter, eq. (5) [s] (cost.settling_time)
        """
    @settling_time.setter
    def settling_time(self, arg1: float | int) -> None:
        ...
    @property
    def shift_warm_start(self) -> bool:
        """
        warm start from the last plan shifted by one period (True) or the last decision
        """
    @shift_warm_start.setter
    def shift_warm_start(self, arg1: bool) -> None:
        ...
    @property
    def solver(self) -> FastGradientSettings:
        """
        the fast gradient solver
        """
    @solver.setter
    def solver(self, arg1: typing.Any) -> None:
        ...
    @property
    def start_from_encoders(self) -> bool:
        """
        the NMPC starts from the encoders' pose, not the observer's (observer.start_from_encoders)
        """
    @start_from_encoders.setter
    def start_from_encoders(self, arg1: bool) -> None:
        ...
    @property
    def structural_mode_hz(self) -> float:
        """
        the arm chains' first structural mode [Hz] (datasheet or tap test): the motors track the reference shifted by the deflection it needs; 0: rigid
        """
    @structural_mode_hz.setter
    def structural_mode_hz(self, arg1: float | int) -> None:
        ...
    @property
    def terminal_pose_weight(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        terminal weight W_p on the pose (cost.terminal_pose_weight)
        """
    @terminal_pose_weight.setter
    def terminal_pose_weight(self, arg1: float | int | collections.abc.Iterable[float]) -> None:
        ...
    @property
    def terminal_velocity_weight(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        terminal weight W_v on the velocity [s²/m², s²/rad²] (cost.terminal_velocity_weight)
        """
    @terminal_velocity_weight.setter
    def terminal_velocity_weight(self, arg1: float | int | collections.abc.Iterable[float]) -> None:
        ...
    @property
    def terminal_weight(self) -> float:
        """
        λ_J, weight of the terminal term [-] (cost.terminal_weight)
        """
    @terminal_weight.setter
    def terminal_weight(self, arg1: float | int) -> None:
        ...
    @property
    def time_budget_us(self) -> float:
        """
        solver time budget per step [us]; 0: none (status TIME_LIMIT when hit) (solver.time_budget_us)
        """
    @time_budget_us.setter
    def time_budget_us(self, arg1: float | int) -> None:
        ...
    @property
    def tolerance(self) -> float:
        """
        fast gradient tolerance on the projected step [decision units] (solver.tolerance)
        """
    @tolerance.setter
    def tolerance(self, arg1: float | int) -> None:
        ...
    @property
    def torque_limit(self) -> float:
        """
        saturation of the output torque [N m] (pd.torque_limit)
        """
    @torque_limit.setter
    def torque_limit(self, arg1: float | int) -> None:
        ...
class ExFastNmpcPd(Controller):
    """
        The paper's Ex-Fast NMPC-PD (eq. 13): the exponentially parameterized NMPC solved by the
        fast gradient solver, plus the PD term, saturated.
    
        ExFastNmpcPd(settings=None, params=None, **settings): params the VeloceParams of the
        controller's model (the nominal robot when None), e.g. ExFastNmpcPd(horizon=5).
      
    """
    def __init__(self, settings: typing.Any = None, params: typing.Any = None, **kwargs) -> None:
        ...
    @property
    def decision(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        the decision p (and s for q >= 2) of the last step
        """
    @property
    def estimated_disturbance(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        the observer's acceleration offset d of the last step
        """
    @property
    def estimated_inertia_error(self) -> float:
        """
        the observer's rotor-inertia estimate θ = ΔI_act / I_act (0 unless inertia_adaptation_hz > 0)
        """
    @property
    def estimated_pose(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        the observer's pose estimate of the last step
        """
    @property
    def estimated_velocity(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        the observer's velocity estimate of the last step
        """
    @property
    def nmpc_torque(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Γ_NMPC of the last step
        """
    @property
    def pd_torque(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Γ_PD of the last step
        """
    @property
    def settings(self) -> ExFastSettings:
        ...
class SimResult:
    """
        The log of a closed-loop run, one row per control period (the state at its start).
        Arrays: t, X (measured: forward kinematics of the encoders with the nominal model), X_true, X_d, q (encoders),
        q_true, q_d, qd, tau (commanded), tau_applied, iterations, iteration_bound, compute_us, cost, status; and the
        stored tracking errors X_error = X_d - X, X_true_error, q_error, q_true_error (float32).
        Stored: X_d and q_d in float64, the four errors, qd, tau, tau_applied, compute_us and cost in float32,
        iterations and iteration_bound in int32, status in int8 (193 B a row); t, X, X_true, q and q_true are
        float64 arrays built on access (desired - error in double, within 6e-8 of the error of the loop's values).
      
    """
    log_columns: typing.ClassVar[dict] = {'X_d': 'float64', 'X_error': 'float32', 'X_true_error': 'float32', 'q_d': 'float64', 'q_error': 'float32', 'q_true_error': 'float32', 'qd': 'float32', 'tau': 'float32', 'tau_applied': 'float32', 'iterations': 'int32', 'compute_us': 'float32', 'cost': 'float32', 'status': 'int8'}
    run_metrics_fields: typing.ClassVar[tuple] = ('steps', 'duration_s', 'rmse_tra_mm', 'rmse_rot_deg', 'rmse_q_deg', 'true_rmse_tra_mm', 'true_rmse_rot_deg', 'true_rmse_q_deg', 'max_err_tra_mm', 'max_err_rot_deg', 'max_err_q_deg', 'floor_rmse_tra_mm', 'floor_rmse_rot_deg', 'above_floor_rmse_tra_mm', 'above_floor_rmse_rot_deg', 'path_rmse_tra_mm', 'path_max_tra_mm', 'chatter_rms_nm', 'torque_tv_nm_per_s', 'saturation_share', 'max_abs_torque_nm', 'energy_mech_j', 'energy_elec_j', 'status_counts', 'mean_iterations', 'max_iterations', 'compute_mean_us', 'compute_max_us', 'compute_p50_us', 'compute_p99_us', 'compute_p99_9_us')
    time_scaling_fields: typing.ClassVar[tuple] = ('enabled', 'completed', 'nominal_duration_s', 'time_lost_s', 'planned_duration_s', 'time_optimal_duration_s', 'min_path_speed', 'slowed_share', 'saturated_share', 'holding_steps', 'compute_p50_us', 'compute_p99_us', 'compute_max_us')
    def compute_percentile_us(self, p: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        Nearest-rank percentile p in [0, 100] of the computation time over every simulated step [us], within 0.481 % of the exact value (the first and last ranks exact; NaN without steps).
        """
    def metrics(self) -> dict:
        """
        The run's metrics, accumulated in C++ over every simulated step (docs/scenarios.md), a dict of numbers: RunMetrics' fields (its field list, but the steps section: step_statistics())
          steps: control periods simulated
          duration_s: steps T_e [s]
          rmse_tra_mm: RMSE of the measured translation error, eq. (14) [mm]
          rmse_rot_deg: RMSE of the measured rotation error, eq. (15) [deg]
          rmse_q_deg: RMSE of the measured joint error, eq. (16) [deg]
          true_rmse_tra_mm: RMSE of the true translation error [mm]
          true_rmse_rot_deg: RMSE of the true rotation error [deg]
          true_rmse_q_deg: RMSE of the true joint error [deg]
          max_err_tra_mm: max true translation error [mm]
          max_err_rot_deg: max true rotation error [deg]
          max_err_q_deg: max true joint error norm [deg]
          floor_rmse_tra_mm: RMS of X_d - FK_true(q_d), translation: the length error [mm]
          floor_rmse_rot_deg: RMS of X_d - FK_true(q_d), rotation [deg]
          above_floor_rmse_tra_mm: RMS of FK_true(q_d) - X_true, translation [mm]
          above_floor_rmse_rot_deg: RMS of FK_true(q_d) - X_true, rotation [deg]
          path_rmse_tra_mm: RMS distance of the true position from the geometric path [mm]
          path_max_tra_mm: max distance from the geometric path [mm]
          chatter_rms_nm: RMS change of the commanded torque per period [N m]
          torque_tv_nm_per_s: total variation of the commanded torque per second [N m/s]
          saturation_share: share of steps with a joint at the saturation torque [-]
          max_abs_torque_nm: max |commanded torque| [N m]
          energy_mech_j: integral of sum |tau_a qd| [J]
          energy_elec_j: integral of sum tau_a^2 / k_m^2 (copper loss) [J]
          fault_steps: steps the controller was in ControllerStatus.FAULT
          faulted: fault_steps > 0
        and the time-scaling governor's time_scaled, time_lost_s (NaN when the path was not finished), min_path_speed, slowed_share (share of periods with s' < 1): 0, 0, 1, 0 without a governor.
        """
    def rmse(self, use_true_state: bool = False) -> dict:
        """
        Eq. (14)-(16) over the logged rows, errors desired - measured (or desired - true), a dict:
          rmse_tra_mm: RMSE of the translation error, eq. (14) [mm]
          rmse_rot_deg: RMSE of the rotation error, eq. (15) [deg]
          rmse_q_deg: RMSE of the joint error, eq. (16) [deg]
          max_abs_torque: max |commanded torque| [N m]
        """
    def step_statistics(self) -> dict:
        """
        The controller's per-step figures over every simulated step, whatever log_every kept, a dict: steps; compute {median_us, p99_us, p99_9_us, max_us, mean_us} (the compute_* below, under the run logs' names); and RunMetrics' steps section (status_counts: of the statuses that occurred, by ControllerStatus name):
          status_counts: steps per ControllerStatus
          mean_iterations: exact mean of StepInfo.iterations
          max_iterations: exact max of StepInfo.iterations
          compute_mean_us: exact mean of StepInfo.compute_us [us]
          compute_max_us: exact max of StepInfo.compute_us [us]
          compute_p50_us: nearest-rank median of compute_us, within 0.481 % [us]
          compute_p99_us: nearest-rank 99th percentile of compute_us [us]
          compute_p99_9_us: nearest-rank 99.9th percentile of compute_us [us]
        """
    @property
    def X(self) -> numpy.ndarray:
        """
        measured pose (forward kinematics of the encoders); float64, built on access from the stored float32 error: desired - error in double
        """
    @property
    def X_d(self) -> numpy.ndarray:
        """
        desired pose (stored, float64)
        """
    @property
    def X_error(self) -> numpy.ndarray:
        """
        X_d - X, the measured Cartesian tracking error (stored, float32)
        """
    @property
    def X_true(self) -> numpy.ndarray:
        """
        the plant's true pose; float64, built on access from the stored float32 error: desired - error in double
        """
    @property
    def X_true_error(self) -> numpy.ndarray:
        """
        X_d - X_true (stored, float32)
        """
    @property
    def compute_us(self) -> numpy.ndarray:
        """
        the controller's timing of its step [us] (stored, float32)
        """
    @property
    def cost(self) -> numpy.ndarray:
        """
        the solver's cost at its solution (stored, float32)
        """
    @property
    def error(self) -> str:
        """
        why the run stopped early; empty when it ran to the end
        """
    @property
    def fault_reason(self) -> str:
        """
        the first fault: its time and step, what was measured, how many steps were in fault; empty when the controller never faulted
        """
    @property
    def fault_time(self) -> typing.Any:
        """
        time of the first fault step [s]; None when the controller never faulted
        """
    @property
    def faulted(self) -> bool:
        """
        the controller reported ControllerStatus.FAULT on some step (it then outputs zero torque, latched): the run went on without control, its metrics describe that
        """
    @property
    def iteration_bound(self) -> numpy.ndarray:
        """
        the solver's a-priori bound on iterations per step (fast gradient certificate; -1: none) (stored, int32)
        """
    @property
    def iterations(self) -> numpy.ndarray:
        """
        optimizer iterations per step (stored, int32)
        """
    @property
    def log_every(self) -> int:
        """
        the rows are the periods k = 0, log_every, 2 log_every, ...
        """
    @property
    def min_path_speed(self) -> float:
        """
        min s' over the run (1 without a governor)
        """
    @property
    def path_rmse_tra_mm(self) -> float:
        """
        RMS distance of the true position from the reference's geometric path [mm]
        """
    @property
    def period(self) -> float:
        ...
    @property
    def q(self) -> numpy.ndarray:
        """
        measured joint angles (encoders); float64, built on access from the stored float32 error: desired - error in double
        """
    @property
    def q_d(self) -> numpy.ndarray:
        """
        desired joint angles (stored, float64)
        """
    @property
    def q_error(self) -> numpy.ndarray:
        """
        q_d - q, the measured joint tracking error (stored, float32)
        """
    @property
    def q_true(self) -> numpy.ndarray:
        """
        true joint angles; float64, built on access from the stored float32 error: desired - error in double
        """
    @property
    def q_true_error(self) -> numpy.ndarray:
        """
        q_d - q_true (stored, float32)
        """
    @property
    def qd(self) -> numpy.ndarray:
        """
        measured joint velocities [rad/s] (stored, float32)
        """
    @property
    def simulated_steps(self) -> int:
        """
        control periods simulated (steps is the number of logged rows)
        """
    @property
    def slowed_share(self) -> float:
        """
        share of periods with s' < 1 (0 without a governor)
        """
    @property
    def status(self) -> numpy.ndarray:
        """
        ControllerStatus per step (stored, int8)
        """
    @property
    def steps(self) -> int:
        ...
    @property
    def t(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        time of each row [s]: row r is the period k = r log_every, at k T_e (derived from the row index, not stored, so this is the one array that is built on access)
        """
    @property
    def tau(self) -> numpy.ndarray:
        """
        torque commanded by the controller [N m] (stored, float32)
        """
    @property
    def tau_applied(self) -> numpy.ndarray:
        """
        torque that reached the joints [N m] (stored, float32)
        """
    @property
    def time_lost_s(self) -> float:
        """
        the run's end time minus the path's duration [s] (0 without a governor; NaN when the path was not finished)
        """
    @property
    def time_scaling(self) -> dict:
        """
        the time-scaling governor's figures (docs/time_scaling.md), a dict:
          enabled: a governor ran (the rest is its figures; defaults without)
          completed: the path's end was reached within the run
          nominal_duration_s: the path's own duration [s]
          time_lost_s: the run's end time minus nominal_duration_s (NaN: not completed) [s]
          planned_duration_s: TimeScaling.planned_time() of the covered path [s]
          time_optimal_duration_s: TimeScaling.time_optimal_time() of it [s]
          min_path_speed: min s' over the run [-]
          slowed_share: share of periods with s' < 1 [-]
          saturated_share: share of periods SATURATED [-]
          holding_steps: periods HOLDING
          compute_p50_us: median wall time of advance() [us]
          compute_p99_us: 99th percentile of it [us]
          compute_max_us: max of it [us]
        """
    @property
    def trip_time(self) -> typing.Any:
        """
        time of the sample that tripped [s]; None when the run did not trip
        """
    @property
    def tripped(self) -> bool:
        """
        the following-error trip (PlantOptions.following_error_limit) stopped the run
        """
class NloptSettings:
    """
        Settings of an NLopt solve: algorithm, tolerances (0 switches one off), maxeval, maxtime [s].
      
    """
    __hash__: typing.ClassVar[None] = None
    field_names: typing.ClassVar[tuple] = ('algorithm', 'xtol_rel', 'xtol_abs', 'ftol_rel', 'ftol_abs', 'maxeval', 'maxtime', 'initial_step', 'constraint_tolerance', 'scale_cost')
    @staticmethod
    def read(table: typing.Any, where: str = '') -> dict:
        """
        The settings a table (flat keywords, dotted C++ paths, sub-tables of the nested structs) sets, by flat keyword; ValueError naming the key.
        """
    @staticmethod
    def schema() -> list:
        """
        Every leaf setting: keyword (flat), path (C++), name, type, doc, allow_inf, default, choices.
        """
    def __copy__(self) -> NloptSettings:
        ...
    def __deepcopy__(self, memo: typing.Any) -> NloptSettings:
        ...
    def __eq__(self, arg0: typing.Any) -> typing.Any:
        ...
    def __getstate__(self) -> dict:
        ...
    def __init__(self, **kwargs) -> None:
        """
        Defaults with the given settings replaced, validated (ValueError naming the setting).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: dict) -> None:
        ...
    def to_dict(self) -> dict:
        """
        The fields as a dict (arrays as numpy arrays); Type(**d) rebuilds the object.
        """
    def validation_error(self) -> str:
        """
        An empty string when valid, else why not.
        """
    @property
    def algorithm(self) -> str:
        """
        NLopt algorithm, e.g. 'LD_SLSQP', 'LD_MMA', 'LD_LBFGS', 'LN_COBYLA', 'LN_BOBYQA'
        """
    @algorithm.setter
    def algorithm(self, arg1: str) -> None:
        ...
    @property
    def constraint_tolerance(self) -> float:
        """
        tolerance on inequality (rate) constraints
        """
    @constraint_tolerance.setter
    def constraint_tolerance(self, arg1: float | int) -> None:
        ...
    @property
    def ftol_abs(self) -> float:
        """
        absolute tolerance on the scaled cost (0: off)
        """
    @ftol_abs.setter
    def ftol_abs(self, arg1: float | int) -> None:
        ...
    @property
    def ftol_rel(self) -> float:
        """
        relative tolerance on the cost (0: off) [-]
        """
    @ftol_rel.setter
    def ftol_rel(self, arg1: float | int) -> None:
        ...
    @property
    def initial_step(self) -> float:
        """
        first step of derivative-free algorithms (0: NLopt's default)
        """
    @initial_step.setter
    def initial_step(self, arg1: float | int) -> None:
        ...
    @property
    def maxeval(self) -> int:
        """
        cost evaluations per solve (0: no cap)
        """
    @maxeval.setter
    def maxeval(self, arg1: int) -> None:
        ...
    @property
    def maxtime(self) -> float:
        """
        wall-time budget per solve [s] (0: none)
        """
    @maxtime.setter
    def maxtime(self, arg1: float | int) -> None:
        ...
    @property
    def scale_cost(self) -> bool:
        """
        minimize J / L (unit curvature) instead of J
        """
    @scale_cost.setter
    def scale_cost(self, arg1: bool) -> None:
        ...
    @property
    def xtol_abs(self) -> float:
        """
        absolute tolerance on the decision, in its normalized units (0: off)
        """
    @xtol_abs.setter
    def xtol_abs(self, arg1: float | int) -> None:
        ...
    @property
    def xtol_rel(self) -> float:
        """
        relative tolerance on the decision (0: off) [-]
        """
    @xtol_rel.setter
    def xtol_rel(self, arg1: float | int) -> None:
        ...
class TorqueSequenceSettings:
    """
    The decision of the classical NMPC beyond the cost: T_e, Γ_max, rate limit, δ.
    """
    __hash__: typing.ClassVar[None] = None
    field_names: typing.ClassVar[tuple] = ('torque_limit', 'rate_limit', 'move_scale')
    @staticmethod
    def read(table: typing.Any, where: str = '') -> dict:
        """
        The settings a table (flat keywords, dotted C++ paths, sub-tables of the nested structs) sets, by flat keyword; ValueError naming the key.
        """
    @staticmethod
    def schema() -> list:
        """
        Every leaf setting: keyword (flat), path (C++), name, type, doc, allow_inf, default, choices.
        """
    def __copy__(self) -> TorqueSequenceSettings:
        ...
    def __deepcopy__(self, memo: typing.Any) -> TorqueSequenceSettings:
        ...
    def __eq__(self, arg0: typing.Any) -> typing.Any:
        ...
    def __getstate__(self) -> dict:
        ...
    def __init__(self, **kwargs) -> None:
        """
        Defaults with the given settings replaced, validated (ValueError naming the setting).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: dict) -> None:
        ...
    def to_dict(self) -> dict:
        """
        The fields as a dict (arrays as numpy arrays); Type(**d) rebuilds the object.
        """
    def validation_error(self) -> str:
        """
        An empty string when valid, else why not.
        """
    @property
    def move_scale(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        δ of the move suppression, scalar or (4,) [N m]
        """
    @move_scale.setter
    def move_scale(self, arg1: float | int | collections.abc.Iterable[float]) -> None:
        ...
    @property
    def rate_limit(self) -> float:
        """
        |Γ(k+i) − Γ(k+i−1)| per control period [N m]; None or inf: no rate bound
        """
    @rate_limit.setter
    def rate_limit(self, arg1: float | int | None) -> None:
        ...
    @property
    def torque_limit(self) -> float:
        """
        Γ_max: box on every NMPC torque of the sequence, eq. (7) [N m]
        """
    @torque_limit.setter
    def torque_limit(self, arg1: float | int) -> None:
        ...
class NloptNmpcSettings:
    """
        Settings of NloptParameterizedNmpc (C++ NloptParameterizedNmpcSettings): those of the
        Ex-Fast NMPC-PD but the fast gradient solver's, with the NLopt settings as solver. Nested
        as in C++ and flat as keywords; field_names and schema() list them (from the field list).
      
    """
    __hash__: typing.ClassVar[None] = None
    field_names: typing.ClassVar[tuple] = ('period', 'kp', 'kd', 'torque_limit', 'max_joint_angle', 'max_joint_velocity', 'lambda_', 'q', 'delta_max', 'nmpc_torque_limit', 'horizon', 'prediction_step_periods', 'settling_time', 'pose_weight', 'terminal_weight', 'terminal_pose_weight', 'terminal_velocity_weight', 'move_weight', 'pd_in_prediction', 'reference_feedforward', 'fk_max_iterations', 'fk_tolerance', 'observer', 'observer_bandwidth_hz', 'observer_damping', 'estimate_disturbance', 'inertia_adaptation_hz', 'drive_model', 'drive_delay_periods', 'drive_torque_bandwidth_hz', 'start_from_encoders', 'compensate_delay', 'pd_uses_observer', 'structural_mode_hz', 'nmpc', 'shift_warm_start', 'algorithm', 'xtol_rel', 'xtol_abs', 'ftol_rel', 'ftol_abs', 'maxeval', 'maxtime', 'initial_step', 'constraint_tolerance', 'scale_cost')
    @staticmethod
    def read(table: typing.Any, where: str = '') -> dict:
        """
        The settings a table (flat keywords, dotted C++ paths, sub-tables of the nested structs) sets, by flat keyword; ValueError naming the key.
        """
    @staticmethod
    def schema() -> list:
        """
        Every leaf setting: keyword (flat), path (C++), name, type, doc, allow_inf, default, choices.
        """
    def __copy__(self) -> NloptNmpcSettings:
        ...
    def __deepcopy__(self, memo: typing.Any) -> NloptNmpcSettings:
        ...
    def __eq__(self, arg0: typing.Any) -> typing.Any:
        ...
    def __getstate__(self) -> dict:
        ...
    def __init__(self, **kwargs) -> None:
        """
        Defaults with the given settings replaced, validated (ValueError naming the setting).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: dict) -> None:
        ...
    def to_dict(self) -> dict:
        """
        The fields as a dict (arrays as numpy arrays); Type(**d) rebuilds the object.
        """
    def validation_error(self) -> str:
        """
        An empty string when valid, else why not.
        """
    @property
    def algorithm(self) -> str:
        """
        NLopt algorithm, e.g. 'LD_SLSQP', 'LD_MMA', 'LD_LBFGS', 'LN_COBYLA', 'LN_BOBYQA' (solver.algorithm)
        """
    @algorithm.setter
    def algorithm(self, arg1: str) -> None:
        ...
    @property
    def compensate_delay(self) -> bool:
        """
        the NMPC starts from its start state carried over the drive's delay (observer.compensate_delay)
        """
    @compensate_delay.setter
    def compensate_delay(self, arg1: bool) -> None:
        ...
    @property
    def constraint_tolerance(self) -> float:
        """
        tolerance on inequality (rate) constraints (solver.constraint_tolerance)
        """
    @constraint_tolerance.setter
    def constraint_tolerance(self, arg1: float | int) -> None:
        ...
    @property
    def cost(self) -> NmpcCostSettings:
        """
        cost and prediction
        """
    @cost.setter
    def cost(self, arg1: typing.Any) -> None:
        ...
    @property
    def delta_max(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        largest NMPC torque change per period, eq. (9), scalar or (4,) [N m] (parameterization.delta_max)
        """
    @delta_max.setter
    def delta_max(self, arg1: float | int | collections.abc.Iterable[float]) -> None:
        ...
    @property
    def drive_delay_periods(self) -> int:
        """
        the drive's delay [periods] (datasheet; realistic robot: 1) (observer.drive_delay_periods)
        """
    @drive_delay_periods.setter
    def drive_delay_periods(self, arg1: int) -> None:
        ...
    @property
    def drive_model(self) -> bool:
        """
        observer predicts with the torque the drive delivers (delay and current loop) (observer.drive_model)
        """
    @drive_model.setter
    def drive_model(self, arg1: bool) -> None:
        ...
    @property
    def drive_torque_bandwidth_hz(self) -> float:
        """
        the drive's current-loop bandwidth [Hz] (datasheet; realistic robot: 1000; 0: none) (observer.drive_torque_bandwidth_hz)
        """
    @drive_torque_bandwidth_hz.setter
    def drive_torque_bandwidth_hz(self, arg1: float | int) -> None:
        ...
    @property
    def estimate_disturbance(self) -> bool:
        """
        observer estimates an acceleration offset (offset-free prediction) (observer.estimate_disturbance)
        """
    @estimate_disturbance.setter
    def estimate_disturbance(self, arg1: bool) -> None:
        ...
    @property
    def fk_max_iterations(self) -> int:
        """
        Newton cap of the forward kinematics (forward_kinematics.max_iterations)
        """
    @fk_max_iterations.setter
    def fk_max_iterations(self, arg1: int) -> None:
        ...
    @property
    def fk_tolerance(self) -> float:
        """
        forward kinematics tolerance [rad] (forward_kinematics.tolerance)
        """
    @fk_tolerance.setter
    def fk_tolerance(self, arg1: float | int) -> None:
        ...
    @property
    def forward_kinematics(self) -> ForwardKinematicsSettings:
        """
        measured pose from q
        """
    @forward_kinematics.setter
    def forward_kinematics(self, arg1: typing.Any) -> None:
        ...
    @property
    def ftol_abs(self) -> float:
        """
        absolute tolerance on the scaled cost (0: off) (solver.ftol_abs)
        """
    @ftol_abs.setter
    def ftol_abs(self, arg1: float | int) -> None:
        ...
    @property
    def ftol_rel(self) -> float:
        """
        relative tolerance on the cost (0: off) [-] (solver.ftol_rel)
        """
    @ftol_rel.setter
    def ftol_rel(self, arg1: float | int) -> None:
        ...
    @property
    def horizon(self) -> int:
        """
        N_p, prediction steps (cost.horizon)
        """
    @horizon.setter
    def horizon(self, arg1: int) -> None:
        ...
    @property
    def inertia_adaptation_hz(self) -> float:
        """
        rate of the observer's rotor-inertia estimate [Hz] (0: off) (observer.inertia_adaptation_hz)
        """
    @inertia_adaptation_hz.setter
    def inertia_adaptation_hz(self, arg1: float | int) -> None:
        ...
    @property
    def initial_step(self) -> float:
        """
        first step of derivative-free algorithms (0: NLopt's default) (solver.initial_step)
        """
    @initial_step.setter
    def initial_step(self, arg1: float | int) -> None:
        ...
    @property
    def kd(self) -> float:
        """
        derivative gain [N m s/rad] (pd.kd)
        """
    @kd.setter
    def kd(self, arg1: float | int) -> None:
        ...
    @property
    def kp(self) -> float:
        """
        proportional gain [N m/rad] (pd.kp)
        """
    @kp.setter
    def kp(self, arg1: float | int) -> None:
        ...
    @property
    def lambda_(self) -> float:
        """
        λ, decay rate of the exponential parameterization [1/s] (Table II: 180) (parameterization.lambda)
        """
    @lambda_.setter
    def lambda_(self, arg1: float | int) -> None:
        ...
    @property
    def max_joint_angle(self) -> float:
        """
        |q| beyond this is a bad measurement (fault) [rad] (pd.max_joint_angle)
        """
    @max_joint_angle.setter
    def max_joint_angle(self, arg1: float | int) -> None:
        ...
    @property
    def max_joint_velocity(self) -> float:
        """
        |qd| beyond this is a bad measurement (fault) [rad/s] (pd.max_joint_velocity)
        """
    @max_joint_velocity.setter
    def max_joint_velocity(self, arg1: float | int) -> None:
        ...
    @property
    def maxeval(self) -> int:
        """
        cost evaluations per solve (0: no cap) (solver.maxeval)
        """
    @maxeval.setter
    def maxeval(self, arg1: int) -> None:
        ...
    @property
    def maxtime(self) -> float:
        """
        wall-time budget per solve [s] (0: none) (solver.maxtime)
        """
    @maxtime.setter
    def maxtime(self, arg1: float | int) -> None:
        ...
    @property
    def move_weight(self) -> float:
        """
        move suppression, relative to the first move's curvature [-] (cost.move_weight)
        """
    @move_weight.setter
    def move_weight(self, arg1: float | int) -> None:
        ...
    @property
    def nmpc(self) -> bool:
        """
        False: no NMPC term (the ablation 'PD on the observer's velocity') (nmpc_enabled)
        """
    @nmpc.setter
    def nmpc(self, arg1: bool) -> None:
        ...
    @property
    def nmpc_enabled(self) -> bool:
        """
        False: no NMPC term (the ablation 'PD on the observer's velocity')
        """
    @nmpc_enabled.setter
    def nmpc_enabled(self, arg1: bool) -> None:
        ...
    @property
    def nmpc_torque_limit(self) -> float:
        """
        bound on the NMPC torque sequence, eq. (7) [N m] (parameterization.torque_limit)
        """
    @nmpc_torque_limit.setter
    def nmpc_torque_limit(self, arg1: float | int) -> None:
        ...
    @property
    def observer(self) -> ObserverSettings:
        """
        model-based state estimate for the prediction
        """
    @observer.setter
    def observer(self, arg1: typing.Any) -> None:
        ...
    @property
    def observer_bandwidth_hz(self) -> float:
        """
        observer error-dynamics bandwidth [Hz] (observer.bandwidth_hz)
        """
    @observer_bandwidth_hz.setter
    def observer_bandwidth_hz(self, arg1: float | int) -> None:
        ...
    @property
    def observer_damping(self) -> float:
        """
        observer damping (second-order observer only) [-] (observer.damping)
        """
    @observer_damping.setter
    def observer_damping(self, arg1: float | int) -> None:
        ...
    @property
    def parameterization(self) -> ParameterizationSettings:
        """
        exponential parameterization of the NMPC torque
        """
    @parameterization.setter
    def parameterization(self, arg1: typing.Any) -> None:
        ...
    @property
    def pd(self) -> PdSettings:
        """
        the PD term and the output limit
        """
    @pd.setter
    def pd(self, arg1: typing.Any) -> None:
        ...
    @property
    def pd_in_prediction(self) -> bool:
        """
        predict under Γ_NMPC + Γ_PD (True) or Γ_NMPC alone (cost.pd_in_prediction)
        """
    @pd_in_prediction.setter
    def pd_in_prediction(self, arg1: bool) -> None:
        ...
    @property
    def pd_uses_observer(self) -> bool:
        """
        the PD term's velocity from the observer (True) or the drive
        """
    @pd_uses_observer.setter
    def pd_uses_observer(self, arg1: bool) -> None:
        ...
    @property
    def period(self) -> float:
        """
        control period T_e [s]: of the parameterization, the prediction and the observer
        """
    @period.setter
    def period(self, arg1: float | int) -> None:
        ...
    @property
    def pose_weight(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        stage weight W on the pose error (x, y, z, alpha) [1/m², 1/rad²] (cost.pose_weight)
        """
    @pose_weight.setter
    def pose_weight(self, arg1: float | int | collections.abc.Iterable[float]) -> None:
        ...
    @property
    def prediction_step_periods(self) -> int:
        """
        prediction step h in control periods (cost.prediction_step_periods)
        """
    @prediction_step_periods.setter
    def prediction_step_periods(self, arg1: int) -> None:
        ...
    @property
    def q(self) -> int:
        """
        ratio of the second exponential's rate: 1 (Table II) or >= 2 (parameterization.q)
        """
    @q.setter
    def q(self, arg1: int) -> None:
        ...
    @property
    def reference_feedforward(self) -> bool:
        """
        add the reference's inverse-dynamics torque to Γ_NMPC + Γ_PD (prediction and output) (cost.reference_feedforward)
        """
    @reference_feedforward.setter
    def reference_feedforward(self, arg1: bool) -> None:
        ...
    @property
    def scale_cost(self) -> bool:
        """
        minimize J / L (unit curvature) instead of J (solver.scale_cost)
        """
    @scale_cost.setter
    def scale_cost(self, arg1: bool) -> None:
        ...
    @property
    def settling_time(self) -> float:
        """
        t_r of the reference filter, eq. (5) [s] (cost.settling_time)
        """
    @settling_time.setter
    def settling_time(self, arg1: float | int) -> None:
        ...
    @property
    def shift_warm_start(self) -> bool:
        """
        warm start from the last plan shifted by one period (True) or the last decision
        """
    @shift_warm_start.setter
    def shift_warm_start(self, arg1: bool) -> None:
        ...
    @property
    def solver(self) -> NloptSettings:
        """
        the NLopt solve
        """
    @solver.setter
    def solver(self, arg1: typing.Any) -> None:
        ...
    @property
    def start_from_encoders(self) -> bool:
        """
        the NMPC starts from the encoders' pose, not the observer's (observer.start_from_encoders)
        """
    @start_from_encoders.setter
    def start_from_encoders(self, arg1: bool) -> None:
        ...
    @property
    def structural_mode_hz(self) -> float:
        """
        the arm chains' first structural mode [Hz] (datasheet or tap test): the motors track the reference shifted by the deflection it needs; 0: rigid
        """
    @structural_mode_hz.setter
    def structural_mode_hz(self, arg1: float | int) -> None:
        ...
    @property
    def terminal_pose_weight(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        terminal weight W_p on the pose (cost.terminal_pose_weight)
        """
    @terminal_pose_weight.setter
    def terminal_pose_weight(self, arg1: float | int | collections.abc.Iterable[float]) -> None:
        ...
    @property
    def terminal_velocity_weight(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        terminal weight W_v on the velocity [s²/m², s²/rad²] (cost.terminal_velocity_weight)
        """
    @terminal_velocity_weight.setter
    def terminal_velocity_weight(self, arg1: float | int | collections.abc.Iterable[float]) -> None:
        ...
    @property
    def terminal_weight(self) -> float:
        """
        λ_J, weight of the terminal term [-] (cost.terminal_weight)
        """
    @terminal_weight.setter
    def terminal_weight(self, arg1: float | int) -> None:
        ...
    @property
    def torque_limit(self) -> float:
        """
        saturation of the output torque [N m] (pd.torque_limit)
        """
    @torque_limit.setter
    def torque_limit(self, arg1: float | int) -> None:
        ...
    @property
    def xtol_abs(self) -> float:
        """
        absolute tolerance on the decision, in its normalized units (0: off) (solver.xtol_abs)
        """
    @xtol_abs.setter
    def xtol_abs(self, arg1: float | int) -> None:
        ...
    @property
    def xtol_rel(self) -> float:
        """
        relative tolerance on the decision (0: off) [-] (solver.xtol_rel)
        """
    @xtol_rel.setter
    def xtol_rel(self, arg1: float | int) -> None:
        ...
class NloptParameterizedNmpc(Controller):
    """
        The exponentially parameterized NMPC-PD of the Ex-Fast NMPC-PD (same problem, cost, exact
        gradients and warm start) solved by NLopt: the paper's slower alternative.
    
        NloptParameterizedNmpc(settings=None, params=None, **settings), e.g.
        NloptParameterizedNmpc(algorithm="LN_BOBYQA", horizon=5, xtol_rel=1e-8).
        An unknown algorithm raises ValueError listing the valid ones (nlopt_algorithms()).
      
    """
    def __init__(self, settings: typing.Any = None, params: typing.Any = None, **kwargs) -> None:
        ...
    @property
    def algorithm(self) -> str:
        ...
    @property
    def decision(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        the decision p (and s for q >= 2) of the last step
        """
    @property
    def estimated_pose(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        the observer's pose estimate of the last step
        """
    @property
    def estimated_velocity(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        the observer's velocity estimate of the last step
        """
    @property
    def last_nlopt_code(self) -> int:
        """
        NLopt's nlopt_result of the last solve (negative: an NLopt failure)
        """
    @property
    def nmpc_torque(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Γ_NMPC of the last step [N m]
        """
    @property
    def pd_torque(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Γ_PD of the last step [N m]
        """
    @property
    def settings(self) -> NloptNmpcSettings:
        ...
class ClassicalNmpcSettings:
    """
        Settings of ClassicalNmpc: the PD term, the torque sequence, the cost, forward kinematics,
        the observer and the NLopt solver. Nested as in C++ and flat as keywords; field_names and
        schema() list them (from the field list).
      
    """
    __hash__: typing.ClassVar[None] = None
    field_names: typing.ClassVar[tuple] = ('period', 'kp', 'kd', 'torque_limit', 'max_joint_angle', 'max_joint_velocity', 'pd_term', 'horizon', 'prediction_step_periods', 'settling_time', 'pose_weight', 'terminal_weight', 'terminal_pose_weight', 'terminal_velocity_weight', 'move_weight', 'pd_in_prediction', 'reference_feedforward', 'nmpc_torque_limit', 'rate_limit', 'move_scale', 'fk_max_iterations', 'fk_tolerance', 'observer', 'observer_bandwidth_hz', 'observer_damping', 'estimate_disturbance', 'inertia_adaptation_hz', 'drive_model', 'drive_delay_periods', 'drive_torque_bandwidth_hz', 'start_from_encoders', 'compensate_delay', 'pd_uses_observer', 'structural_mode_hz', 'algorithm', 'xtol_rel', 'xtol_abs', 'ftol_rel', 'ftol_abs', 'maxeval', 'maxtime', 'initial_step', 'constraint_tolerance', 'scale_cost')
    @staticmethod
    def read(table: typing.Any, where: str = '') -> dict:
        """
        The settings a table (flat keywords, dotted C++ paths, sub-tables of the nested structs) sets, by flat keyword; ValueError naming the key.
        """
    @staticmethod
    def schema() -> list:
        """
        Every leaf setting: keyword (flat), path (C++), name, type, doc, allow_inf, default, choices.
        """
    def __copy__(self) -> ClassicalNmpcSettings:
        ...
    def __deepcopy__(self, memo: typing.Any) -> ClassicalNmpcSettings:
        ...
    def __eq__(self, arg0: typing.Any) -> typing.Any:
        ...
    def __getstate__(self) -> dict:
        ...
    def __init__(self, **kwargs) -> None:
        """
        Defaults with the given settings replaced, validated (ValueError naming the setting).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: dict) -> None:
        ...
    def to_dict(self) -> dict:
        """
        The fields as a dict (arrays as numpy arrays); Type(**d) rebuilds the object.
        """
    def validation_error(self) -> str:
        """
        An empty string when valid, else why not.
        """
    @property
    def algorithm(self) -> str:
        """
        NLopt algorithm, e.g. 'LD_SLSQP', 'LD_MMA', 'LD_LBFGS', 'LN_COBYLA', 'LN_BOBYQA' (solver.algorithm)
        """
    @algorithm.setter
    def algorithm(self, arg1: str) -> None:
        ...
    @property
    def compensate_delay(self) -> bool:
        """
        the NMPC starts from its start state carried over the drive's delay (observer.compensate_delay)
        """
    @compensate_delay.setter
    def compensate_delay(self, arg1: bool) -> None:
        ...
    @property
    def constraint_tolerance(self) -> float:
        """
        tolerance on inequality (rate) constraints (solver.constraint_tolerance)
        """
    @constraint_tolerance.setter
    def constraint_tolerance(self, arg1: float | int) -> None:
        ...
    @property
    def cost(self) -> NmpcCostSettings:
        """
        cost and prediction
        """
    @cost.setter
    def cost(self, arg1: typing.Any) -> None:
        ...
    @property
    def drive_delay_periods(self) -> int:
        """
        the drive's delay [periods] (datasheet; realistic robot: 1) (observer.drive_delay_periods)
        """
    @drive_delay_periods.setter
    def drive_delay_periods(self, arg1: int) -> None:
        ...
    @property
    def drive_model(self) -> bool:
        """
        observer predicts with the torque the drive delivers (delay and current loop) (observer.drive_model)
        """
    @drive_model.setter
    def drive_model(self, arg1: bool) -> None:
        ...
    @property
    def drive_torque_bandwidth_hz(self) -> float:
        """
        the drive's current-loop bandwidth [Hz] (datasheet; realistic robot: 1000; 0: none) (observer.drive_torque_bandwidth_hz)
        """
    @drive_torque_bandwidth_hz.setter
    def drive_torque_bandwidth_hz(self, arg1: float | int) -> None:
        ...
    @property
    def estimate_disturbance(self) -> bool:
        """
        observer estimates an acceleration offset (offset-free prediction) (observer.estimate_disturbance)
        """
    @estimate_disturbance.setter
    def estimate_disturbance(self, arg1: bool) -> None:
        ...
    @property
    def fk_max_iterations(self) -> int:
        """
        Newton cap of the forward kinematics (forward_kinematics.max_iterations)
        """
    @fk_max_iterations.setter
    def fk_max_iterations(self, arg1: int) -> None:
        ...
    @property
    def fk_tolerance(self) -> float:
        """
        forward kinematics tolerance [rad] (forward_kinematics.tolerance)
        """
    @fk_tolerance.setter
    def fk_tolerance(self, arg1: float | int) -> None:
        ...
    @property
    def forward_kinematics(self) -> ForwardKinematicsSettings:
        """
        measured pose from q
        """
    @forward_kinematics.setter
    def forward_kinematics(self, arg1: typing.Any) -> None:
        ...
    @property
    def ftol_abs(self) -> float:
        """
        absolute tolerance on the scaled cost (0: off) (solver.ftol_abs)
        """
    @ftol_abs.setter
    def ftol_abs(self, arg1: float | int) -> None:
        ...
    @property
    def ftol_rel(self) -> float:
        """
        relative tolerance on the cost (0: off) [-] (solver.ftol_rel)
        """
    @ftol_rel.setter
    def ftol_rel(self, arg1: float | int) -> None:
        ...
    @property
    def horizon(self) -> int:
        """
        N_p, prediction steps (cost.horizon)
        """
    @horizon.setter
    def horizon(self, arg1: int) -> None:
        ...
    @property
    def inertia_adaptation_hz(self) -> float:
        """
        rate of the observer's rotor-inertia estimate [Hz] (0: off) (observer.inertia_adaptation_hz)
        """
    @inertia_adaptation_hz.setter
    def inertia_adaptation_hz(self, arg1: float | int) -> None:
        ...
    @property
    def initial_step(self) -> float:
        """
        first step of derivative-free algorithms (0: NLopt's default) (solver.initial_step)
        """
    @initial_step.setter
    def initial_step(self, arg1: float | int) -> None:
        ...
    @property
    def kd(self) -> float:
        """
        derivative gain [N m s/rad] (pd.kd)
        """
    @kd.setter
    def kd(self, arg1: float | int) -> None:
        ...
    @property
    def kp(self) -> float:
        """
        proportional gain [N m/rad] (pd.kp)
        """
    @kp.setter
    def kp(self, arg1: float | int) -> None:
        ...
    @property
    def max_joint_angle(self) -> float:
        """
        |q| beyond this is a bad measurement (fault) [rad] (pd.max_joint_angle)
        """
    @max_joint_angle.setter
    def max_joint_angle(self, arg1: float | int) -> None:
        ...
    @property
    def max_joint_velocity(self) -> float:
        """
        |qd| beyond this is a bad measurement (fault) [rad/s] (pd.max_joint_velocity)
        """
    @max_joint_velocity.setter
    def max_joint_velocity(self, arg1: float | int) -> None:
        ...
    @property
    def maxeval(self) -> int:
        """
        cost evaluations per solve (0: no cap) (solver.maxeval)
        """
    @maxeval.setter
    def maxeval(self, arg1: int) -> None:
        ...
    @property
    def maxtime(self) -> float:
        """
        wall-time budget per solve [s] (0: none) (solver.maxtime)
        """
    @maxtime.setter
    def maxtime(self, arg1: float | int) -> None:
        ...
    @property
    def move_scale(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        δ of the move suppression, scalar or (4,) [N m] (sequence.move_scale)
        """
    @move_scale.setter
    def move_scale(self, arg1: float | int | collections.abc.Iterable[float]) -> None:
        ...
    @property
    def move_weight(self) -> float:
        """
        move suppression, relative to the first move's curvature [-] (cost.move_weight)
        """
    @move_weight.setter
    def move_weight(self, arg1: float | int) -> None:
        ...
    @property
    def nmpc_torque_limit(self) -> float:
        """
        Γ_max: box on every NMPC torque of the sequence, eq. (7) [N m] (sequence.torque_limit)
        """
    @nmpc_torque_limit.setter
    def nmpc_torque_limit(self, arg1: float | int) -> None:
        ...
    @property
    def observer(self) -> ObserverSettings:
        """
        model-based state estimate for the prediction
        """
    @observer.setter
    def observer(self, arg1: typing.Any) -> None:
        ...
    @property
    def observer_bandwidth_hz(self) -> float:
        """
        observer error-dynamics bandwidth [Hz] (observer.bandwidth_hz)
        """
    @observer_bandwidth_hz.setter
    def observer_bandwidth_hz(self, arg1: float | int) -> None:
        ...
    @property
    def observer_damping(self) -> float:
        """
        observer damping (second-order observer only) [-] (observer.damping)
        """
    @observer_damping.setter
    def observer_damping(self, arg1: float | int) -> None:
        ...
    @property
    def pd(self) -> PdSettings:
        """
        the PD term and the output limit
        """
    @pd.setter
    def pd(self, arg1: typing.Any) -> None:
        ...
    @property
    def pd_in_prediction(self) -> bool:
        """
        predict under Γ_NMPC + Γ_PD (True) or Γ_NMPC alone (cost.pd_in_prediction)
        """
    @pd_in_prediction.setter
    def pd_in_prediction(self, arg1: bool) -> None:
        ...
    @property
    def pd_term(self) -> bool:
        """
        add the PD term (eq. 13); False needs pd_in_prediction=False
        """
    @pd_term.setter
    def pd_term(self, arg1: bool) -> None:
        ...
    @property
    def pd_uses_observer(self) -> bool:
        """
        the PD term's velocity from the observer (True) or the drive
        """
    @pd_uses_observer.setter
    def pd_uses_observer(self, arg1: bool) -> None:
        ...
    @property
    def period(self) -> float:
        """
        control period T_e [s]: of the torque sequence, the prediction and the observer
        """
    @period.setter
    def period(self, arg1: float | int) -> None:
        ...
    @property
    def pose_weight(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        stage weight W on the pose error (x, y, z, alpha) [1/m², 1/rad²] (cost.pose_weight)
        """
    @pose_weight.setter
    def pose_weight(self, arg1: float | int | collections.abc.Iterable[float]) -> None:
        ...
    @property
    def prediction_step_periods(self) -> int:
        """
        prediction step h in control periods (cost.prediction_step_periods)
        """
    @prediction_step_periods.setter
    def prediction_step_periods(self, arg1: int) -> None:
        ...
    @property
    def rate_limit(self) -> float:
        """
        |Γ(k+i) − Γ(k+i−1)| per control period [N m]; None or inf: no rate bound (sequence.rate_limit)
        """
    @rate_limit.setter
    def rate_limit(self, arg1: float | int | None) -> None:
        ...
    @property
    def reference_feedforward(self) -> bool:
        """
        add the reference's inverse-dynamics torque to Γ_NMPC + Γ_PD (prediction and output) (cost.reference_feedforward)
        """
    @reference_feedforward.setter
    def reference_feedforward(self, arg1: bool) -> None:
        ...
    @property
    def scale_cost(self) -> bool:
        """
        minimize J / L (unit curvature) instead of J (solver.scale_cost)
        """
    @scale_cost.setter
    def scale_cost(self, arg1: bool) -> None:
        ...
    @property
    def sequence(self) -> TorqueSequenceSettings:
        """
        the torque sequence: Γ_max, rate limit, move scale
        """
    @sequence.setter
    def sequence(self, arg1: typing.Any) -> None:
        ...
    @property
    def settling_time(self) -> float:
        """
        t_r of the reference filter, eq. (5) [s] (cost.settling_time)
        """
    @settling_time.setter
    def settling_time(self, arg1: float | int) -> None:
        ...
    @property
    def solver(self) -> NloptSettings:
        """
        the NLopt solve
        """
    @solver.setter
    def solver(self, arg1: typing.Any) -> None:
        ...
    @property
    def start_from_encoders(self) -> bool:
        """
        the NMPC starts from the encoders' pose, not the observer's (observer.start_from_encoders)
        """
    @start_from_encoders.setter
    def start_from_encoders(self, arg1: bool) -> None:
        ...
    @property
    def structural_mode_hz(self) -> float:
        """
        the arm chains' first structural mode [Hz] (datasheet or tap test): the motors track the reference shifted by the deflection it needs; 0: rigid
        """
    @structural_mode_hz.setter
    def structural_mode_hz(self, arg1: float | int) -> None:
        ...
    @property
    def terminal_pose_weight(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        terminal weight W_p on the pose (cost.terminal_pose_weight)
        """
    @terminal_pose_weight.setter
    def terminal_pose_weight(self, arg1: float | int | collections.abc.Iterable[float]) -> None:
        ...
    @property
    def terminal_velocity_weight(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        terminal weight W_v on the velocity [s²/m², s²/rad²] (cost.terminal_velocity_weight)
        """
    @terminal_velocity_weight.setter
    def terminal_velocity_weight(self, arg1: float | int | collections.abc.Iterable[float]) -> None:
        ...
    @property
    def terminal_weight(self) -> float:
        """
        λ_J, weight of the terminal term [-] (cost.terminal_weight)
        """
    @terminal_weight.setter
    def terminal_weight(self, arg1: float | int) -> None:
        ...
    @property
    def torque_limit(self) -> float:
        """
        saturation of the output torque [N m] (pd.torque_limit)
        """
    @torque_limit.setter
    def torque_limit(self, arg1: float | int) -> None:
        ...
    @property
    def xtol_abs(self) -> float:
        """
        absolute tolerance on the decision, in its normalized units (0: off) (solver.xtol_abs)
        """
    @xtol_abs.setter
    def xtol_abs(self, arg1: float | int) -> None:
        ...
    @property
    def xtol_rel(self) -> float:
        """
        relative tolerance on the decision (0: off) [-] (solver.xtol_rel)
        """
    @xtol_rel.setter
    def xtol_rel(self, arg1: float | int) -> None:
        ...
class ClassicalNmpc(Controller):
    """
        The classical NMPC: the whole torque sequence over the horizon (4 N_p variables, in units of
        the torque bound, box [-8, 8] N m, optional rate bounds) optimized to convergence by NLopt on
        the cost of the parameterized NMPC, warm-started by shifting the last solution, plus the PD term.
    
        ClassicalNmpc(settings=None, params=None, **settings), e.g.
        ClassicalNmpc(horizon=5, algorithm="LD_SLSQP", rate_limit=0.05).
        An unknown algorithm raises ValueError listing the valid ones (nlopt_algorithms()).
      
    """
    def __init__(self, settings: typing.Any = None, params: typing.Any = None, **kwargs) -> None:
        ...
    @property
    def algorithm(self) -> str:
        ...
    @property
    def decision(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        the torque sequence of the last step, shape (N_p, 4), in units of nmpc_torque_limit
        """
    @property
    def estimated_pose(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        the observer's pose estimate of the last step
        """
    @property
    def estimated_velocity(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        the observer's velocity estimate of the last step
        """
    @property
    def last_nlopt_code(self) -> int:
        """
        NLopt's nlopt_result of the last solve (negative: an NLopt failure)
        """
    @property
    def nmpc_torque(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Γ_NMPC of the last step [N m]
        """
    @property
    def pd_torque(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Γ_PD of the last step [N m]
        """
    @property
    def settings(self) -> ClassicalNmpcSettings:
        ...
def _settings_validations() -> int:
    """
    How many settings validations the C++ constructors have run in this process (tests).
    """
def canonical_kind(name: str) -> str:
    """
    The canonical name of a kind or alias (stripped, any case); ValueError for an unknown one.
    """
def compare_solvers(horizons: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex] = [1, 5, 10, 20], algorithms: collections.abc.Sequence[str] = ['LD_SLSQP', 'LD_MMA', 'LD_LBFGS', 'LN_COBYLA', 'LN_BOBYQA'], duration_fast: typing.Any = 13.0, duration_slow: typing.Any = 0.1, cost_samples: typing.Any = 10, slow_run_budget_s: typing.Any = 60.0, min_slow_steps: typing.Any = 20, probe_steps: typing.Any = 5, run_parameterized: typing.Any = True, run_classical: typing.Any = True, exfast: typing.Any = None, nlopt: typing.Any = None, classical: typing.Any = None, plant: typing.Any = None, params: typing.Any = None) -> dict:
    """
        The computation-time comparison of the paper's Fig. 4, run in C++ (the GIL is released).
    
        Per horizon: the Ex-Fast NMPC-PD over duration_fast seconds of the paper's scenario (0:
        all of it; negative is a ValueError), then for every algorithm the NLopt-parameterized NMPC and the classical NMPC over
        duration_slow seconds (a shortened run from t = 0), each paired with a fresh Ex-Fast run over
        the same window just before it (speed ratios use that pair). A slow run that a probe_steps probe
        says would take more than slow_run_budget_s of wall time is shortened further (to no fewer
        than min_slow_steps steps; 'budget_limited' in its record). exfast, nlopt (tolerances; the
        algorithm is set per run), classical and plant are settings objects (None: defaults).
        Returns {'runs': [...], 'wall_time_s', ...}; every run has family, solver, horizon,
        compute_us {median, p99, max, mean}, speed ratios, status counts, tracking RMSE and the cost
        gap to a tight-tolerance reference optimum at cost_samples sampled steps.
    """
def contour_scenario(radius_x: typing.Any = 0.08, radius_y: typing.Any = 0.06, z_center: typing.Any = -0.625, z_amplitude: typing.Any = 0.02, rotation_amplitude: typing.Any = 0.5235987755982988, laps: typing.Any = 2, lap_time: typing.Any = 2.0, samples_per_lap: typing.Any = 48, params: typing.Any = None) -> SampledTrajectory:
    """
        The continuous-contour scenario (docs/scenarios.md): an ellipse (radius_x, radius_y [m])
        around the axis with z = z_center + z_amplitude sin(2 theta) and alpha =
        rotation_amplitude sin(theta), theta from 0 to 2 pi laps on the quintic rest-to-rest profile
        over laps * lap_time [s], sampled at samples_per_lap points a lap and passed through
        Trajectory.from_samples (rest ends).
    """
def controller_kind_aliases() -> dict:
    """
    The other spellings of the kinds: {alias: canonical name}.
    """
def controller_kinds() -> list:
    """
    Every controller kind of the one registry (veloce/settings/controller_kinds.hpp), 'none' (the harness's baseline) first: name, label, class_name, settings_class, description, fixed_settings.
    """
def loop_state_timing(scenarios: collections.abc.Sequence[str] = ['paper', 'fast_pick_and_place', 'realistic'], horizons: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex] = [1, 5, 10, 20], duration: typing.Any = 2.0, replays: typing.Any = 1) -> list:
    """
        Per-step time of the default Ex-Fast NMPC-PD on its own closed loop's states (the GIL is released).
    
        For every scenario ('paper': the paper scenario, default plant; 'fast_pick_and_place':
        pick_and_place with 0.25 s moves, default plant; 'realistic': the paper scenario on
        PlantOptions.realistic(0)) and every horizon N_p: the first `duration` seconds of the closed
        loop are recorded (what the controller was given, and its StepInfo.compute_us), then a
        controller of the same settings, reset, replays the recording `replays` times, each step
        timed alone. Returns a list of {scenario, horizon, duration_s, tripped, replays,
        closed_loop_us, replay_us}, each *_us {count, median, p99, p99_9, max} (nearest rank) [us].
        An invalid horizon, duration (positive, finite) or replays (1 to 1000) is a ValueError.
    """
def nlopt_algorithms() -> tuple:
    """
    The NLopt algorithms the NLopt backends accept (all honour bound constraints).
    """
def paper_scenario(params: typing.Any = None) -> Trajectory:
    """
    The paper's scenario (docs/model.md section 7): S0 -> W1, then W1 -> ... -> W6 -> W1 twice; 13 motions of 0.5 s each followed by 0.5 s of dwell (13 s).
    """
def paper_scenario_waypoints() -> numpy.typing.NDArray[numpy.float64]:
    """
    The scenario's waypoints, shape (14, 4).
    """
def parse_assignments(text: str, where: str = '') -> dict:
    """
    'name=value,...' -> {name: value} (a name given twice: its last value); ValueError naming the piece.
    """
def parse_value(text: str) -> typing.Any:
    """
    A value of the spec language: TOML syntax (1, 2.5, true, [1, 2], 'text'), else the text.
    """
def peak_acceleration_g(trajectory: Reference, step: typing.Any = 0.0001) -> float:
    """
    The peak Cartesian acceleration |(xdd, ydd, zdd)| of a trajectory in g (9.80665 m/s^2), sampled every `step` seconds.
    """
def pick_and_place(move_time: typing.Any, width: typing.Any = 0.2, height: typing.Any = 0.05, z: typing.Any = -0.65, rotation: typing.Any = 0.5235987755982988, cycles: typing.Any = 3, dwell: typing.Any = 0.05, params: typing.Any = None) -> Trajectory:
    """
        Pick-and-place cycles (docs/scenarios.md): from rest at (-width/2, 0, z, 0), up by height,
        across to (width/2, 0, z + height) while the tool turns by rotation [rad], down; then back;
        `cycles` times. Each of the 6 moves of a cycle lasts move_time [s] (the speed knob) and is
        followed by `dwell` [s]. Defaults: 0.2 m across, 0.05 m up, z = -0.65 m, 30 deg, 3 cycles,
        0.05 s dwell. ValueError for a bad value or an unreachable pose.
    """
def read_plant(table: typing.Any, where: str = '[plant]') -> dict:
    """
    A [plant] table read (veloce/settings/plant_preset.hpp): ideal, realistic, label, options (the PlantOptions fields it sets, seed among them), robot (VeloceParams fields), robot_error; ValueError 'where: key: why'.
    """
def simulate(controller: Controller, trajectory: Reference, plant: typing.Any = None, duration: typing.Any = None, log_every: typing.Any = 1, *, saturation_torque: typing.Any = None, motor_constant: typing.Any = 4.0, time_scaling: typing.Any = None) -> SimResult:
    """
    Runs the closed loop in C++: the plant (the default Plant() when None) is reset at rest at the trajectory's start, the controller is reset, and the run lasts `duration` seconds (the trajectory's duration when None). The log keeps every `log_every`-th control period (memory: 193 B per kept row: X_d, q_d float64; the tracking errors, qd, tau, tau_applied, compute_us and cost float32; X, X_true, q, q_true and t are built on access); SimResult.metrics() covers every period. saturation_torque [N m] (None: the controller's settings.torque_limit) and motor_constant k_m [N m/sqrt(W)] set how metrics() counts saturation and copper loss. time_scaling puts the governor (docs/time_scaling.md) between the trajectory and the controller: None or False: none; True: the defaults with the controller's settings.torque_limit; a dict: those TimeScalingSettings, torque_limit the controller's unless given; a TimeScalingSettings: as it is. The run then covers `duration` of the trajectory's own time, plus the time the governor loses (SimResult.time_scaling).
    """
def split_assignments(text: str) -> list[str]:
    """
    'a=1,b=[1,2]' -> ['a=1', 'b=[1,2]']: split on the commas outside brackets and quotes.
    """
__version__: str = '0.1.0'
Params = VeloceParams
ExFastNmpcPdSettings = ExFastSettings
NloptParameterizedNmpcSettings = NloptNmpcSettings
