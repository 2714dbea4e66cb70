#pragma once
//! The plant simulator: the "real robot" of every experiment (docs/model.md §4).
//!
//! The full model plus what a controller's model lacks, each effect a parameter:
//! RK4 substeps inside the control period, actuator saturation, quantizing encoders with
//! backward-difference velocity and an optional low-pass filter, Coulomb, viscous and
//! Stribeck actuator friction, a payload, a one-period computation delay, and the effects
//! of a real robot (docs/model.md §6): the model error of an identified robot, a current
//! loop of finite bandwidth, cogging and torque ripple, and the first structural mode of
//! each arm chain. Deterministic: the random draws come from PlantOptions::seed.
//! PlantOptions::ideal() switches every effect off and reproduces the model exactly;
//! PlantOptions::realistic(seed) switches them all on.

#include <cstdint>
#include <limits>
#include <string>

#include <veloce/model.hpp>
#include <veloce/params.hpp>
#include <veloce/status.hpp>
#include <veloce/types.hpp>
#include <veloce/field_list.hpp>

namespace veloce {

//! How the simulated drive reports joint velocity.
enum class VelocityMeasurement {
  kExact,               //!< the true q̇ (ideal sensor)
  kBackwardDifference,  //!< (q_meas(k) - q_meas(k-1)) / T_e, as a drive without tachometer does
};

//! Options of the plant simulator. The default is the project's reference robot
//! (docs/model.md): encoders, velocity by difference, friction, motor saturation.
struct PlantOptions {
  double period = kDefaultPeriod;       //!< control period T_e [s]
  int substeps = 4;                     //!< RK4 steps per period [-]
  double torque_limit = 127.0;          //!< motor peak torque, symmetric [N m]; inf: none
  int encoder_counts_per_rev = 20000;   //!< 5000 pulses/rev x4 quadrature; 0: exact position
  VelocityMeasurement velocity = VelocityMeasurement::kBackwardDifference;
  double velocity_filter_hz = 100.0;    //!< first-order low pass on measured q̇ [Hz]; 0: off
  Vec4 coulomb_friction = Vec4::Constant(0.02);   //!< [N m]
  Vec4 viscous_friction = Vec4::Constant(0.005);  //!< [N m s/rad]
  double friction_smoothing = 1e-3;     //!< q̇ scale of the tanh Coulomb model [rad/s]
  double payload_mass = 0.0;            //!< extra mass on the plate the controller may not know [kg]
  bool one_period_delay = false;        //!< apply each torque one period late

  // --- The realistic robot (docs/model.md §6); every default is off. ---
  std::uint64_t seed = 0;               //!< seed of the true robot's draws (model error, ripple phases)
  double mass_tolerance = 0.0;          //!< true masses uniform in nominal (1 ± tol) [-]
  double inertia_tolerance = 0.0;       //!< true inertias uniform in nominal (1 ± tol) [-]
  double length_tolerance = 0.0;        //!< true lengths uniform in nominal ± tol [m]
  double torque_bandwidth_hz = 0.0;     //!< current loop as a first-order lag of this bandwidth [Hz]; 0: off
  double cogging_torque = 0.0;          //!< amplitude of the current-independent cogging torque [N m]
  int cogging_periods_per_rev = 528;    //!< cogging periods per motor revolution [-]
  double torque_ripple = 0.0;           //!< relative amplitude of the current-proportional ripple [-]
  int torque_ripple_periods_per_rev = 132; //!< ripple periods per motor revolution [-]
  Vec4 stribeck_friction = Vec4::Zero();   //!< static minus Coulomb friction F_s - F_c [N m]; 0: none
  double stribeck_velocity = 0.01;      //!< q̇ scale of the Stribeck decay exp(-(q̇/v_s)^2) [rad/s]
  double structural_mode_hz = 0.0;      //!< first structural mode of the nominal robot at home [Hz]; 0: rigid
  double structural_damping = 0.0;      //!< damping ratio of that mode [-]
  //! Following-error trip of the drives, |q_d - q_measured| per joint [rad]; inf or 0: off.
  //! The plant does not see q_d: simulate() checks it every period.
  double following_error_limit = std::numeric_limits<double>::infinity();

  //! Every effect off: the plant integrates the model exactly as the controller sees it.
  static PlantOptions ideal();

  //! The default robot with every effect of a real one on, at the values of docs/model.md §6,
  //! the true robot drawn from seed, and the one-period delay on.
  static PlantOptions realistic(std::uint64_t seed = 0);

  //! True when following_error_limit is finite and positive.
  bool trips() const noexcept {
    return following_error_limit > 0.0 && following_error_limit < std::numeric_limits<double>::infinity();
  }

  //! Empty when valid, otherwise a message naming the field.
  std::string validation_error() const;
};

//! The spellings of VelocityMeasurement (field_list.hpp).
constexpr std::array<EnumName<VelocityMeasurement>, 2> enum_names(VelocityMeasurement) {
  return {{{"exact", VelocityMeasurement::kExact}, {"backward_difference", VelocityMeasurement::kBackwardDifference}}};
}

//! The field list of PlantOptions (field_list.hpp).
template <class S, class V, field_list_for<S, PlantOptions> = 0>
void visit_fields(S& s, V&& v) {
  v("period", s.period, field_doc("control period T_e [s]"));
  v("substeps", s.substeps, field_doc("RK4 steps per period, in [1, 1000]"));
  v("torque_limit", s.torque_limit,
    field_doc("motor torque limit, symmetric [N m]; inf or None: none").allow_infinity());
  v("encoder_counts_per_rev", s.encoder_counts_per_rev,
    field_doc("encoder counts per revolution (5000 pulses x4 quadrature); 0: exact position"));
  v("velocity", s.velocity, field_doc("'backward_difference' (from the encoder, as the drive does) or 'exact'"));
  v("velocity_filter_hz", s.velocity_filter_hz,
    field_doc("cut-off of the first-order low pass on the measured velocity [Hz]; 0: off"));
  v("coulomb_friction", s.coulomb_friction, field_doc("Coulomb friction per joint, scalar or (4,) [N m]"));
  v("viscous_friction", s.viscous_friction, field_doc("viscous friction per joint, scalar or (4,) [N m s/rad]"));
  v("friction_smoothing", s.friction_smoothing, field_doc("qd scale of the tanh Coulomb model [rad/s]"));
  v("payload_mass", s.payload_mass,
    field_doc("extra mass on the lower plate part that a controller's model may not know [kg]"));
  v("one_period_delay", s.one_period_delay, field_doc("apply each torque one period late"));
  v("seed", s.seed, field_doc("seed of the true robot's draws (model error, ripple phases), in [0, 2**64)"));
  v("mass_tolerance", s.mass_tolerance, field_doc("true masses drawn uniformly in nominal * (1 +- tol) [-]"));
  v("inertia_tolerance", s.inertia_tolerance, field_doc("true inertias drawn uniformly in nominal * (1 +- tol) [-]"));
  v("length_tolerance", s.length_tolerance, field_doc("true lengths drawn uniformly in nominal +- tol [m]"));
  v("torque_bandwidth_hz", s.torque_bandwidth_hz,
    field_doc("current loop as a first-order lag of this bandwidth [Hz]; 0: off"));
  v("cogging_torque", s.cogging_torque, field_doc("amplitude of the current-independent cogging torque [N m]"));
  v("cogging_periods_per_rev", s.cogging_periods_per_rev, field_doc("cogging periods per motor revolution [-]"));
  v("torque_ripple", s.torque_ripple, field_doc("relative amplitude of the current-proportional ripple [-]"));
  v("torque_ripple_periods_per_rev", s.torque_ripple_periods_per_rev,
    field_doc("torque ripple periods per motor revolution [-]"));
  v("stribeck_friction", s.stribeck_friction,
    field_doc("static minus Coulomb friction F_s - F_c per joint, scalar or (4,) [N m]; 0: none"));
  v("stribeck_velocity", s.stribeck_velocity, field_doc("qd scale of the Stribeck decay exp(-(qd/v_s)^2) [rad/s]"));
  v("structural_mode_hz", s.structural_mode_hz,
    field_doc("first structural mode of the nominal robot at home (rotor-arm compliance) [Hz]; 0: rigid"));
  v("structural_damping", s.structural_damping, field_doc("damping ratio of that mode [-]"));
  v("following_error_limit", s.following_error_limit,
    field_doc("following-error trip of simulate(): |q_d - q| per joint [rad]; inf, None or 0: off").allow_infinity());
}

//! Result of one plant step.
struct PlantStepInfo {
  ModelStatus status = ModelStatus::kOk;  //!< not kOk: the state is kept at its last good value
  Vec4 applied_torque = Vec4::Zero();     //!< command after delay and saturation: the current loop's input [N m]
  Vec4 motor_torque = Vec4::Zero();       //!< electromagnetic torque at the end of the period (lag, ripple) [N m]
};

//! The true robot's parameters: nominal with masses, inertias and lengths drawn uniformly
//! within the options' tolerances from options.seed (docs/model.md §6). Portable: mt19937_64
//! bits mapped to [0, 1) here, not by a standard-library distribution. Throws
//! InvalidArgument when the options are invalid or the drawn robot cannot be built.
Params true_robot_params(const Params& nominal, const PlantOptions& options);

//! The simulated robot. Construction and reset validate and may throw; step() does not.
class Plant {
 public:
  //! Throws InvalidArgument on invalid params or options.
  explicit Plant(const Params& params = Params{}, const PlantOptions& options = PlantOptions{});

  //! Puts the plate at rest or in motion at (X, Ẋ); throws InvalidArgument when X is
  //! unreachable or singular, or an input is not finite.
  void reset(const Vec4& X, const Vec4& Xd = Vec4::Zero());

  //! Advances one control period under the commanded torque. Allocation-free, noexcept.
  PlantStepInfo step(const Vec4& torque_command) noexcept;

  //! Actuator friction at these velocities: Coulomb, Stribeck and viscous [N m].
  Vec4 friction_torque(const Vec4& velocity) const noexcept;

  double time() const noexcept { return time_; }                  //!< [s]
  const Vec4& pose() const noexcept { return X_; }                //!< true X
  const Vec4& pose_velocity() const noexcept { return Xd_; }      //!< true Ẋ
  const Vec4& joint_position() const noexcept { return q_; }      //!< true q
  const Vec4& joint_velocity() const noexcept { return qd_; }     //!< true q̇
  const Vec4& measured_position() const noexcept { return q_meas_; }   //!< encoder q
  const Vec4& measured_velocity() const noexcept { return qd_meas_; }  //!< drive's q̇ estimate
  //! Motor rotor angle θ, which the encoder measures; q when the chain is rigid [rad].
  const Vec4& motor_position() const noexcept { return theta_; }
  const Vec4& motor_velocity() const noexcept { return thetad_; }  //!< θ̇ [rad/s]
  //! Electromagnetic torque at the end of the last period (after the lag, with ripple) [N m].
  const Vec4& motor_torque() const noexcept { return motor_torque_; }

  //! The true robot (drawn parameters, with payload); model().params() are its parameters.
  const Model& model() const noexcept { return model_; }
  //! The robot as identified: the constructor's params without the draw. Its kinematics turn
  //! the encoder readings into the measured pose, as the robot's own software does.
  const Model& nominal_model() const noexcept { return nominal_; }
  const PlantOptions& options() const noexcept { return options_; }
  bool compliant() const noexcept { return stiffness_ > 0.0; }  //!< structural mode on
  double joint_stiffness() const noexcept { return stiffness_; }  //!< k of each rotor-arm spring [N m/rad]
  double joint_damping() const noexcept { return damping_; }      //!< c of each rotor-arm damper [N m s/rad]

 private:
  // The integrated state: the chain (X, Ẋ) and, with the structural mode, the rotors (θ, θ̇).
  struct State {
    Vec4 X, Xd, theta, thetad;
  };
  struct Rate {
    Vec4 Xd, Xdd, thetad, thetadd;
  };
  // Time derivative under the current loop's output `current_torque` (before ripple).
  ModelStatus derivative(const State& s, const Vec4& current_torque, Rate& r) const noexcept;
  Vec4 electromagnetic_torque(const Vec4& current_torque, const Vec4& theta) const noexcept;
  ModelStatus update_joint_state() noexcept;
  void measure() noexcept;

  Model model_;
  Model nominal_;
  PlantOptions options_;
  ModelConstants load_;                 // the true constants with I_act moved to the rotor when compliant
  double time_ = 0.0;
  Vec4 X_ = Vec4::Zero(), Xd_ = Vec4::Zero();
  Vec4 q_ = Vec4::Zero(), qd_ = Vec4::Zero();
  Vec4 theta_ = Vec4::Zero(), thetad_ = Vec4::Zero();
  Vec4 q_meas_ = Vec4::Zero(), qd_meas_ = Vec4::Zero();
  Vec4 pending_torque_ = Vec4::Zero();  // for the one-period delay
  Vec4 current_torque_ = Vec4::Zero();  // state of the current-loop lag
  Vec4 motor_torque_ = Vec4::Zero();
  Vec4 cogging_phase_ = Vec4::Zero(), ripple_phase_ = Vec4::Zero();  // [rad], drawn per motor
  double encoder_step_ = 0.0;           // rad per count; 0 when exact
  double filter_alpha_ = 1.0;           // low-pass weight of the new sample
  double lag_half_ = 0.0, lag_full_ = 0.0;  // exp(-ω_b h/2), exp(-ω_b h) of the lag; 0 when off
  double stiffness_ = 0.0, damping_ = 0.0;
  double rotor_inertia_ = 0.0;          // I_act of the true robot [kg m^2]
  bool has_friction_ = false, has_ripple_ = false;
};

}  // namespace veloce
