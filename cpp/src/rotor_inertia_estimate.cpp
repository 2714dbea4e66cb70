#include <veloce/rotor_inertia_estimate.hpp>

#include <algorithm>
#include <cmath>

#include <Eigen/LU>

namespace veloce {

namespace {
// u₀² of the normalization [(N m)²]: below a rotor torque of about this size (q̈_d of 12 rad/s²
// on VELOCE's rotors) u is mostly the reference's rounding, and θ hardly moves.
constexpr double kTorqueFloorSquared = 0.25;
}  // namespace

RotorInertiaEstimate::RotorInertiaEstimate(double rate_hz, double period, double nominal_inertia) noexcept
    : gain_(rate_hz > 0.0 ? 2.0 * M_PI * rate_hz * period : 0.0), period_(period), inertia_(nominal_inertia) {}

void RotorInertiaEstimate::update(const Mat4& B, const Vec4& disturbance, const Vec4& reference_velocity) noexcept {
  if (!enabled()) return;
  const Eigen::PartialPivLU<Mat4> lu(B);
  if (has_last_) {
    // The last period's u against the offset it left: d is the observer's estimate after this
    // step's correction, i.e. of the acceleration missed over the last period.
    const Vec4 w = lu.solve(disturbance);
    const double step = gain_ * u_.dot(w) / (u_.squaredNorm() + kTorqueFloorSquared);
    if (std::isfinite(step)) theta_ = std::clamp(theta_ + step, -kMaxError, kMaxError);
    u_ = -inertia_ * (reference_velocity - last_reference_velocity_) / period_;
  }
  last_reference_velocity_ = reference_velocity;
  has_last_ = true;
  offset_ = theta_ * (B * u_);
  if (!offset_.allFinite()) offset_.setZero();
}

void RotorInertiaEstimate::reset() noexcept {
  theta_ = 0.0;
  u_.setZero();
  offset_.setZero();
  last_reference_velocity_.setZero();
  has_last_ = false;
}

}  // namespace veloce
