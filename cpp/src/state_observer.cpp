#include <veloce/state_observer.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

#include <veloce/drive_model.hpp>
#include <veloce/error.hpp>

namespace veloce {

std::string ObserverSettings::validation_error() const {
  std::ostringstream msg;
  if (!(std::isfinite(bandwidth_hz) && bandwidth_hz > 0.0)) {
    msg << "bandwidth_hz must be positive and finite, got " << bandwidth_hz;
  } else if (!(std::isfinite(damping) && damping > 0.0)) {
    msg << "damping must be positive and finite, got " << damping;
  } else if (!(std::isfinite(inertia_adaptation_hz) && inertia_adaptation_hz >= 0.0 && inertia_adaptation_hz <= bandwidth_hz)) {
    msg << "inertia_adaptation_hz must lie in [0, bandwidth_hz] (it learns from the observer's offset, which must "
           "settle first), got "
        << inertia_adaptation_hz;
  } else if (inertia_adaptation_hz > 0.0 && !(enabled && estimate_disturbance)) {
    msg << "inertia_adaptation_hz needs the observer on with estimate_disturbance (it learns from the offset d)";
  } else if (!(drive_delay_periods >= 0 && drive_delay_periods <= kMaxDriveDelayPeriods)) {
    msg << "drive_delay_periods must lie in [0, " << kMaxDriveDelayPeriods << "], got " << drive_delay_periods;
  } else if (!(std::isfinite(drive_torque_bandwidth_hz) && drive_torque_bandwidth_hz >= 0.0)) {
    msg << "drive_torque_bandwidth_hz must be >= 0 and finite, got " << drive_torque_bandwidth_hz;
  }
  return msg.str();
}

std::string observer_period_error(const ObserverSettings& settings, double period) {
  std::ostringstream msg;
  if (!(std::isfinite(period) && period > 0.0)) {
    msg << "period must be positive and finite, got " << period;
  } else if (!(period >= 1e-7 && period <= 0.1)) {  // the plant's range (PlantOptions): one loop, one period
    msg << "period must lie in [1e-7, 0.1] s, got " << period;
  } else if (2.0 * M_PI * settings.bandwidth_hz * period * std::max(settings.damping, 1.5) > 0.5) {
    const double wT = 2.0 * M_PI * settings.bandwidth_hz * period;
    // The bound is max(2ζ, 3) ω T_e: when ω T_e alone passes (3 ω T_e <= 1), the damping is what
    // is too high, and the message names it (not the bandwidth the user did not change).
    const bool damping_to_blame = 3.0 * wT <= 1.0;
    msg << (damping_to_blame ? "observer.damping is too high for observer.bandwidth_hz and the period: "
                             : "observer.bandwidth_hz is too high for the period: ")
        << "max(2ζ, 3) ω T_e must be <= 1, got " << wT * std::max(2.0 * settings.damping, 3.0);
    if (damping_to_blame) msg << " (ζ <= " << 0.5 / wT << " at this bandwidth)";
  }
  return msg.str();
}

StateObserver::StateObserver(const ObserverSettings& settings, double period)
    : StateObserver((require_valid(settings.validation_error().empty() ? observer_period_error(settings, period)
                                                                        : settings.validation_error(),
                                   "observer"),
                     settings),
                    period, Prevalidated{}) {}

StateObserver::StateObserver(const ObserverSettings& settings, double period, Prevalidated)
    : settings_(settings), period_(period) {
  const double wT = 2.0 * M_PI * settings_.bandwidth_hz * period_;
  if (settings_.estimate_disturbance) {
    l1_ = 3.0 * wT;
    l2_ = 3.0 * wT * wT;
    l3_ = wT * wT * wT;
  } else {
    l1_ = 2.0 * settings_.damping * wT;
    l2_ = wT * wT;
  }
}

void StateObserver::update(const Vec4& X_measured, const Vec4& Xd_measured) noexcept {
  if (!settings_.enabled || !initialized_) {
    X_ = X_measured;
    Xd_ = Xd_measured;
    d_.setZero();
    initialized_ = true;
    return;
  }
  const Vec4 innovation = X_measured - X_;
  X_ += l1_ * innovation;
  Xd_ += (l2_ / period_) * innovation;
  d_ += (l3_ / (period_ * period_)) * innovation;
}

void StateObserver::predict(const Vec4& Xdd) noexcept {
  if (!settings_.enabled) return;
  const double T = period_;
  const Vec4 acc = Xdd + d_;
  X_ += T * Xd_ + 0.5 * T * T * acc;
  Xd_ += T * acc;
}

}  // namespace veloce
