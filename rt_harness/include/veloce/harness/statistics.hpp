#pragma once
//! Order statistics of per-cycle samples, and the loop's statistics computed from its records
//! after the loop (sorting needs memory; nothing here runs inside the loop).

#include <array>
#include <cstdint>
#include <vector>

#include <veloce/controller.hpp>
#include <veloce/field_list.hpp>
#include <veloce/reference.hpp>

#include <veloce/harness/cycle_record.hpp>
#include <veloce/harness/histogram.hpp>

namespace veloce::harness {

//! min, mean, percentiles and max of a sample. Percentiles are nearest-rank on the sorted
//! sample (the smallest value with at least p % of the sample at or below it), so they are
//! sample values and min <= p50 <= p99 <= p99.9 <= p99.99 <= max always holds.
struct Summary {
  long count = 0;
  double min = 0, mean = 0, p50 = 0, p99 = 0, p99_9 = 0, p99_99 = 0, max = 0;
};

//! Summary's field list (veloce/field_list.hpp): the report's latency_us, tet_us, ... objects.
template <class S, class V, result_list_for<S, Summary> = 0>
void visit_fields(S& s, V&& v) {
  v("count", s.count, field_doc("samples"));
  v("min", s.min, field_doc("smallest"));
  v("mean", s.mean, field_doc("mean"));
  v("p50", s.p50, field_doc("nearest-rank median"));
  v("p99", s.p99, field_doc("nearest-rank 99th percentile"));
  v("p99_9", s.p99_9, field_doc("nearest-rank 99.9th percentile"));
  v("p99_99", s.p99_99, field_doc("nearest-rank 99.99th percentile"));
  v("max", s.max, field_doc("largest"));
}

//! Summary of values (taken by value: sorted in place). An empty sample gives all zeros.
Summary summarize(std::vector<double> values);

//! Nearest-rank percentile p ∈ [0, 100] of a sorted, non-empty sample.
double percentile_of_sorted(const std::vector<double>& sorted, double p) noexcept;

//! The values of veloce::ControllerStatus (enum_names spells them).
constexpr int kStatusCount = static_cast<int>(enum_count<ControllerStatus>());

//! Everything the report says about the cycles. "Counted" cycles are those from ignore_first
//! on; fault bookkeeping covers every executed cycle (a fault matters even during warm-up).
struct LoopStatistics {
  long executed = 0;            //!< cycles run
  long ignored = 0;             //!< leading cycles left out (--ignore-first)
  long counted = 0;             //!< executed − ignored: the sample of every statistic below
  double period_us = 0;

  Summary latency_us;           //!< wake-up latency
  Summary tet_us;               //!< controller step
  Summary plant_us;             //!< plant step
  Summary response_us;          //!< latency + TET: torque ready after the release
  Summary jitter_us;            //!< (wake_k − wake_k−1) − (release_k − release_k−1), signed
  double jitter_max_abs_us = 0;

  long deadline_misses = 0;     //!< response > period
  long overruns = 0;            //!< work ended after the next release
  long skipped_periods = 0;     //!< periods dropped by the skip policy
  long longest_miss_run = 0;    //!< most consecutive deadline misses
  double miss_rate = 0;         //!< deadline_misses / counted
  double overrun_rate = 0;      //!< overruns / counted
  double missed_period_rate = 0;  //!< (misses + skipped) / (counted + skipped): periods without a timely torque

  double utilisation_mean = 0;  //!< mean TET / period
  double utilisation_max = 0;   //!< max TET / period
  double loop_load_mean = 0;    //!< mean (TET + plant) / period: the CPU the loop keeps busy
  double loop_load_max = 0;

  Summary iterations;           //!< optimizer iterations per step
  std::array<long, kStatusCount> status_counts{};  //!< by ControllerStatus, over counted cycles

  long fault_cycles = 0;        //!< cycles with status kFault (all executed cycles)
  long first_fault_cycle = -1;  //!< -1: none
  long nonfinite_torques = 0;   //!< recorded torques that are not finite (must stay 0)
  long torque_replaced = 0;     //!< cycles in which the loop replaced a non-finite torque by zero
  double max_abs_torque_faulted = 0;  //!< largest |torque| sent while the status was kFault [N m]
  double max_abs_torque = 0;    //!< over counted cycles [N m]
  long plant_failures = 0;      //!< cycles in which the plant left the model's domain
  long injected_cycles = 0;     //!< cycles with an injected fault
  double q_error_max = 0;       //!< max |q_d − q| over counted cycles with finite q [rad]
  double q_error_rms = 0;       //!< RMS of q_d − q over those cycles and the four joints [rad]

  LatencyHistogram histogram{400};  //!< wake-up latency, counted cycles
};

//! Computes the statistics of records[0 .. executed). With a reference, the tracking error
//! compares each record's q with reference->sample(k · period).q (with path_times, the path
//! times of a governed run, LoopParts::path_times: reference->sample(path_times[k]).q);
//! without, it stays zero.
LoopStatistics compute_statistics(const CycleRecord* records, long executed, long ignore_first,
                                  std::int64_t period_ns, int histogram_bins,
                                  const Reference* reference = nullptr, const double* path_times = nullptr);

}  // namespace veloce::harness
