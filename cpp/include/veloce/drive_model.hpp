#pragma once
//! The controller's model of the drive between its torque command and the joints
//! (docs/controllers.md, "The drive model"): a delay of whole periods, then the current loop as
//! a first-order lag of bandwidth ω_b. Both are datasheet properties of the drive, not tuned
//! figures; the defaults (ObserverSettings) are the realistic robot's (docs/model.md §6).
//!
//! Under a command u held over the period from a current c₀, the lag's output is
//! c(t) = u + (c₀ − u) e^{−ω_b t}, so the torque the joints feel over the period is on average
//!   c̄ = u + (c₀ − u) (1 − e^{−ω_b T_e}) / (ω_b T_e),
//! and the next period starts from c₁ = u + (c₀ − u) e^{−ω_b T_e}. This is how the plant
//! simulator applies a command (plant.cpp), and the observer predicts with c̄ in place of the
//! command it has just computed (state_observer.hpp).

#include <array>

#include <veloce/types.hpp>

namespace veloce {

//! The longest delay the model holds [periods].
inline constexpr int kMaxDriveDelayPeriods = 4;

//! Delay line and lag state; advance() is noexcept and allocation-free.
class DriveModel {
 public:
  //! delay_periods in [0, kMaxDriveDelayPeriods] and bandwidth_hz >= 0 (0: no lag), validated
  //! by the owner (ObserverSettings::validation_error); period T_e [s] > 0.
  DriveModel(int delay_periods, double bandwidth_hz, double period) noexcept;

  //! Sends `command` [N m] at the start of a period; returns the mean torque that reaches the
  //! joints over that period (the command of delay_periods ago, through the lag).
  Vec4 advance(const Vec4& command) noexcept;

  //! Zero torque in the delay line and the current loop: the drive at rest.
  void reset() noexcept;

  int delay_periods() const noexcept { return delay_; }

 private:
  std::array<Vec4, kMaxDriveDelayPeriods> pending_{};  // ring of the commands still in the delay
  int delay_ = 0;
  int head_ = 0;  // the oldest pending command
  double decay_ = 0.0;      // e^{−ω_b T_e}; 0 without a lag
  double mean_gain_ = 0.0;  // (1 − e^{−ω_b T_e}) / (ω_b T_e); 0 without a lag
  Vec4 current_ = Vec4::Zero();
};

}  // namespace veloce
