#pragma once
//! A latency histogram with 1 µs bins and an overflow count, as cyclictest -h prints it.

#include <cstdint>
#include <vector>

namespace veloce::harness {

//! Bin i counts samples in [i, i + 1) µs, i < bins(); larger samples count as overflow.
class LatencyHistogram {
 public:
  //! bins >= 1 (clamped).
  explicit LatencyHistogram(int bins);

  //! Adds one sample [ns]; negative samples count in bin 0.
  void add_ns(std::int64_t ns) noexcept;

  int bins() const noexcept { return static_cast<int>(counts_.size()); }
  const std::vector<long>& counts() const noexcept { return counts_; }
  long overflow() const noexcept { return overflow_; }
  //! Every sample added: the bins plus the overflow.
  long total() const noexcept;
  //! The largest sample that overflowed [µs]; 0 without overflow.
  double max_overflow_us() const noexcept { return max_overflow_us_; }

 private:
  std::vector<long> counts_;
  long overflow_ = 0;
  double max_overflow_us_ = 0;
};

}  // namespace veloce::harness
