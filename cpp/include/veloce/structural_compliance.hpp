#pragma once
//! The arm chains' compliance as a controller sees it (docs/controllers.md, "Deflection
//! compensation"; the plant's side: docs/model.md §6).
//!
//! On a robot whose encoders sit on the motor side of a compliant transmission, the arm lags the
//! rotor by the spring's deflection, δ = Γ_load / k per joint: the torque that accelerates the arm
//! (everything but the rotor) over the joint stiffness k. A controller that tracks the encoders
//! exactly therefore misses the true arm pose by δ, which grows with the acceleration: at 2.9 g
//! it is the largest error of the loop. The compensation asks the motors to track the reference
//! shifted by the deflection its own motion needs,
//!   θ_d = q_d + δ_d,   δ_d = Γ_load(X_d, Ẋ_d, Ẍ_d) / k,   X_motor,d ≈ X_d + J_m(X_d)⁻¹ δ_d,
//! with δ̇_d by a central difference in time. k follows from the first structural mode's
//! frequency (a datasheet or tap-test value) and the nominal model, as the plant computes it.

#include <string>

#include <veloce/error.hpp>
#include <veloce/model.hpp>
#include <veloce/params.hpp>
#include <veloce/reference.hpp>
#include <veloce/types.hpp>

namespace veloce {

//! Highest structural mode the settings accept [Hz]: above it the deflection is below 1e-8 rad.
inline constexpr double kMaxStructuralModeHz = 1e4;

//! The joint stiffness k [N m/rad] that puts the nominal robot's first structural mode at f_hz
//! (at home): the rotor and the stiffest load direction as a two-inertia system,
//! ω₁² = k (1/J_r + 1/μ_max), μ_max the largest eigenvalue of the load's joint-space mass matrix
//! (with d = θ − q and gravity's stiffness neglected, d̈ = −k (J_r⁻¹ + M_L⁻¹) d; docs/model.md
//! §6.4). The plant's compliance and the controllers' compensation both use it. `nominal` is
//! validated by the caller; throws InvalidArgument when f_hz is not positive and finite or the
//! home pose cannot be evaluated.
double joint_stiffness_for_mode(const Params& nominal, double f_hz);

//! Empty when structural_mode_hz is 0 (off) or in [1, kMaxStructuralModeHz], otherwise a message
//! naming it.
std::string structural_mode_error(double structural_mode_hz);

//! The deflection of a reference sample and the motor-side sample that compensates it.
//! shift() is noexcept and allocation-free.
class DeflectionCompensation {
 public:
  //! Off (shifted() returns a sample as it is).
  DeflectionCompensation();
  //! For the nominal robot `params` with its first structural mode at structural_mode_hz
  //! (0: off). Throws InvalidArgument on an invalid frequency or parameters.
  DeflectionCompensation(const Params& params, double structural_mode_hz);
  //! Both validated by the owner (error.hpp).
  DeflectionCompensation(const Params& params, double structural_mode_hz, Prevalidated);

  bool enabled() const noexcept { return stiffness_ > 0.0; }
  //! k [N m/rad]; 0 when off.
  double stiffness() const noexcept { return stiffness_; }

  //! δ = Γ_load / k at a reference sample's X, Ẋ, Ẍ [rad]. False where the model cannot
  //! evaluate the sample (then delta is zero).
  bool deflection(const ReferenceSample& sample, Vec4& delta) const noexcept;

  //! The sample at t of `reference`, shifted to the motor side: q + δ, q̇ + δ̇, X + J_m⁻¹ δ,
  //! Ẋ + J_m⁻¹ δ̇ (Ẍ and q̈ are the arm's: the feedforward's inverse dynamics reads them).
  //! A sample the model cannot evaluate is returned unshifted: the controller's own check of
  //! the reference decides what that means.
  ReferenceSample shifted(const Reference& reference, double t, ReferenceSample sample) const noexcept;

 private:
  Model load_;            // the nominal robot without its rotors: its inverse dynamics is Γ_load
  double stiffness_ = 0.0;
};

//! A reference seen through a DeflectionCompensation: what the motors must track for the arm to
//! track `inner`. Holds references to both (no copy, no allocation); lives for one step.
class CompensatedReference final : public Reference {
 public:
  CompensatedReference(const Reference& inner, const DeflectionCompensation& compensation) noexcept
      : inner_(inner), compensation_(compensation) {}

  ReferenceSample sample(double t) const noexcept override {
    return compensation_.shifted(inner_, t, inner_.sample(t));
  }
  ReferenceSample sample_cartesian(double t) const noexcept override {
    return compensation_.shifted(inner_, t, inner_.sample_cartesian(t));
  }
  ReferenceSample sample_without_qdd(double t) const noexcept override {
    return compensation_.shifted(inner_, t, inner_.sample_without_qdd(t));
  }
  double duration() const noexcept override { return inner_.duration(); }

 private:
  const Reference& inner_;
  const DeflectionCompensation& compensation_;
};

}  // namespace veloce
