#pragma once
//! The plant simulator: the "real robot" of every experiment (MODEL.md §4).
//!
//! The full model plus what a controller's model lacks, each effect a parameter:
//! RK4 substeps inside the control period, actuator saturation, quantizing encoders with
//! backward-difference velocity and an optional low-pass filter, Coulomb and viscous
//! actuator friction, a payload, and a one-period computation delay. Deterministic.
//! PlantOptions::ideal() switches every effect off and reproduces the model exactly.

#include <string>

#include <veloce/model.hpp>
#include <veloce/params.hpp>
#include <veloce/status.hpp>
#include <veloce/types.hpp>

namespace veloce {

//! How the simulated drive reports joint velocity.
enum class VelocityMeasurement {
  kExact,               //!< the true q̇ (ideal sensor)
  kBackwardDifference,  //!< (q_meas(k) - q_meas(k-1)) / T_e, as a drive without tachometer does
};

//! Options of the plant simulator. The default is the project's reference robot
//! (docs/model.md): encoders, velocity by difference, friction, motor saturation.
struct PlantOptions {
  double period = 1e-4;                 //!< control period T_e [s]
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

  //! Every effect off: the plant integrates the model exactly as the controller sees it.
  static PlantOptions ideal();

  //! Empty when valid, otherwise a message naming the field.
  std::string validation_error() const;
};

//! Result of one plant step.
struct PlantStepInfo {
  ModelStatus status = ModelStatus::kOk;  //!< not kOk: the state is kept at its last good value
  Vec4 applied_torque = Vec4::Zero();     //!< torque that reached the joints (delay, saturation) [N m]
};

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

  double time() const noexcept { return time_; }                  //!< [s]
  const Vec4& pose() const noexcept { return X_; }                //!< true X
  const Vec4& pose_velocity() const noexcept { return Xd_; }      //!< true Ẋ
  const Vec4& joint_position() const noexcept { return q_; }      //!< true q
  const Vec4& joint_velocity() const noexcept { return qd_; }     //!< true q̇
  const Vec4& measured_position() const noexcept { return q_meas_; }   //!< encoder q
  const Vec4& measured_velocity() const noexcept { return qd_meas_; }  //!< drive's q̇ estimate

  const Model& model() const noexcept { return model_; }  //!< the true robot (with payload)
  const PlantOptions& options() const noexcept { return options_; }

 private:
  ModelStatus derivative(const Vec4& X, const Vec4& Xd, const Vec4& torque, Vec4& Xdd) const noexcept;
  ModelStatus update_joint_state() noexcept;
  void measure() noexcept;

  Model model_;
  PlantOptions options_;
  double time_ = 0.0;
  Vec4 X_ = Vec4::Zero(), Xd_ = Vec4::Zero();
  Vec4 q_ = Vec4::Zero(), qd_ = Vec4::Zero();
  Vec4 q_meas_ = Vec4::Zero(), qd_meas_ = Vec4::Zero();
  Vec4 pending_torque_ = Vec4::Zero();  // for the one-period delay
  double encoder_step_ = 0.0;           // rad per count; 0 when exact
  double filter_alpha_ = 1.0;           // low-pass weight of the new sample
};

}  // namespace veloce
