#pragma once
//! Monotonic time for timing control steps: clock_gettime via the vDSO, no system call,
//! no allocation.

#include <time.h>

namespace veloce {

//! CLOCK_MONOTONIC in microseconds.
inline double monotonic_us() noexcept {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

}  // namespace veloce
