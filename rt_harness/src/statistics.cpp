#include <veloce/harness/statistics.hpp>

#include <algorithm>
#include <cmath>

#include <veloce/controller.hpp>
#include <veloce/nearest_rank.hpp>

namespace veloce::harness {

double percentile_of_sorted(const std::vector<double>& sorted, double p) noexcept {
  const std::size_t n = sorted.size();
  if (n == 0) return 0.0;
  return sorted[static_cast<std::size_t>(nearest_rank(p, static_cast<std::int64_t>(n)) - 1)];
}

Summary summarize(std::vector<double> values) {
  Summary s;
  s.count = static_cast<long>(values.size());
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  double sum = 0.0;
  for (double v : values) sum += v;
  s.min = values.front();
  s.max = values.back();
  s.mean = sum / static_cast<double>(values.size());
  s.p50 = percentile_of_sorted(values, 50.0);
  s.p99 = percentile_of_sorted(values, 99.0);
  s.p99_9 = percentile_of_sorted(values, 99.9);
  s.p99_99 = percentile_of_sorted(values, 99.99);
  return s;
}

namespace {
bool torque_finite(const CycleRecord& r) {
  return std::isfinite(r.torque[0]) && std::isfinite(r.torque[1]) && std::isfinite(r.torque[2]) &&
         std::isfinite(r.torque[3]);
}
double max_abs_torque(const CycleRecord& r) {
  double m = 0.0;
  for (float t : r.torque) m = std::max(m, static_cast<double>(std::fabs(t)));
  return m;
}
}  // namespace

LoopStatistics compute_statistics(const CycleRecord* records, long executed, long ignore_first,
                                  std::int64_t period_ns, int histogram_bins, const Reference* reference,
                                  const double* path_times) {
  LoopStatistics st;
  st.executed = std::max(0L, executed);
  st.ignored = std::clamp(ignore_first, 0L, st.executed);
  st.counted = st.executed - st.ignored;
  st.period_us = static_cast<double>(period_ns) * 1e-3;
  st.histogram = LatencyHistogram(histogram_bins);

  constexpr int kFault = static_cast<int>(ControllerStatus::kFault);
  for (long k = 0; k < st.executed; ++k) {
    const CycleRecord& r = records[k];
    if (r.status == kFault) {
      ++st.fault_cycles;
      if (st.first_fault_cycle < 0) st.first_fault_cycle = k;
      st.max_abs_torque_faulted = std::max(st.max_abs_torque_faulted, max_abs_torque(r));
    }
    if (!torque_finite(r)) ++st.nonfinite_torques;
    if (r.flags & kTorqueReplaced) ++st.torque_replaced;
    if (r.flags & kPlantFailure) ++st.plant_failures;
    if (r.flags & (kInjectedNan | kInjectedSpike | kInjectedOverrun)) ++st.injected_cycles;
  }

  const std::size_t n = static_cast<std::size_t>(st.counted);
  std::vector<double> latency, tet, plant, response, jitter, iterations;
  for (auto* v : {&latency, &tet, &plant, &response, &iterations}) v->reserve(n);
  jitter.reserve(n);
  long run = 0;
  double tet_sum = 0, load_sum = 0, q_error_sq = 0;
  long q_samples = 0;
  for (long k = st.ignored; k < st.executed; ++k) {
    const CycleRecord& r = records[k];
    latency.push_back(r.latency_ns * 1e-3);
    tet.push_back(r.tet_ns * 1e-3);
    plant.push_back(r.plant_ns * 1e-3);
    response.push_back(r.response_ns * 1e-3);
    iterations.push_back(r.iterations);
    st.histogram.add_ns(r.latency_ns);
    if (k > 0) {
      // Wake-to-wake interval minus the release-to-release interval: the period error the
      // controlled system sees, and zero for a perfect timer under either overrun policy.
      const CycleRecord& prev = records[k - 1];
      const double wake_interval = static_cast<double>(r.release_ns + r.latency_ns - prev.release_ns - prev.latency_ns);
      const double release_interval = static_cast<double>(r.release_ns - prev.release_ns);
      jitter.push_back((wake_interval - release_interval) * 1e-3);
    }
    if (r.flags & kDeadlineMiss) {
      ++st.deadline_misses;
      st.longest_miss_run = std::max(st.longest_miss_run, ++run);
    } else {
      run = 0;
    }
    if (r.flags & kOverrun) ++st.overruns;
    st.skipped_periods += r.skipped;
    if (r.status < kStatusCount) ++st.status_counts[r.status];
    const double u = static_cast<double>(r.tet_ns) / static_cast<double>(period_ns);
    const double load = static_cast<double>(r.tet_ns + r.plant_ns) / static_cast<double>(period_ns);
    tet_sum += u;
    load_sum += load;
    st.utilisation_max = std::max(st.utilisation_max, u);
    st.loop_load_max = std::max(st.loop_load_max, load);
    st.max_abs_torque = std::max(st.max_abs_torque, max_abs_torque(r));
    if (reference != nullptr) {
      // The plant advances exactly one period per cycle, so cycle k ran at k · period; with a
      // governor, the reference of cycle k is the path at that cycle's path time.
      const double t = path_times != nullptr ? path_times[k] : static_cast<double>(k) * static_cast<double>(period_ns) * 1e-9;
      const Vec4 q_d = reference->sample(t).q;
      const Vec4 q(r.q[0], r.q[1], r.q[2], r.q[3]);
      if (q.allFinite()) {
        const Vec4 e = q_d - q;
        st.q_error_max = std::max(st.q_error_max, e.cwiseAbs().maxCoeff());
        q_error_sq += e.squaredNorm();
        ++q_samples;
      }
    }
  }
  if (st.counted > 0) {
    const double c = static_cast<double>(st.counted);
    st.miss_rate = st.deadline_misses / c;
    st.overrun_rate = st.overruns / c;
    st.missed_period_rate = (st.deadline_misses + st.skipped_periods) / (c + st.skipped_periods);
    st.utilisation_mean = tet_sum / c;
    st.loop_load_mean = load_sum / c;
    if (q_samples > 0) st.q_error_rms = std::sqrt(q_error_sq / (4.0 * static_cast<double>(q_samples)));
  }
  for (double j : jitter) st.jitter_max_abs_us = std::max(st.jitter_max_abs_us, std::fabs(j));
  st.latency_us = summarize(std::move(latency));
  st.tet_us = summarize(std::move(tet));
  st.plant_us = summarize(std::move(plant));
  st.response_us = summarize(std::move(response));
  st.jitter_us = summarize(std::move(jitter));
  st.iterations = summarize(std::move(iterations));
  return st;
}

}  // namespace veloce::harness
