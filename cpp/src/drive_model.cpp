#include <veloce/drive_model.hpp>

#include <algorithm>
#include <cmath>

namespace veloce {

DriveModel::DriveModel(int delay_periods, double bandwidth_hz, double period) noexcept
    : delay_(std::clamp(delay_periods, 0, kMaxDriveDelayPeriods)) {
  const double wT = 2.0 * M_PI * bandwidth_hz * period;
  if (wT > 0.0 && std::isfinite(wT)) {
    decay_ = std::exp(-wT);
    mean_gain_ = -std::expm1(-wT) / wT;  // expm1: exact for a slow lag, where 1 − e^{−x} cancels
  }
  reset();
}

void DriveModel::reset() noexcept {
  for (Vec4& p : pending_) p.setZero();
  head_ = 0;
  current_.setZero();
}

Vec4 DriveModel::advance(const Vec4& command) noexcept {
  Vec4 held = command;
  if (delay_ > 0) {
    held = pending_[head_];
    pending_[head_] = command;
    head_ = (head_ + 1) % delay_;
  }
  if (!(mean_gain_ > 0.0)) return held;  // no lag: the held command throughout
  const Vec4 gap = current_ - held;
  current_ = held + decay_ * gap;
  return held + mean_gain_ * gap;
}

}  // namespace veloce
