// Order statistics, the histogram, and the statistics of synthetic records with known answers.

#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <veloce/controller.hpp>

#include <veloce/harness/histogram.hpp>
#include <veloce/harness/report.hpp>
#include <veloce/harness/settings_io.hpp>
#include <veloce/harness/statistics.hpp>

#include "harness_test_support.hpp"

namespace vh = veloce::harness;

namespace {

void expect_ordered(const vh::Summary& s) {
  EXPECT_LE(s.min, s.p50);
  EXPECT_LE(s.p50, s.p99);
  EXPECT_LE(s.p99, s.p99_9);
  EXPECT_LE(s.p99_9, s.p99_99);
  EXPECT_LE(s.p99_99, s.max);
  EXPECT_LE(s.min, s.mean);
  EXPECT_LE(s.mean, s.max);
}

}  // namespace

TEST(Summary, NearestRankOnOneToHundred) {
  std::vector<double> v;
  for (int i = 100; i >= 1; --i) v.push_back(i);  // unsorted on purpose
  const vh::Summary s = vh::summarize(v);
  EXPECT_EQ(s.count, 100);
  EXPECT_EQ(s.min, 1);
  EXPECT_EQ(s.max, 100);
  EXPECT_DOUBLE_EQ(s.mean, 50.5);
  EXPECT_EQ(s.p50, 50);
  EXPECT_EQ(s.p99, 99);
  EXPECT_EQ(s.p99_9, 100);
  EXPECT_EQ(s.p99_99, 100);
}

TEST(Summary, PercentilesAreOrderedSampleValues) {
  std::mt19937_64 rng(42);
  std::lognormal_distribution<double> latency(3.0, 0.8);
  for (int n : {1, 2, 3, 10, 999, 10000, 100001}) {
    std::vector<double> v(static_cast<std::size_t>(n));
    for (double& x : v) x = latency(rng);
    const vh::Summary s = vh::summarize(v);
    EXPECT_EQ(s.count, n);
    expect_ordered(s);
    for (double p : {s.p50, s.p99, s.p99_9, s.p99_99}) {
      EXPECT_NE(std::find(v.begin(), v.end(), p), v.end()) << "n = " << n;
    }
  }
}

TEST(Summary, OneSampleAndEmpty) {
  const vh::Summary one = vh::summarize({7.5});
  EXPECT_EQ(one.min, 7.5);
  EXPECT_EQ(one.p50, 7.5);
  EXPECT_EQ(one.p99_99, 7.5);
  EXPECT_EQ(one.max, 7.5);
  const vh::Summary none = vh::summarize({});
  EXPECT_EQ(none.count, 0);
  EXPECT_EQ(none.max, 0);
}

TEST(Histogram, OneMicrosecondBinsAndOverflow) {
  vh::LatencyHistogram h(10);
  for (std::int64_t ns : {0L, 999L, 1000L, 1999L, 9999L, 10000L, 25000L, -5L}) h.add_ns(ns);
  EXPECT_EQ(h.bins(), 10);
  EXPECT_EQ(h.counts()[0], 3);  // 0, 999 and the negative sample
  EXPECT_EQ(h.counts()[1], 2);
  EXPECT_EQ(h.counts()[9], 1);
  EXPECT_EQ(h.overflow(), 2);
  EXPECT_DOUBLE_EQ(h.max_overflow_us(), 25.0);
  EXPECT_EQ(h.total(), 8);
}

namespace {

// n cycles on a 100 µs grid with latency 10 + (k % 7) µs, TET 3 µs, plant 5 µs.
std::vector<vh::CycleRecord> synthetic(int n) {
  std::vector<vh::CycleRecord> r(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    vh::CycleRecord& c = r[static_cast<std::size_t>(k)];
    c.release_ns = 100'000LL * k;
    c.latency_ns = 10'000 + 1000 * (k % 7);
    c.tet_ns = 3000;
    c.plant_ns = 5000;
    c.response_ns = c.latency_ns + c.tet_ns;
    c.end_ns = c.response_ns + c.plant_ns;
    c.iterations = static_cast<std::int16_t>(k % 11);
    c.status = static_cast<std::uint8_t>(k % 2 == 0 ? veloce::ControllerStatus::kOk : veloce::ControllerStatus::kMaxIterations);
  }
  return r;
}

void make_miss(std::vector<vh::CycleRecord>& r, int k, int skipped) {
  vh::CycleRecord& c = r[static_cast<std::size_t>(k)];
  c.tet_ns = 150'000;
  c.response_ns = c.latency_ns + c.tet_ns;
  c.end_ns = c.response_ns + c.plant_ns;
  c.flags |= vh::kDeadlineMiss | vh::kOverrun;
  c.skipped = skipped;
  // The skip policy moved every later release by `skipped` periods.
  for (std::size_t j = static_cast<std::size_t>(k) + 1; j < r.size(); ++j) r[j].release_ns += 100'000LL * skipped;
}

}  // namespace

TEST(LoopStatistics, CountsAddUpOnKnownRecords) {
  std::vector<vh::CycleRecord> r = synthetic(1000);
  for (int k : {300, 301, 302, 700}) make_miss(r, k, 1);
  r[500].status = static_cast<std::uint8_t>(veloce::ControllerStatus::kFault);
  r[500].flags |= vh::kInjectedNan;
  const vh::LoopStatistics st = vh::compute_statistics(r.data(), 1000, 100, 100'000, 400);
  EXPECT_EQ(st.executed, 1000);
  EXPECT_EQ(st.ignored, 100);
  EXPECT_EQ(st.counted, 900);
  EXPECT_EQ(st.latency_us.count, 900);
  EXPECT_EQ(st.histogram.total(), st.counted);
  EXPECT_EQ(st.histogram.overflow(), 0);
  EXPECT_EQ(st.deadline_misses, 4);
  EXPECT_EQ(st.overruns, 4);
  EXPECT_EQ(st.longest_miss_run, 3);
  EXPECT_EQ(st.skipped_periods, 4);
  EXPECT_DOUBLE_EQ(st.miss_rate, 4.0 / 900.0);
  EXPECT_DOUBLE_EQ(st.missed_period_rate, 8.0 / 904.0);
  long statuses = 0;
  for (long c : st.status_counts) statuses += c;
  EXPECT_EQ(statuses, st.counted);
  EXPECT_EQ(st.fault_cycles, 1);
  EXPECT_EQ(st.first_fault_cycle, 500);
  EXPECT_EQ(st.injected_cycles, 1);
  EXPECT_EQ(st.nonfinite_torques, 0);
  EXPECT_DOUBLE_EQ(st.latency_us.min, 10.0);
  EXPECT_DOUBLE_EQ(st.latency_us.max, 16.0);
  EXPECT_DOUBLE_EQ(st.tet_us.max, 150.0);
  EXPECT_DOUBLE_EQ(st.utilisation_max, 1.5);
  EXPECT_DOUBLE_EQ(st.iterations.max, 10.0);
  for (const vh::Summary* s : {&st.latency_us, &st.tet_us, &st.plant_us, &st.response_us, &st.jitter_us}) {
    expect_ordered(*s);
  }
  // Jitter: the latency steps by +1 µs, and drops by 6 µs every seventh cycle; skips do not count.
  EXPECT_DOUBLE_EQ(st.jitter_us.max, 1.0);
  EXPECT_DOUBLE_EQ(st.jitter_us.min, -6.0);
}

TEST(LoopStatistics, NothingExecutedGivesZeros) {
  const vh::LoopStatistics st = vh::compute_statistics(nullptr, 0, 0, 100'000, 400);
  EXPECT_EQ(st.counted, 0);
  EXPECT_EQ(st.histogram.total(), 0);
  EXPECT_EQ(st.miss_rate, 0.0);
}

TEST(LoopStatistics, LatencyBeyondTheHistogramOverflows) {
  std::vector<vh::CycleRecord> r = synthetic(10);
  r[3].latency_ns = 2'000'000;
  const vh::LoopStatistics st = vh::compute_statistics(r.data(), 10, 0, 100'000, 400);
  EXPECT_EQ(st.histogram.overflow(), 1);
  EXPECT_EQ(st.histogram.total(), 10);
  EXPECT_DOUBLE_EQ(st.histogram.max_overflow_us(), 2000.0);
}

// The report's Summary objects and status counts come from Summary's field list and
// ControllerStatus' enum_names: every field and every status is there, with its value.
TEST(Report, EverySummaryFieldAndEveryStatusIsInTheReport) {
  vh::Report report;
  report.stats.tet_us = vh::summarize({3.0, 1.0, 2.0, 8.5});
  for (std::size_t i = 0; i < report.stats.status_counts.size(); ++i) report.stats.status_counts[i] = static_cast<long>(10 + i);
  std::ostringstream out;
  vh::write_json(report, out);
  const std::string json = out.str();
  int fields = 0;
  visit_fields(report.stats.tet_us, [&](const char* name, const auto& member, const veloce::FieldDoc&) {
    EXPECT_EQ(vh::testing::json_value(json, "tet_us", name), vh::fields_json(member)) << name;
    ++fields;
  });
  EXPECT_GT(fields, 0);
  for (const auto& n : enum_names(veloce::ControllerStatus{})) {
    EXPECT_EQ(vh::testing::json_value(json, "status_counts", n.name),
              std::to_string(report.stats.status_counts[static_cast<std::size_t>(n.value)]))
        << n.name;
  }
}
