#pragma once
//! Model-based Cartesian state observer for the Ex-Fast NMPC-PD (docs/controllers.md).
//!
//! Encoders of 20 000 counts/rev sampled at 10 kHz give a joint velocity that is either noisy
//! (backward difference: one count per period is 3.1 rad/s) or late (low-pass filtered). A
//! controller that predicts with a model can do better: it knows the torque it applies, so it
//! predicts the next state with the model and corrects the prediction with the measured pose,
//!   X̂⁻(k+1) = X̂ + T_e Ẋ̂ + ½T_e² Ẍ(X̂, Ẋ̂, Γ(k)),   Ẋ̂⁻(k+1) = Ẋ̂ + T_e Ẍ
//!   e = X_meas − X̂⁻,   X̂ = X̂⁻ + l₁ e,   Ẋ̂ = Ẋ̂⁻ + (l₂ / T_e) e
//! With estimate_disturbance (the default) the observer also estimates a constant acceleration
//! offset d that the model misses (payload, friction, parameter errors), Ẍ = Ẍ_model + d,
//! corrected by d += (l₃ / T_e²) e, with gains (l₁, l₂, l₃) = (3ωT_e, 3(ωT_e)², (ωT_e)³) that put
//! the three error poles at ω; the NMPC adds d to its prediction, which makes it offset-free.
//! Without it, (l₁, l₂) = (2ζωT_e, (ωT_e)²). The measured velocity enters only at initialization.

#include <string>

#include <veloce/types.hpp>
#include <veloce/error.hpp>
#include <veloce/field_list.hpp>

namespace veloce {

//! Settings of the observer.
struct ObserverSettings {
  bool enabled = true;          //!< false: use the raw measurement (FK of q, J_m^-1 q̇)
  double bandwidth_hz = 40.0;   //!< ω / 2π of the estimation error dynamics [Hz]
  double damping = 1.0;         //!< ζ (second-order observer only)
  bool estimate_disturbance = true;  //!< third state: constant acceleration offset d
  //! Rate γ/2π of the rotor-inertia estimate θ [Hz] (rotor_inertia_estimate.hpp); 0: off.
  //! Needs estimate_disturbance: θ learns from d.
  double inertia_adaptation_hz = 0.0;
  //! Predict with the torque that reaches the joints (drive_model.hpp): the command of
  //! drive_delay_periods ago through the current loop's lag, not the one just computed.
  bool drive_model = false;
  //! The drive's delay [periods], a datasheet value: the realistic robot's one period.
  int drive_delay_periods = 1;
  //! The current loop's bandwidth [Hz], a datasheet value: the realistic robot's 1 kHz; 0: none.
  double drive_torque_bandwidth_hz = 1000.0;
  //! The NMPC's prediction starts from the encoders' pose in place of the observer's; the
  //! observer is kept for the velocity and the offset (docs/controllers.md, "The drive model").
  bool start_from_encoders = false;
  //! The NMPC's prediction starts where the robot will be when its torque arrives: the start
  //! state carried over drive_delay_periods with the observer's velocity and last acceleration.
  bool compensate_delay = false;

  std::string validation_error() const;
};

//! The field list of ObserverSettings (field_list.hpp).
template <class S, class V, field_list_for<S, ObserverSettings> = 0>
void visit_fields(S& s, V&& v) {
  v("enabled", s.enabled,
    field_doc("model-based state observer on (True) or the raw measurement").flat_name("observer"));
  v("bandwidth_hz", s.bandwidth_hz,
    field_doc("observer error-dynamics bandwidth [Hz]").flat_name("observer_bandwidth_hz"));
  v("damping", s.damping, field_doc("observer damping (second-order observer only) [-]").flat_name("observer_damping"));
  v("estimate_disturbance", s.estimate_disturbance,
    field_doc("observer estimates an acceleration offset (offset-free prediction)"));
  v("inertia_adaptation_hz", s.inertia_adaptation_hz,
    field_doc("rate of the observer's rotor-inertia estimate [Hz] (0: off)").flat_name("inertia_adaptation_hz"));
  v("drive_model", s.drive_model,
    field_doc("observer predicts with the torque the drive delivers (delay and current loop)").flat_name("drive_model"));
  v("drive_delay_periods", s.drive_delay_periods,
    field_doc("the drive's delay [periods] (datasheet; realistic robot: 1)").flat_name("drive_delay_periods"));
  v("drive_torque_bandwidth_hz", s.drive_torque_bandwidth_hz,
    field_doc("the drive's current-loop bandwidth [Hz] (datasheet; realistic robot: 1000; 0: none)")
        .flat_name("drive_torque_bandwidth_hz"));
  v("start_from_encoders", s.start_from_encoders,
    field_doc("the NMPC starts from the encoders' pose, not the observer's").flat_name("start_from_encoders"));
  v("compensate_delay", s.compensate_delay,
    field_doc("the NMPC starts from its start state carried over the drive's delay").flat_name("compensate_delay"));
}

//! What the period T_e [s] must satisfy for these settings, or empty: positive and finite, and
//! slow enough gains, max(2ζ, 3) ω T_e <= 1.
std::string observer_period_error(const ObserverSettings& settings, double period);

//! The observer state; update() and predict() are noexcept and allocation-free.
class StateObserver {
 public:
  //! T_e is the control period [s] (the owner's one setting of it). Throws InvalidArgument when
  //! the settings or the period are invalid (observer_period_error).
  explicit StateObserver(const ObserverSettings& settings = {}, double period = kDefaultPeriod);
  //! Settings and period validated by the owner (error.hpp).
  StateObserver(const ObserverSettings& settings, double period, Prevalidated);

  //! Forgets the estimate; the next update() initializes from the measurement.
  void reset() noexcept { initialized_ = false; }

  //! Fuses the measured pose (and, at initialization only, the measured velocity).
  void update(const Vec4& X_measured, const Vec4& Xd_measured) noexcept;

  //! Propagates the estimate over one period under the model acceleration Ẍ of the torque
  //! that is being applied.
  void predict(const Vec4& Xdd) noexcept;

  const Vec4& pose() const noexcept { return X_; }
  const Vec4& velocity() const noexcept { return Xd_; }
  //! Estimated acceleration the model misses (zero without estimate_disturbance).
  const Vec4& disturbance() const noexcept { return d_; }
  bool initialized() const noexcept { return initialized_; }
  const ObserverSettings& settings() const noexcept { return settings_; }
  //! T_e [s].
  double period() const noexcept { return period_; }

 private:
  ObserverSettings settings_;
  double period_;
  double l1_ = 0.0, l2_ = 0.0, l3_ = 0.0;
  Vec4 X_ = Vec4::Zero(), Xd_ = Vec4::Zero(), d_ = Vec4::Zero();
  bool initialized_ = false;
};

}  // namespace veloce
