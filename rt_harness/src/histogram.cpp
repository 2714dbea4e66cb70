#include <veloce/harness/histogram.hpp>

#include <algorithm>

namespace veloce::harness {

LatencyHistogram::LatencyHistogram(int bins) : counts_(static_cast<std::size_t>(std::max(bins, 1)), 0) {}

void LatencyHistogram::add_ns(std::int64_t ns) noexcept {
  const std::int64_t bin = ns <= 0 ? 0 : ns / 1000;  // [i, i + 1) µs
  if (bin < static_cast<std::int64_t>(counts_.size())) {
    ++counts_[static_cast<std::size_t>(bin)];
  } else {
    ++overflow_;
    max_overflow_us_ = std::max(max_overflow_us_, static_cast<double>(ns) * 1e-3);
  }
}

long LatencyHistogram::total() const noexcept {
  long sum = overflow_;
  for (long c : counts_) sum += c;
  return sum;
}

}  // namespace veloce::harness
