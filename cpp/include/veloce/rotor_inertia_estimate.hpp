#pragma once
//! The rotor-inertia estimate of the NMPC controllers (docs/controllers.md, "The rotor-inertia
//! estimate").
//!
//! The observer's offset d is constant between corrections, so it lags a disturbance that follows
//! the acceleration; at several g the largest one a direct-drive robot has does: its rotors'
//! inertia I_act, known to ±10 % (docs/model.md §6). With θ = ΔI_act / I_act the rotors miss the
//! joint torque θ u, u = −I_act q̈_d, i.e. the Cartesian acceleration θ B u (B = ∂Ẍ/∂Γ of the
//! prepared state). The estimate moves into θ the part of d that u explains, compared in joint
//! torque (the pose's rotation is in rad and dwarfs the metres otherwise), by a normalized gradient
//!   θ += γ T_e uᵀ w / (uᵀu + u₀²),   B w = d,   γ = 2π inertia_adaptation_hz,
//! on a time scale well below the observer's (d settles in milliseconds, θ over moves), with
//! |θ| <= kMaxError. The NMPC predicts with d + θ B u and the observer with the same θ B u.
//! update() is noexcept and allocation-free.

#include <veloce/types.hpp>

namespace veloce {

class RotorInertiaEstimate {
 public:
  //! rate_hz: γ / 2π [Hz], 0 off; period: T_e [s]; nominal_inertia: I_act of the model [kg m²].
  RotorInertiaEstimate(double rate_hz, double period, double nominal_inertia) noexcept;

  bool enabled() const noexcept { return gain_ > 0.0; }

  //! One period: learns from the observer's offset d at the prepared state's B, then forms the
  //! offset θ B u of this period from the reference's joint velocity (q̈_d by its difference over
  //! the period: the problem samples the reference without q̈). No-op when disabled.
  void update(const Mat4& B, const Vec4& disturbance, const Vec4& reference_velocity) noexcept;

  //! θ B u of the last update [m/s², rad/s²] (zero when disabled and at the first step).
  const Vec4& acceleration_offset() const noexcept { return offset_; }
  //! θ = ΔI_act / I_act.
  double inertia_error() const noexcept { return theta_; }

  void reset() noexcept;

  //! The bound of |θ|: far beyond an identified robot's ±10 %, it keeps a bad excitation finite.
  static constexpr double kMaxError = 0.5;

 private:
  double gain_;     // γ T_e
  double period_;
  double inertia_;
  double theta_ = 0.0;
  Vec4 u_ = Vec4::Zero();  // −I_act q̈_d of the last update
  Vec4 offset_ = Vec4::Zero();
  Vec4 last_reference_velocity_ = Vec4::Zero();
  bool has_last_ = false;
};

}  // namespace veloce
