#pragma once
//! Faults the loop injects on purpose, for tests and demos: a NaN or a spike in one measured
//! joint angle, and an artificial overrun (a busy wait inside the controller's step).

#include <cstdint>

namespace veloce::harness {

//! The cycles at which faults happen; a negative cycle disables that fault.
struct FaultPlan {
  long nan_cycle = -1;           //!< the measured angle of `joint` becomes NaN in this cycle
  long spike_cycle = -1;         //!< spike_value [rad] is added to the measured angle of `joint`
  double spike_value = 0.0;      //!< [rad]
  int joint = 0;                 //!< 0..3
  long overrun_cycle = -1;       //!< the controller step is stretched in this cycle
  std::int64_t overrun_ns = 0;   //!< by busy-waiting until this long after the step began

  bool any() const noexcept { return nan_cycle >= 0 || spike_cycle >= 0 || overrun_cycle >= 0; }
};

//! The joint a seed picks, 0..3 (splitmix64, so every seed maps the same way everywhere).
int joint_from_seed(std::uint64_t seed) noexcept;

}  // namespace veloce::harness
