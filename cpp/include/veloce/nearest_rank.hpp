#pragma once
//! The nearest-rank percentile rule, the one definition of every percentile veloce-rt reports
//! from a closed loop: the simulation's computation-time histogram (log_histogram.hpp) and the
//! real-time harness's statistics (rt_harness/src/statistics.cpp).

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace veloce {

//! The 1-based rank of percentile p ∈ [0, 100] (clamped) among n ≥ 1 sorted samples:
//! ⌈p/100 · n⌉, at least 1 and at most n. The 1e-9 keeps a p that is an exact multiple of 100/n
//! (p99 of 1 000 samples: rank 990) on its rank against the rounding of p/100 · n.
inline std::int64_t nearest_rank(double p, std::int64_t n) noexcept {
  const double r = std::ceil(std::clamp(p, 0.0, 100.0) / 100.0 * static_cast<double>(n) - 1e-9);
  return r < 1.0 ? 1 : std::min(n, static_cast<std::int64_t>(r));
}

}  // namespace veloce
