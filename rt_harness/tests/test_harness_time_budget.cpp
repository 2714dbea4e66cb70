// The harness's default solver time budget (time_budget.hpp, docs/harness.md "The solver's
// time budget"): 40 % of the period unless the user sets one, an explicit 0 turning it off,
// the report stating the budget used and its source, and, with an injected clock, steps that
// stop at the default budget with TIME_LIMIT within it.

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include <veloce/ex_fast_nmpc_pd.hpp>
#include <veloce/fast_gradient_solver.hpp>
#include <veloce/plant.hpp>

#include <veloce/harness/controllers.hpp>
#include <veloce/harness/harness.hpp>
#include <veloce/harness/options.hpp>
#include <veloce/harness/report.hpp>
#include <veloce/harness/scenario.hpp>
#include <veloce/harness/time_budget.hpp>

#include "harness_test_support.hpp"

namespace vh = veloce::harness;

namespace {

vh::HarnessOptions exfast() {
  vh::HarnessOptions o;
  o.controller_given = true;
  return o;
}

const veloce::ExFastNmpcPd& exfast_of(const vh::RunSetup& run) {
  const auto* c = dynamic_cast<const veloce::ExFastNmpcPd*>(run.controller.controller.get());
  EXPECT_NE(c, nullptr);
  return *c;
}

std::string write_config(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

}  // namespace

TEST(HarnessTimeBudget, TheDefaultIsFortyPercentOfThePeriod) {
  vh::HarnessOptions o = exfast();
  vh::RunSetup run = vh::make_run_setup(o);
  EXPECT_TRUE(run.controller.time_budget.applies);
  EXPECT_DOUBLE_EQ(run.controller.time_budget.us, 40.0);
  EXPECT_EQ(run.controller.time_budget.source, "default");
  EXPECT_DOUBLE_EQ(exfast_of(run).settings().solver.time_budget_us, 40.0);
  // It follows the period: 200 µs → 80 µs.
  o.period_us = 200;
  run = vh::make_run_setup(o);
  EXPECT_DOUBLE_EQ(exfast_of(run).settings().solver.time_budget_us, 80.0);
  EXPECT_DOUBLE_EQ(vh::default_time_budget_us(200), 80.0);
  // The library's own default stays "no budget": only the harness has a deadline.
  EXPECT_EQ(veloce::FastGradientSettings{}.time_budget_us, 0.0);
}

TEST(HarnessTimeBudget, AnExplicitValueReplacesItAndZeroTurnsItOff) {
  vh::HarnessOptions o = exfast();
  o.time_budget_given = true;
  o.time_budget_us = 0.0;
  vh::RunSetup run = vh::make_run_setup(o);
  EXPECT_EQ(exfast_of(run).settings().solver.time_budget_us, 0.0);
  EXPECT_EQ(run.controller.time_budget.source, "--time-budget-us");

  o = exfast();
  o.controller_settings = "time_budget_us=0";
  run = vh::make_run_setup(o);
  EXPECT_EQ(exfast_of(run).settings().solver.time_budget_us, 0.0);
  EXPECT_EQ(run.controller.time_budget.source, "--controller");

  // By the C++ path too, and the spec goes on top of the option.
  o = exfast();
  o.time_budget_given = true;
  o.time_budget_us = 5.0;
  o.controller_settings = "solver.time_budget_us=7";
  run = vh::make_run_setup(o);
  EXPECT_DOUBLE_EQ(exfast_of(run).settings().solver.time_budget_us, 7.0);
  EXPECT_EQ(run.controller.time_budget.source, "--controller");

  // A config's value, flat or in its [solver] table, and --time-budget-us over it.
  o = exfast();
  o.config_path = write_config("budget_flat.toml", "[controller]\nkind = 'exfast'\ntime_budget_us = 0.0\n");
  run = vh::make_run_setup(o);
  EXPECT_EQ(exfast_of(run).settings().solver.time_budget_us, 0.0);
  EXPECT_EQ(run.controller.time_budget.source, "--config " + o.config_path);
  o.config_path = write_config("budget_table.toml", "[controller]\nkind = 'exfast'\n[controller.solver]\ntime_budget_us = 12.5\n");
  run = vh::make_run_setup(o);
  EXPECT_DOUBLE_EQ(exfast_of(run).settings().solver.time_budget_us, 12.5);
  EXPECT_EQ(run.controller.time_budget.source, "--config " + o.config_path);
  o.time_budget_given = true;
  o.time_budget_us = 3.0;
  run = vh::make_run_setup(o);
  EXPECT_DOUBLE_EQ(exfast_of(run).settings().solver.time_budget_us, 3.0);
  EXPECT_EQ(run.controller.time_budget.source, "--time-budget-us");

  // A config without the key keeps the default.
  o = exfast();
  o.config_path = write_config("budget_none.toml", "[controller]\nkind = 'exfast'\nhorizon = 2\n");
  run = vh::make_run_setup(o);
  EXPECT_DOUBLE_EQ(exfast_of(run).settings().solver.time_budget_us, 40.0);
  EXPECT_EQ(run.controller.time_budget.source, "default");
}

TEST(HarnessTimeBudget, KindsWithoutTheSettingHaveNone) {
  for (const char* name : {"pd", "nlopt", "none"}) {
    vh::HarnessOptions o;
    const vh::ControllerKindInfo* info = vh::find_controller_kind(name);
    ASSERT_NE(info, nullptr);
    o.controller = info->kind;
    o.controller_kind = info->name;
    o.controller_given = true;
    const vh::RunSetup run = vh::make_run_setup(o);
    EXPECT_FALSE(run.controller.time_budget.applies) << name;
    EXPECT_EQ(run.controller.time_budget.source, "") << name;
  }
}

TEST(HarnessTimeBudget, TheReportStatesTheBudgetItUsed) {
  std::ostringstream warnings;
  vh::HarnessOptions o = vh::testing::short_run(vh::ControllerKind::kExFast, 200);
  const vh::HarnessRun run = vh::run_harness(o, warnings, vh::testing::accepting_calls());
  std::ostringstream json, summary;
  vh::write_json(run.report, json);
  vh::write_summary(run.report, summary);
  const std::string text = json.str();
  const std::size_t at = text.find(R"("time_budget": {)");
  ASSERT_NE(at, std::string::npos) << text;
  const std::string object = text.substr(at, text.find('}', at) - at);
  EXPECT_NE(object.find(R"("us": 40,)"), std::string::npos) << object;
  EXPECT_NE(object.find(R"("source": "default",)"), std::string::npos) << object;
  EXPECT_NE(object.find(R"("default_fraction_of_period": 0.4)"), std::string::npos) << object;
  EXPECT_NE(summary.str().find("solver time budget: 40 us (default: 40 % of the period)"), std::string::npos)
      << summary.str();

  o.time_budget_given = true;
  o.time_budget_us = 0.0;
  const vh::HarnessRun off = vh::run_harness(o, warnings, vh::testing::accepting_calls());
  std::ostringstream off_summary;
  vh::write_summary(off.report, off_summary);
  EXPECT_NE(off_summary.str().find("solver time budget: none (--time-budget-us)"), std::string::npos)
      << off_summary.str();

  const vh::HarnessRun pd = vh::run_harness(vh::testing::short_run(vh::ControllerKind::kPd, 10), warnings,
                                            vh::testing::accepting_calls());
  std::ostringstream pd_json;
  vh::write_json(pd.report, pd_json);
  EXPECT_NE(pd_json.str().find(R"("time_budget": null)"), std::string::npos);
}

namespace {

// A machine where every reading of the solver's clock finds kTickUs more elapsed: each
// linearization (one reading after it) appears to take kTickUs. The solver reads the clock at
// the start of a solve and after each linearization.
constexpr double kTickUs = 25.0;
double g_now_us = 0.0;
double g_first_read_us = -1.0;  // the first reading of the current step; < 0: none yet
double ticking_clock() noexcept {
  g_now_us += kTickUs;
  if (g_first_read_us < 0.0) g_first_read_us = g_now_us;
  return g_now_us;
}

}  // namespace

// With 25 µs per linearization the default 40 µs budget holds the first one but not a second
// (25 + 25 > 40): a step that is not optimal at its warm start stops with TIME_LIMIT and its
// warm start's decision, and by the injected clock every step's solver ends within the budget.
TEST(HarnessTimeBudget, StepsStopWithTimeLimitWithinTheDefaultBudgetOnAFakeClock) {
  vh::HarnessOptions o = exfast();
  o.controller_settings = "horizon=5";
  vh::RunSetup run = vh::make_run_setup(o);
  auto& c = dynamic_cast<veloce::ExFastNmpcPd&>(*run.controller.controller);
  const double budget = c.settings().solver.time_budget_us;
  ASSERT_DOUBLE_EQ(budget, 40.0);
  static_cast<veloce::FastGradientSolver&>(c.solver()).set_clock(&ticking_clock);

  const veloce::Model model;
  const veloce::PointToPointTrajectory reference = vh::harness_scenario(model, 0.3);
  veloce::Plant& plant = *run.plant;
  plant.reset(reference.sample(0.0).X, veloce::Vec4::Zero());
  c.reset();
  int limited = 0, ok = 0, steps = 0;
  double longest_us = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const double t = k * plant.options().period;
    const veloce::Measurement m{plant.measured_position(), plant.measured_velocity()};
    veloce::Vec4 torque;
    g_first_read_us = -1.0;
    const veloce::StepInfo info = c.step(m, reference, t, torque);
    ++steps;
    if (g_first_read_us >= 0.0) longest_us = std::max(longest_us, g_now_us - g_first_read_us);
    if (info.status == veloce::ControllerStatus::kTimeLimit) {
      ++limited;
      EXPECT_TRUE(torque.allFinite());
    }
    ok += info.status == veloce::ControllerStatus::kOk ? 1 : 0;
    ASSERT_NE(info.status, veloce::ControllerStatus::kSolverFailure) << "step " << k;
    ASSERT_EQ(plant.step(torque).status, veloce::ModelStatus::kOk) << "step " << k;
  }
  EXPECT_GT(limited, 100) << "of " << steps << " steps";
  EXPECT_EQ(limited + ok, steps);  // no step ran to the linearization cap or failed instead
  EXPECT_LE(longest_us, budget);   // in time: no step's solver ran past the budget
}
