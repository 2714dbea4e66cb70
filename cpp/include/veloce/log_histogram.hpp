#pragma once
//! A fixed log-spaced histogram of positive samples (a step's computation time [µs]): counts
//! every sample of a run in constant memory, so its quantiles cover every step without storing
//! the samples. Quantiles are nearest-rank (nearest_rank.hpp), the definition of the harness's
//! statistics too.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include <veloce/nearest_rank.hpp>

namespace veloce {

//! Bins of constant ratio ρ = 10^(1/kBinsPerDecade) from kLowest to kHighest, one underflow and
//! one overflow bin. Relative resolution: a quantile inside the range is the geometric centre of
//! its sample's bin, within √ρ − 1 = 0.481 % (kRelativeResolution) of the exact nearest-rank
//! value; below kLowest it is the smallest sample (absolute error < kLowest), above kHighest the
//! largest. The extremes p = 0 and 100 (ranks 1 and n) are the exact min and max. 2 642 bins of
//! 4 B: 10.6 kB, inside the object (no allocation, ever).
class LogHistogram {
 public:
  static constexpr int kBinsPerDecade = 240;
  static constexpr double kLowest = 1e-3;   //!< lower edge of the first bin (1 ns in µs)
  static constexpr double kHighest = 1e8;   //!< upper edge of the last bin (100 s in µs)
  static constexpr int kDecades = 11;       //!< log10(kHighest / kLowest)
  static constexpr int kBins = kBinsPerDecade * kDecades;
  //! Bound on |quantile / exact − 1| for samples inside [kLowest, kHighest).
  static constexpr double kRelativeResolution = 0.00481;

  //! Counts one sample (noexcept, allocation-free). Below kLowest (zero, negative) it counts as
  //! underflow; at or above kHighest, or NaN, as overflow.
  void add(double v) noexcept {
    ++count_;
    if (count_ == 1) {
      min_ = max_ = v;
    } else {
      min_ = std::min(min_, v);
      max_ = std::max(max_, v);
    }
    int bin;
    if (v >= kLowest && v < kHighest) {
      bin = 1 + std::min(kBins - 1, static_cast<int>(std::log10(v / kLowest) * kBinsPerDecade));
    } else {
      bin = v < kLowest ? 0 : kBins + 1;  // NaN compares false: overflow
    }
    ++counts_[static_cast<std::size_t>(bin)];
  }

  std::int64_t count() const noexcept { return count_; }
  double min() const noexcept { return count_ > 0 ? min_ : std::numeric_limits<double>::quiet_NaN(); }
  double max() const noexcept { return count_ > 0 ? max_ : std::numeric_limits<double>::quiet_NaN(); }

  //! Nearest-rank percentile p ∈ [0, 100]: the value of the ⌈p/100 · n⌉-th smallest sample (at
  //! least the first), to the resolution above. NaN without samples.
  double percentile(double p) const noexcept {
    if (count_ == 0) return std::numeric_limits<double>::quiet_NaN();
    const std::int64_t rank = nearest_rank(p, count_);
    if (rank == 1) return min_;
    if (rank == count_) return max_;
    std::int64_t seen = 0;
    std::size_t bin = 0;
    for (; bin < counts_.size(); ++bin) {
      seen += counts_[bin];
      if (seen >= rank) break;
    }
    if (bin == 0) return min_;
    if (bin == counts_.size() - 1) return max_;
    const double centre = kLowest * std::pow(10.0, (static_cast<double>(bin) - 0.5) / kBinsPerDecade);
    return std::clamp(centre, min_, max_);
  }

 private:
  std::array<std::uint32_t, kBins + 2> counts_{};  // [0] underflow, [1 .. kBins] the range, [kBins + 1] overflow
  std::int64_t count_ = 0;
  double min_ = 0.0, max_ = 0.0;
};

}  // namespace veloce
