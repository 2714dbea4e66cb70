#pragma once
//! The one monotonic clock of veloce-rt: clock_gettime(CLOCK_MONOTONIC) via the vDSO, no
//! system call, no allocation. The harness schedules its periods on monotonic_ns(); step
//! timings and the solver's time budget read monotonic_us(), or an injected MonotonicClock.

#include <time.h>

#include <cstdint>

namespace veloce {

//! CLOCK_MONOTONIC in nanoseconds: integer, for absolute deadlines.
inline std::int64_t monotonic_ns() noexcept {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

//! CLOCK_MONOTONIC in microseconds: for durations of a step.
inline double monotonic_us() noexcept { return static_cast<double>(monotonic_ns()) * 1e-3; }

//! A monotonic clock in microseconds, injectable where a test must control time (the fast
//! gradient solver's time budget, FastGradientSolver::set_clock). monotonic_us is the real one.
using MonotonicClock = double (*)() noexcept;

}  // namespace veloce
