// The time-scaling governor in the real-time loop (--time-scaling, docs/harness.md "Time
// scaling"): an infeasible fast pick-and-place on the realistic robot with ±8 N m trips the
// drives without it and is covered without a trip with it, allocation-free, where simulate()
// covers it; the report's time_scaling object carries the governor's figures, and says
// enabled false without it; the settings come from the controller and the config's
// [time_scaling] table.
//
// The loop sleeps to real release times, but nothing tested here depends on them: the
// controller (pd_ff) and the governor see the plant's own clock, which advances one period per
// executed cycle whatever the wall clock does (overruns and skips included).

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <veloce/model.hpp>
#include <veloce/pd_feedforward.hpp>
#include <veloce/plant.hpp>
#include <veloce/simulation.hpp>
#include <veloce/time_scaling.hpp>
#include <veloce/trajectory.hpp>

#include <veloce/harness/controllers.hpp>
#include <veloce/harness/cycle_record.hpp>
#include <veloce/harness/harness.hpp>
#include <veloce/harness/loop.hpp>
#include <veloce/harness/options.hpp>
#include <veloce/harness/report.hpp>
#include <veloce/harness/settings_io.hpp>

#include "alloc_counter.hpp"
#include "harness_test_support.hpp"

namespace vh = veloce::harness;
using veloce::Vec4;
using veloce::harness::testing::json_number;
using veloce::harness::testing::json_value;

namespace {

constexpr double kPeriod = 1e-4;  // the harness's default 100 µs

// One pick-and-place cycle of 0.15 s moves (5.2 g): its nominal torque is far above 8 N m.
veloce::PointToPointTrajectory fast_cycle() {
  veloce::PickAndPlaceOptions o;
  o.cycles = 1;
  o.dwell = 0.1;
  return veloce::pick_and_place(veloce::Model{}, 0.15, o);
}

veloce::PlantOptions realistic() {
  veloce::PlantOptions o = veloce::PlantOptions::realistic(1);  // 3° following-error trip
  o.period = kPeriod;
  return o;
}

// The run's pieces, reset as run_harness resets them.
struct FastRun {
  veloce::PointToPointTrajectory path = fast_cycle();
  veloce::Plant plant{veloce::Params{}, realistic()};
  veloce::PdFeedforwardController controller;  // the harness's pd_ff: output saturation ±8 N m
  long path_cycles = std::lround(path.duration() / kPeriod);

  FastRun() {
    plant.reset(path.sample(0.0).X, Vec4::Zero());
    controller.reset();
  }
};

vh::LoopConfig config_for(long cycles, long path_cycles = 0) {
  vh::LoopConfig c;
  c.period_ns = 100'000;
  c.cycles = cycles;
  c.path_cycles = path_cycles;
  c.start_delay_ns = 0;
  return c;
}

std::string write_config(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

}  // namespace

TEST(HarnessTimeScaling, WithoutTheGovernorTheFastCycleTrips) {
  FastRun run;
  std::vector<vh::CycleRecord> records(static_cast<std::size_t>(run.path_cycles));
  const vh::LoopParts parts{&run.controller, &run.plant, &run.path};
  const vh::LoopResult result = vh::run_loop(config_for(run.path_cycles), parts, records.data());
  EXPECT_EQ(result.halt_reason, vh::HaltReason::kFollowingErrorTrip);
  EXPECT_LT(result.executed, run.path_cycles);
  EXPECT_FALSE(result.time_scaling.enabled);
}

TEST(HarnessTimeScaling, WithTheGovernorTheLoopCoversTheFastCycleWithoutATripOrAnAllocation) {
  FastRun run;
  veloce::TimeScalingSettings settings;
  settings.torque_limit = 8.0;  // the pd_ff's output saturation, as make_run_setup takes it
  veloce::TimeScaling governor(run.path, run.plant.nominal_model(), kPeriod, settings);
  governor.reset();
  const long max_cycles = std::lround(static_cast<double>(run.path_cycles) * settings.max_time_factor);
  std::vector<vh::CycleRecord> records(static_cast<std::size_t>(max_cycles));
  std::vector<double> path_times(static_cast<std::size_t>(max_cycles), -1.0);
  vh::LoopParts parts{&run.controller, &run.plant, &run.path};
  parts.governor = &governor;
  parts.path_times = path_times.data();
  vh::LoopResult result;
  long allocations = -1;
  {
    veloce::testing::AllocationCounter counter;  // the governor's advance() and its sums included
    result = vh::run_loop(config_for(max_cycles, run.path_cycles), parts, records.data());
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(result.halt_reason, vh::HaltReason::kNone) << vh::to_string(result.halt_reason);
  EXPECT_FALSE(result.trip.tripped()) << "joint " << result.trip.joint << " " << result.trip.following_error;
  const veloce::TimeScalingMetrics& ts = result.time_scaling;
  ASSERT_TRUE(ts.enabled);
  EXPECT_TRUE(ts.completed);
  EXPECT_GT(result.executed, run.path_cycles) << "slowed down: more cycles than the path's";
  EXPECT_LT(result.executed, max_cycles);
  EXPECT_NEAR(ts.nominal_duration_s, run.path.duration(), 1e-9);
  EXPECT_NEAR(ts.time_lost_s, static_cast<double>(result.executed - run.path_cycles) * kPeriod, 1e-12);
  EXPECT_GT(ts.time_lost_s, 0.0);
  EXPECT_LT(ts.min_path_speed, 1.0);
  EXPECT_GT(ts.min_path_speed, 0.0);
  EXPECT_GT(ts.slowed_share, 0.0);
  EXPECT_LT(ts.slowed_share, 1.0);
  EXPECT_GE(ts.saturated_share, 0.0);
  EXPECT_LE(ts.saturated_share, ts.slowed_share);
  EXPECT_EQ(ts.holding_steps, 0);
  EXPECT_GT(ts.planned_duration_s, ts.nominal_duration_s);
  EXPECT_LE(ts.time_optimal_duration_s, ts.planned_duration_s);
  EXPECT_GE(ts.time_optimal_duration_s, ts.nominal_duration_s);
  // The run took about the governor's own plan (the margin is the feedback's, not lost time).
  EXPECT_NEAR(ts.nominal_duration_s + ts.time_lost_s, ts.planned_duration_s, 0.05 * ts.planned_duration_s);
  EXPECT_TRUE(std::isfinite(ts.compute_p50_us));
  EXPECT_LE(ts.compute_p50_us, ts.compute_p99_us);
  EXPECT_LE(ts.compute_p99_us, ts.compute_max_us);
  // The path time of every cycle: from 0, increasing, up to the path's end.
  EXPECT_EQ(path_times[0], 0.0);
  for (long k = 1; k < result.executed; ++k) {
    ASSERT_GE(path_times[static_cast<std::size_t>(k)], path_times[static_cast<std::size_t>(k - 1)]) << k;
  }
  EXPECT_LE(path_times[static_cast<std::size_t>(result.executed - 1)], run.path.duration());
  EXPECT_GT(path_times[static_cast<std::size_t>(result.executed - 1)], run.path.duration() - 2 * kPeriod);

  // simulate() runs the same closed loop with the same governor: the same run, give or take
  // the last bits of the plant's summed clock against k T_e.
  FastRun sim;
  veloce::SimulationOptions so;
  so.time_scaling = settings;
  const veloce::SimulationLog log = veloce::simulate(sim.controller, sim.path, sim.plant, so);
  ASSERT_FALSE(log.tripped) << log.error;
  EXPECT_NEAR(static_cast<double>(result.executed), static_cast<double>(log.simulated_steps), 2.0);
  EXPECT_NEAR(ts.min_path_speed, log.time_scaling.min_path_speed, 1e-6);

  // The report's time_scaling object carries the figures.
  vh::Report report;
  report.loop = result;
  report.time_scaling.enabled = true;
  report.time_scaling.settings = settings;
  report.time_scaling.torque_limit_source = "controller";
  report.time_scaling.path_cycles = run.path_cycles;
  report.time_scaling.max_cycles = max_cycles;
  report.time_scaling.reference_duration_s = run.path.duration();
  std::ostringstream out, summary;
  vh::write_json(report, out);
  const std::string json = out.str();
  EXPECT_EQ(json_value(json, "time_scaling", "enabled"), "true") << json;
  EXPECT_EQ(json_value(json, "time_scaling", "completed"), "true");
  EXPECT_EQ(json_value(json, "time_scaling", "torque_limit_source"), "\"controller\"");
  EXPECT_DOUBLE_EQ(json_number(json, "time_scaling", "torque_limit"), 8.0);
  EXPECT_DOUBLE_EQ(json_number(json, "time_scaling", "min_path_speed"), ts.min_path_speed);
  EXPECT_LT(json_number(json, "time_scaling", "min_path_speed"), 1.0);
  EXPECT_DOUBLE_EQ(json_number(json, "time_scaling", "slowed_share"), ts.slowed_share);
  EXPECT_DOUBLE_EQ(json_number(json, "time_scaling", "saturated_share"), ts.saturated_share);
  EXPECT_EQ(json_value(json, "time_scaling", "holding_steps"), "0");
  EXPECT_GT(json_number(json, "time_scaling", "time_lost_s"), 0.0);
  EXPECT_DOUBLE_EQ(json_number(json, "time_scaling", "reference_duration_s"), run.path.duration());
  EXPECT_DOUBLE_EQ(json_number(json, "time_scaling", "planned_duration_s"), ts.planned_duration_s);
  EXPECT_DOUBLE_EQ(json_number(json, "time_scaling", "time_optimal_duration_s"), ts.time_optimal_duration_s);
  EXPECT_EQ(json_value(json, "time_scaling", "path_cycles"), std::to_string(run.path_cycles));
  EXPECT_DOUBLE_EQ(json_number(json, "step_us", "median"), ts.compute_p50_us);
  EXPECT_DOUBLE_EQ(json_number(json, "step_us", "p99"), ts.compute_p99_us);
  EXPECT_DOUBLE_EQ(json_number(json, "step_us", "max"), ts.compute_max_us);
  // Every field of TimeScalingMetrics' list is in the object, with the loop's value written as
  // the report writes numbers (SimResult.time_scaling has the same keys: test_result_fields.py).
  int fields = 0;
  visit_fields(ts, [&](const char* name, const auto& member, const veloce::FieldDoc&) {
    EXPECT_EQ(json_value(json, "time_scaling", name), vh::fields_json(member)) << name;
    ++fields;
  });
  EXPECT_GT(fields, 0);
  vh::write_summary(report, summary);
  EXPECT_NE(summary.str().find("time scaling: " + std::to_string(run.path_cycles) + " cycles of path covered"),
            std::string::npos)
      << summary.str();
}

TEST(HarnessTimeScaling, TheReportSaysEnabledFalseWithoutTheFlag) {
  std::ostringstream warnings;
  const vh::HarnessRun run = vh::run_harness(vh::testing::short_run(vh::ControllerKind::kPdFeedforward, 200), warnings,
                                             vh::testing::accepting_calls());
  std::ostringstream json;
  vh::write_json(run.report, json);
  EXPECT_NE(json.str().find("\"time_scaling\": {\n    \"enabled\": false\n  }"), std::string::npos) << json.str();
  EXPECT_EQ(json_value(json.str(), "config", "time_scaling"), "false");
  EXPECT_EQ(run.report.loop.executed, 200);
}

TEST(HarnessTimeScaling, TheFlagRunsTheGovernorAndReportsIt) {
  std::ostringstream warnings;
  vh::HarnessOptions o = vh::testing::short_run(vh::ControllerKind::kPdFeedforward, 2000);
  o.time_scaling = true;
  const vh::HarnessRun run = vh::run_harness(o, warnings, vh::testing::accepting_calls());
  const vh::Report& r = run.report;
  ASSERT_TRUE(r.time_scaling.enabled);
  EXPECT_EQ(r.time_scaling.torque_limit_source, "controller");
  EXPECT_DOUBLE_EQ(r.time_scaling.settings.torque_limit, 8.0);
  EXPECT_EQ(r.time_scaling.path_cycles, 2000);
  EXPECT_EQ(r.time_scaling.max_cycles, 8000);
  EXPECT_GE(r.time_scaling.reference_duration_s, 13.0) << "the paper's scenario at least";
  EXPECT_DOUBLE_EQ(r.loop.time_scaling.nominal_duration_s, 0.2);
  EXPECT_TRUE(r.loop.time_scaling.enabled);
  // The paper's scenario (0.5 s moves) is within the limit: the run is the path's, cycle for cycle.
  EXPECT_EQ(r.loop.halt_reason, vh::HaltReason::kNone);
  EXPECT_TRUE(r.loop.time_scaling.completed);
  EXPECT_EQ(r.loop.executed, 2000);
  EXPECT_EQ(r.loop.time_scaling.min_path_speed, 1.0);
  EXPECT_EQ(r.loop.time_scaling.time_lost_s, 0.0);
  EXPECT_EQ(run.records.size(), 2000U);
  std::ostringstream json;
  vh::write_json(r, json);
  EXPECT_EQ(json_value(json.str(), "time_scaling", "enabled"), "true");
  EXPECT_EQ(json_value(json.str(), "time_scaling", "time_lost_s"), "0");
  EXPECT_EQ(json_value(json.str(), "time_scaling", "hold_at_s"), "null");
  EXPECT_NE(r.reference.find("time-scaled"), std::string::npos) << r.reference;
  // The tracking statistics compare with the governed reference (here the path itself).
  EXPECT_TRUE(std::isfinite(r.stats.q_error_rms));
  EXPECT_LT(r.stats.q_error_max, 3.0 * M_PI / 180.0);
}

TEST(HarnessTimeScaling, ItsSettingsComeFromTheControllerAndTheConfigTable) {
  // The controller's output saturation is the governor's torque limit.
  vh::HarnessOptions o;
  o.controller = vh::ControllerKind::kPdFeedforward;
  o.controller_kind = "pd_ff";
  o.controller_given = true;
  o.time_scaling = true;
  o.controller_settings = "torque_limit=6";
  vh::RunSetup run = vh::make_run_setup(o);
  ASSERT_TRUE(run.time_scaling.has_value());
  EXPECT_DOUBLE_EQ(run.controller.torque_limit, 6.0);
  EXPECT_DOUBLE_EQ(run.time_scaling->torque_limit, 6.0);
  EXPECT_EQ(run.time_scaling_torque_limit_source, "controller");
  EXPECT_DOUBLE_EQ(run.time_scaling->margin, veloce::TimeScalingSettings{}.margin);

  // Off without the flag or a table.
  o.time_scaling = false;
  EXPECT_FALSE(vh::make_run_setup(o).time_scaling.has_value());

  // A [time_scaling] table turns it on and sets any field; enabled = false keeps it off.
  o.controller_settings.clear();
  o.config_path = write_config("ts_table.toml",
                               "[controller]\nkind = 'pd_ff'\n[time_scaling]\nmargin = 0.3\nmax_time_factor = 2\n");
  run = vh::make_run_setup(o);
  ASSERT_TRUE(run.time_scaling.has_value());
  EXPECT_DOUBLE_EQ(run.time_scaling->margin, 0.3);
  EXPECT_DOUBLE_EQ(run.time_scaling->max_time_factor, 2.0);
  EXPECT_DOUBLE_EQ(run.time_scaling->torque_limit, 8.0);
  EXPECT_EQ(run.time_scaling_torque_limit_source, "controller");
  o.config_path = write_config("ts_limit.toml", "[controller]\nkind = 'pd_ff'\n[time_scaling]\ntorque_limit = 5.5\n");
  run = vh::make_run_setup(o);
  EXPECT_DOUBLE_EQ(run.time_scaling->torque_limit, 5.5);
  EXPECT_EQ(run.time_scaling_torque_limit_source, "--config " + o.config_path);
  o.config_path = write_config("ts_off.toml", "[controller]\nkind = 'pd_ff'\n[time_scaling]\nenabled = false\nmargin = 0.3\n");
  EXPECT_FALSE(vh::make_run_setup(o).time_scaling.has_value());
  o.time_scaling = true;  // the flag wins
  run = vh::make_run_setup(o);
  ASSERT_TRUE(run.time_scaling.has_value());
  EXPECT_DOUBLE_EQ(run.time_scaling->margin, 0.3);

  // Bad input names the setting and the table.
  const auto refusal = [&](const std::string& text) {
    o.config_path = write_config("ts_bad.toml", "[controller]\nkind = 'pd_ff'\n[time_scaling]\n" + text);
    try {
      vh::make_run_setup(o);
    } catch (const veloce::InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(refusal("margin = 1.5\n").find("[time_scaling]: margin must be in [0, 1)"), std::string::npos)
      << refusal("margin = 1.5\n");
  EXPECT_NE(refusal("margn = 0.1\n").find("margn"), std::string::npos) << refusal("margn = 0.1\n");
  EXPECT_NE(refusal("enabled = 1\n").find("enabled: expected true or false"), std::string::npos);
  EXPECT_NE(refusal("margin = 'a lot'\n").find("margin: expected a number"), std::string::npos);
}

TEST(HarnessTimeScaling, TheOptionIsAFlagTheBaselineRefuses) {
  const auto parse = [](std::vector<std::string> args) {
    args.insert(args.begin(), "veloce-rt-harness");
    std::vector<const char*> argv;
    for (const std::string& a : args) argv.push_back(a.c_str());
    return vh::parse_options(static_cast<int>(argv.size()), argv.data());
  };
  vh::ParseResult p = parse({"--controller", "pd_ff", "--time-scaling"});
  ASSERT_TRUE(p.ok()) << p.error;
  EXPECT_TRUE(p.options.time_scaling);
  EXPECT_FALSE(parse({"--controller", "pd_ff"}).options.time_scaling);
  EXPECT_EQ(parse({"--time-scaling=1"}).error, "--time-scaling takes no value");
  p = parse({"--controller", "none", "--time-scaling"});
  EXPECT_NE(p.error.find("--time-scaling"), std::string::npos) << p.error;
  EXPECT_NE(vh::usage().find("--time-scaling"), std::string::npos);
}

TEST(HarnessTimeScaling, TheDryRunPrintsItsSettings) {
  const std::vector<std::string> args = {"veloce-rt-harness", "--controller", "pd_ff", "--time-scaling", "--dry-run"};
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  std::ostringstream out, err;
  ASSERT_EQ(vh::harness_main(static_cast<int>(argv.size()), argv.data(), out, err), 0) << err.str();
  EXPECT_EQ(json_value(out.str(), "time_scaling", "enabled"), "true") << out.str();
  EXPECT_DOUBLE_EQ(json_number(out.str(), "time_scaling", "margin"), 0.25);
  EXPECT_EQ(json_value(out.str(), "time_scaling", "torque_limit_source"), "\"controller\"");
}

// A path whose gravity torque passes the limit partway (docs/harness.md 4c): the governor holds
// before that point, the run ends at its cap with the path not covered, and the report says why.
TEST(HarnessTimeScaling, APathTheLimitCannotHoldEndsAtTheCapAndTheReportSaysWhy) {
  const veloce::Model model;
  // Down and out: the gravity torque grows from 0.59 to 0.91 N m along the move (test_time_scaling.cpp).
  const veloce::PointToPointTrajectory path(model, {Vec4(0.0, 0.0, -0.55, 0.0), Vec4(0.15, 0.0, -0.75, 0.0)},
                                            veloce::PointToPointTiming{0.5, 0.2});
  veloce::TimeScalingSettings settings;
  settings.margin = 0.0;
  settings.torque_limit = 0.75;
  settings.max_time_factor = 3.0;  // a short cap (the test runs it in real time), past the hold
  veloce::TimeScaling governor(path, model, kPeriod, settings);
  ASSERT_FALSE(governor.feasible());
  veloce::PdFeedforwardSettings pd;
  pd.pd.torque_limit = settings.torque_limit;
  veloce::PdFeedforwardController controller(veloce::Model{}, pd);
  veloce::Plant plant;  // no trip limit: the governor, not the drives, ends this run
  plant.reset(path.sample(0.0).X, Vec4::Zero());
  controller.reset();
  governor.reset();
  const long path_cycles = std::lround(path.duration() / kPeriod);
  const long cap = std::lround(static_cast<double>(path_cycles) * settings.max_time_factor);
  std::vector<vh::CycleRecord> records(static_cast<std::size_t>(cap));
  vh::LoopParts parts{&controller, &plant, &path};
  parts.governor = &governor;
  const vh::LoopResult result = vh::run_loop(config_for(cap, path_cycles), parts, records.data());
  EXPECT_EQ(result.halt_reason, vh::HaltReason::kNone);
  EXPECT_EQ(result.executed, cap);
  const veloce::TimeScalingMetrics& ts = result.time_scaling;
  EXPECT_FALSE(ts.completed);
  EXPECT_GT(ts.holding_steps, 0);
  EXPECT_EQ(ts.min_path_speed, 0.0);
  EXPECT_TRUE(std::isnan(ts.time_lost_s));
  EXPECT_TRUE(std::isinf(ts.planned_duration_s));

  vh::Report report;
  report.loop = result;
  report.time_scaling.enabled = true;
  report.time_scaling.settings = settings;
  report.time_scaling.path_cycles = path_cycles;
  report.time_scaling.max_cycles = cap;
  report.time_scaling.feasible = governor.feasible();
  report.time_scaling.hold_at_s = governor.hold_at();
  std::ostringstream out;
  vh::write_json(report, out);
  const std::string json = out.str();
  EXPECT_EQ(json_value(json, "time_scaling", "completed"), "false");
  EXPECT_EQ(json_value(json, "time_scaling", "time_lost_s"), "null");
  EXPECT_EQ(json_value(json, "time_scaling", "planned_duration_s"), "null");
  EXPECT_EQ(json_value(json, "time_scaling", "feasible"), "false");
  EXPECT_DOUBLE_EQ(json_number(json, "time_scaling", "hold_at_s"), governor.hold_at());
  EXPECT_NE(report.reaction().find("the path was not covered in max_time_factor = 3 times its " +
                                   std::to_string(path_cycles) + " cycles"),
            std::string::npos)
      << report.reaction();
  EXPECT_NE(report.reaction().find("gravity alone exceeds it"), std::string::npos) << report.reaction();
}
