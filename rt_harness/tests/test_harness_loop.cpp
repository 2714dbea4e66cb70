// The loop itself: short unprivileged runs whose reports must be consistent, the injected
// faults and the harness's reaction to them, and the proof that the loop never allocates.
// No assertion depends on how fast this machine is: only injected, known delays are timed.

#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>

#include <gtest/gtest.h>

#include <veloce/controller.hpp>
#include <veloce/plant.hpp>

#include <veloce/harness/controllers.hpp>
#include <veloce/harness/errors.hpp>
#include <veloce/harness/harness.hpp>
#include <veloce/harness/loop.hpp>
#include <veloce/harness/scenario.hpp>

#include "alloc_counter.hpp"
#include "harness_test_support.hpp"

namespace vh = veloce::harness;
using veloce::ControllerStatus;
using vh::testing::short_run;

namespace {

constexpr auto kFault = static_cast<std::uint8_t>(ControllerStatus::kFault);

void expect_ordered(const vh::Summary& s, const char* name) {
  EXPECT_LE(s.min, s.p50) << name;
  EXPECT_LE(s.p50, s.p99) << name;
  EXPECT_LE(s.p99, s.p99_9) << name;
  EXPECT_LE(s.p99_9, s.p99_99) << name;
  EXPECT_LE(s.p99_99, s.max) << name;
  EXPECT_LE(s.min, s.mean) << name;
  EXPECT_LE(s.mean, s.max) << name;
}

// Everything a report promises about itself, whatever the machine's timing.
void expect_consistent(const vh::HarnessRun& run) {
  const vh::Report& r = run.report;
  const vh::LoopStatistics& st = r.stats;
  EXPECT_EQ(static_cast<long>(run.records.size()), r.loop.executed);
  EXPECT_EQ(st.executed, r.loop.executed);
  EXPECT_EQ(st.counted, st.executed - st.ignored);
  EXPECT_EQ(st.ignored, r.options.ignore_first);
  EXPECT_EQ(st.histogram.total(), st.counted);
  for (const vh::Summary* s : {&st.latency_us, &st.tet_us, &st.plant_us, &st.response_us}) {
    EXPECT_EQ(s->count, st.counted);
  }
  expect_ordered(st.latency_us, "latency");
  expect_ordered(st.tet_us, "tet");
  expect_ordered(st.plant_us, "plant");
  expect_ordered(st.response_us, "response");
  expect_ordered(st.jitter_us, "jitter");
  expect_ordered(st.iterations, "iterations");
  EXPECT_GT(st.tet_us.min, 0.0);
  EXPECT_GE(st.latency_us.min, 0.0);
  // The response contains the latency and the TET.
  EXPECT_GE(st.response_us.min, st.latency_us.min);
  EXPECT_GE(st.response_us.max, st.tet_us.max);
  long statuses = 0;
  for (long c : st.status_counts) statuses += c;
  EXPECT_EQ(statuses, st.counted);
  EXPECT_LE(st.deadline_misses, st.overruns);  // a late torque means a late end
  EXPECT_LE(st.overruns, st.counted);
  EXPECT_LE(st.longest_miss_run, st.deadline_misses);
  EXPECT_GE(st.miss_rate, 0.0);
  EXPECT_LE(st.miss_rate, 1.0);
  EXPECT_EQ(st.nonfinite_torques, 0);
  EXPECT_GE(r.loop.usage.minor_faults, 0);
  EXPECT_GE(r.loop.usage.voluntary_switches, 0);
  long misses = 0, skipped = 0;
  for (long k = 0; k < r.loop.executed; ++k) {
    const vh::CycleRecord& c = run.records[static_cast<std::size_t>(k)];
    EXPECT_GE(c.response_ns, c.latency_ns + c.tet_ns);
    EXPECT_GE(c.end_ns, c.response_ns + c.plant_ns);
    if (k > 0) {
      EXPECT_GT(c.release_ns, run.records[static_cast<std::size_t>(k - 1)].release_ns);
    }
    if (k >= st.ignored) {
      misses += (c.flags & vh::kDeadlineMiss) ? 1 : 0;
      skipped += c.skipped;
    }
  }
  EXPECT_EQ(misses, st.deadline_misses);
  EXPECT_EQ(skipped, st.skipped_periods);
  std::ostringstream json, summary;
  vh::write_json(r, json);
  vh::write_summary(r, summary);
  EXPECT_NE(json.str().find("\"schema\": \"veloce-rt-harness/1\""), std::string::npos);
  EXPECT_NE(summary.str().find("deadline misses"), std::string::npos);
}

vh::HarnessRun run(const vh::HarnessOptions& o) {
  std::ostringstream warnings;
  return vh::run_harness(o, warnings, vh::SystemCalls::os(), "test");
}

}  // namespace

class ShortRun : public ::testing::TestWithParam<vh::ControllerKind> {};

TEST_P(ShortRun, UnderSchedOtherGivesAConsistentReport) {
  vh::HarnessOptions o = short_run(GetParam(), 3000);
  o.ignore_first = 100;
  const vh::HarnessRun r = run(o);
  EXPECT_EQ(r.report.loop.executed, 3000);
  EXPECT_EQ(r.report.loop.halt_reason, vh::HaltReason::kNone);
  EXPECT_EQ(r.report.realtime.policy, "SCHED_OTHER");
  // The controller's own name, e.g. "exfast" or "nlopt_LD_SLSQP", starts with the option's.
  EXPECT_EQ(r.report.controller_name.rfind(vh::to_string(GetParam()), 0), 0u) << r.report.controller_name;
  expect_consistent(r);
  const vh::LoopStatistics& st = r.report.stats;
  EXPECT_EQ(st.fault_cycles, 0);
  if (GetParam() == vh::ControllerKind::kNone) {
    EXPECT_FALSE(r.report.loop.plant_stepped);
    EXPECT_EQ(st.iterations.max, 0.0);
    EXPECT_EQ(st.status_counts[0], st.counted);
  } else {
    EXPECT_TRUE(r.report.loop.plant_stepped);
    EXPECT_GT(st.plant_us.min, 0.0);
    EXPECT_GT(st.max_abs_torque, 0.0);  // it holds the plate against gravity
    EXPECT_LT(st.q_error_max, 0.05);    // and tracks the scenario's first move
  }
  if (GetParam() == vh::ControllerKind::kExFast || GetParam() == vh::ControllerKind::kNlopt ||
      GetParam() == vh::ControllerKind::kClassical) {
    EXPECT_GT(st.iterations.max, 0.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Loop, ShortRun,
                         ::testing::Values(vh::ControllerKind::kNone, vh::ControllerKind::kPd, vh::ControllerKind::kExFast,
                                           vh::ControllerKind::kNlopt, vh::ControllerKind::kClassical,
                                           vh::ControllerKind::kPdFeedforward),
                         [](const auto& param_info) { return std::string(vh::to_string(param_info.param)); });

class InjectedNan : public ::testing::TestWithParam<vh::ControllerKind> {};

TEST_P(InjectedNan, LatchesTheFaultWithZeroFiniteTorques) {
  vh::HarnessOptions o = short_run(GetParam(), 2000);
  o.inject_nan_at_s = 0.05;  // cycle 500
  o.inject_joint = 1;
  const vh::HarnessRun r = run(o);
  expect_consistent(r);
  const vh::LoopStatistics& st = r.report.stats;
  EXPECT_EQ(st.first_fault_cycle, 500);
  EXPECT_EQ(st.fault_cycles, 1500);  // latched until reset: every cycle from the NaN on
  EXPECT_EQ(st.injected_cycles, 1);
  EXPECT_TRUE(r.report.loop.controller_faulted);
  EXPECT_EQ(st.max_abs_torque_faulted, 0.0);
  EXPECT_EQ(st.torque_replaced, 0);  // the controller's own safe torque, not the harness's
  for (long k = 0; k < 2000; ++k) {
    const vh::CycleRecord& c = r.records[static_cast<std::size_t>(k)];
    if (k < 500) {
      ASSERT_NE(c.status, kFault) << "cycle " << k;
      continue;
    }
    ASSERT_EQ(c.status, kFault) << "cycle " << k;
    for (float t : c.torque) {
      ASSERT_TRUE(std::isfinite(t));
      ASSERT_EQ(t, 0.0f);
    }
  }
  EXPECT_TRUE(std::isnan(r.records[500].q[1]));
  EXPECT_TRUE(r.records[500].flags & vh::kInjectedNan);
  EXPECT_NE(r.report.reaction().find("latched kFault at cycle 500"), std::string::npos) << r.report.reaction();
  EXPECT_NE(r.report.reaction().find("kept the loop running"), std::string::npos);
  std::ostringstream json;
  vh::write_json(r.report, json);
  EXPECT_NE(json.str().find("\"first_fault_cycle\": 500"), std::string::npos);
  EXPECT_NE(json.str().find("\"torques_finite\": true"), std::string::npos);
}

TEST_P(InjectedNan, HaltsTheLoopUnderOnFaultHalt) {
  vh::HarnessOptions o = short_run(GetParam(), 2000);
  o.inject_nan_at_s = 0.02;  // cycle 200
  o.on_fault = vh::FaultReaction::kHalt;
  const vh::HarnessRun r = run(o);
  EXPECT_EQ(r.report.loop.halt_reason, vh::HaltReason::kControllerFault);
  EXPECT_EQ(r.report.loop.halt_cycle, 200);
  EXPECT_EQ(r.report.loop.executed, 201);
  expect_consistent(r);
  EXPECT_NE(r.report.reaction().find("halted the loop"), std::string::npos) << r.report.reaction();
}

INSTANTIATE_TEST_SUITE_P(Loop, InjectedNan,
                         ::testing::Values(vh::ControllerKind::kPd, vh::ControllerKind::kExFast,
                                           vh::ControllerKind::kPdFeedforward),
                         [](const auto& param_info) { return std::string(vh::to_string(param_info.param)); });

TEST(InjectedSpike, BeyondThePlausibleRangeIsAFault) {
  vh::HarnessOptions o = short_run(vh::ControllerKind::kExFast, 1000);
  o.inject_spike_at_s = 0.03;
  o.spike_value = 10.0;  // rad: beyond max_joint_angle
  const vh::HarnessRun r = run(o);
  EXPECT_EQ(r.report.stats.first_fault_cycle, 300);
  EXPECT_TRUE(r.records[300].flags & vh::kInjectedSpike);
  EXPECT_EQ(r.report.stats.max_abs_torque_faulted, 0.0);
}

TEST(InjectedSpike, APlausibleSpikeIsNoFault) {
  vh::HarnessOptions o = short_run(vh::ControllerKind::kExFast, 1000);
  o.inject_spike_at_s = 0.03;
  o.spike_value = 0.01;
  const vh::HarnessRun r = run(o);
  EXPECT_EQ(r.report.stats.fault_cycles, 0);
  EXPECT_EQ(r.report.stats.injected_cycles, 1);
  expect_consistent(r);
}

TEST(InjectedOverrun, IsADeadlineMissAndTheSkipPolicyDropsPeriods) {
  vh::HarnessOptions o = short_run(vh::ControllerKind::kExFast, 1000);
  o.inject_overrun_at_cycle = 400;
  o.overrun_us = 500;
  const vh::HarnessRun r = run(o);
  expect_consistent(r);
  const vh::CycleRecord& c = r.records[400];
  EXPECT_GE(c.tet_ns, 500'000);
  EXPECT_TRUE(c.flags & vh::kInjectedOverrun);
  EXPECT_TRUE(c.flags & vh::kDeadlineMiss);
  EXPECT_TRUE(c.flags & vh::kOverrun);
  EXPECT_GE(c.skipped, 4);  // 500 µs of work in a 100 µs period
  EXPECT_EQ(r.records[401].release_ns - c.release_ns, 100'000LL * (c.skipped + 1));
  EXPECT_GE(r.report.stats.deadline_misses, 1);
  EXPECT_GE(r.report.stats.skipped_periods, 4);
  EXPECT_GE(r.report.stats.utilisation_max, 5.0);
}

TEST(InjectedOverrun, TheCatchUpPolicyKeepsEveryRelease) {
  vh::HarnessOptions o = short_run(vh::ControllerKind::kPd, 1000);
  o.inject_overrun_at_cycle = 400;
  o.overrun_us = 500;
  o.overrun_policy = vh::OverrunPolicy::kCatchUp;
  const vh::HarnessRun r = run(o);
  expect_consistent(r);
  EXPECT_EQ(r.report.stats.skipped_periods, 0);
  for (long k = 1; k < 1000; ++k) {
    ASSERT_EQ(r.records[static_cast<std::size_t>(k)].release_ns - r.records[static_cast<std::size_t>(k - 1)].release_ns,
              100'000);
  }
  EXPECT_TRUE(r.records[400].flags & vh::kDeadlineMiss);
  // The next cycle starts late on its own release: at least the rest of the busy wait.
  EXPECT_GE(r.records[401].latency_ns, 300'000);
}

TEST(HaltAfterMisses, StopsTheLoopAndSaysSo) {
  vh::HarnessOptions o = short_run(vh::ControllerKind::kNone, 2000);
  o.inject_overrun_at_cycle = 300;
  o.overrun_us = 400;
  o.halt_after_misses = 1;
  const vh::HarnessRun r = run(o);
  EXPECT_EQ(r.report.loop.halt_reason, vh::HaltReason::kDeadlineMisses);
  EXPECT_LE(r.report.loop.halt_cycle, 300);  // a noisy machine may miss earlier on its own
  EXPECT_EQ(r.report.loop.executed, r.report.loop.halt_cycle + 1);
  expect_consistent(r);
  EXPECT_NE(r.report.reaction().find("consecutive deadline misses"), std::string::npos);
}

namespace {

// The loop's parts, built as run_harness builds them: the kind's defaults through the spec
// path (make_run_setup), the harness's scenario.
vh::HarnessOptions options_for(vh::ControllerKind kind) {
  vh::HarnessOptions o;
  o.controller = kind;
  o.controller_kind = vh::to_string(kind);
  return o;
}

struct Rig {
  veloce::Model model;
  veloce::PointToPointTrajectory reference;
  vh::RunSetup run;
  std::vector<vh::CycleRecord> records;

  Rig(vh::ControllerKind kind, long cycles)
      : reference(vh::harness_scenario(model, static_cast<double>(cycles) * 1e-4)),
        run(vh::make_run_setup(options_for(kind))),
        records(static_cast<std::size_t>(cycles)) {
    run.plant->reset(reference.sample(0.0).X);
    run.controller.controller->reset();
  }
  vh::LoopParts parts() {
    vh::LoopParts p;
    p.controller = run.controller.controller.get();
    p.plant = run.controller.uses_plant ? run.plant.get() : nullptr;
    p.reference = &reference;
    return p;
  }
};

}  // namespace

class NoAllocation : public ::testing::TestWithParam<vh::ControllerKind> {};

TEST_P(NoAllocation, InTheLoopIncludingFaultsAndOverruns) {
  constexpr long kCycles = 1500;
  Rig rig(GetParam(), kCycles);
  vh::LoopConfig config;
  config.cycles = kCycles;
  config.overrun_policy = vh::OverrunPolicy::kSkip;
  config.faults.overrun_cycle = 200;
  config.faults.overrun_ns = 300'000;
  if (GetParam() != vh::ControllerKind::kNone) {
    config.faults.spike_cycle = 400;
    config.faults.spike_value = 0.01;
    config.faults.nan_cycle = 1000;  // the fault path too
    config.faults.joint = 3;
  }
  const vh::LoopParts parts = rig.parts();
  vh::LoopResult result;
  long allocations = -1;
  {
    veloce::testing::AllocationCounter counter;
    result = vh::run_loop(config, parts, rig.records.data());
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(result.executed, kCycles);
  if (GetParam() != vh::ControllerKind::kNone) {
    EXPECT_EQ(rig.records[1000].status, kFault);
  }
}

TEST(NoAllocation, TheCounterSeesAnAllocation) {
  veloce::testing::AllocationCounter counter;
  std::vector<double>* v = new std::vector<double>(1000);
  delete v;
  EXPECT_GE(counter.count(), 2);
}

INSTANTIATE_TEST_SUITE_P(Loop, NoAllocation,
                         ::testing::Values(vh::ControllerKind::kNone, vh::ControllerKind::kPd, vh::ControllerKind::kExFast),
                         [](const auto& param_info) { return std::string(vh::to_string(param_info.param)); });

TEST(RunLoop, MissingPartsRunNothing) {
  vh::LoopConfig config;
  config.cycles = 10;
  vh::CycleRecord records[10];
  EXPECT_EQ(vh::run_loop(config, vh::LoopParts{}, records).executed, 0);
}

TEST(HarnessMain, WritesTheReportAndTheDump) {
  const std::string dir = ::testing::TempDir();
  const std::string json = dir + "veloce_harness_test.json", dump = dir + "veloce_harness_test.csv";
  const std::vector<std::string> args = {"veloce-rt-harness", "--controller", "pd", "--cycles", "500",
                                         "--priority", "0", "--cpu-dma-latency", "-1", "--json", json,
                                         "--dump", dump};
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  std::ostringstream out, err;
  ASSERT_EQ(vh::harness_main(static_cast<int>(argv.size()), argv.data(), out, err), 0) << err.str();
  EXPECT_NE(out.str().find("controller pd, 500 of 500 cycles"), std::string::npos) << out.str();
  std::ifstream j(json), d(dump);
  ASSERT_TRUE(j && d);
  std::stringstream js;
  js << j.rdbuf();
  EXPECT_NE(js.str().find("\"executed\": 500"), std::string::npos);
  EXPECT_EQ(js.str().back(), '\n');
  long lines = 0;
  std::string line;
  while (std::getline(d, line)) ++lines;
  EXPECT_EQ(lines, 501);
  std::remove(json.c_str());
  std::remove(dump.c_str());
}

TEST(HarnessMain, AHaltedRunExitsFour) {
  const char* argv[] = {"veloce-rt-harness", "--controller", "none", "--cycles", "500", "--priority", "0",
                        "--cpu-dma-latency", "-1", "--inject-overrun-at-cycle", "100", "--overrun-us", "400",
                        "--halt-after-misses", "1", "--quiet"};
  std::ostringstream out, err;
  EXPECT_EQ(vh::harness_main(16, argv, out, err), static_cast<int>(vh::ExitCode::kHalted)) << err.str();
  EXPECT_TRUE(out.str().empty());
}
