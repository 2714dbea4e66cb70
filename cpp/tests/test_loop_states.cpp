// The loop's own states (loop_states.hpp): a recording holds every period of the loop, a replay
// of it is the loop's own computation again (its torques drive a fresh plant through the same
// measurements), and the quantiles are nearest rank. Speed itself is measured by the benchmarks
// (bench_controllers' BM_ExFastLoopStates, veloce-rt timing), never asserted here.

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <veloce/error.hpp>
#include <veloce/ex_fast_nmpc_pd.hpp>
#include <veloce/loop_states.hpp>
#include <veloce/plant.hpp>

namespace {

using namespace veloce;

TEST(StepTimeQuantiles, AreNearestRank) {
  std::vector<double> v;
  for (int i = 1000; i >= 1; --i) v.push_back(i);  // unsorted on purpose
  const StepTimeQuantiles q = step_time_quantiles(v);
  EXPECT_EQ(q.count, 1000);
  EXPECT_EQ(q.median, 500.0);  // rank ⌈0.5 · 1000⌉ = 500
  EXPECT_EQ(q.p99, 990.0);
  EXPECT_EQ(q.p999, 999.0);
  EXPECT_EQ(q.max, 1000.0);
  const StepTimeQuantiles one = step_time_quantiles({7.0});
  EXPECT_EQ(one.median, 7.0);
  EXPECT_EQ(one.p999, 7.0);
  EXPECT_EQ(step_time_quantiles({}).count, 0);
}

TEST(LoopScenario, NamesAndSetups) {
  EXPECT_STREQ(to_string(LoopScenario::kPaper), "paper");
  EXPECT_STREQ(to_string(LoopScenario::kFastPickAndPlace), "fast_pick_and_place");
  EXPECT_STREQ(to_string(LoopScenario::kRealistic), "realistic");
  EXPECT_FALSE(loop_scenario(LoopScenario::kPaper).plant.one_period_delay);
  EXPECT_TRUE(loop_scenario(LoopScenario::kRealistic).plant.one_period_delay);
  EXPECT_DOUBLE_EQ(loop_scenario(LoopScenario::kFastPickAndPlace).reference.timing().move_time,
                   kFastPickAndPlaceMoveTime);
}

class EveryScenario : public ::testing::TestWithParam<LoopScenario> {};

// Every period is recorded at its time k T_e, with the loop's compute_us beside it.
TEST_P(EveryScenario, TheRecordingHoldsEveryPeriod) {
  ExFastNmpcPdSettings s;
  s.cost.horizon = 5;
  const LoopRecording rec = record_loop_scenario(GetParam(), s, 0.05);
  ASSERT_EQ(rec.steps.size(), 500u);
  EXPECT_EQ(rec.compute_us.size(), rec.steps.size());
  EXPECT_FALSE(rec.end.trip.tripped());
  for (std::size_t k = 0; k < rec.steps.size(); ++k) {
    ASSERT_EQ(rec.steps[k].t, static_cast<double>(k) * kDefaultPeriod);
    ASSERT_GE(rec.compute_us[k], 0.0);
  }
}

// The replay is what the benchmark times only if it repeats the loop's computation: the
// replayed torques, applied to a fresh plant of the scenario, give back every recorded
// measurement bit for bit.
TEST_P(EveryScenario, AReplayRepeatsTheLoop) {
  const ExFastNmpcPdSettings s;
  const LoopRecording rec = record_loop_scenario(GetParam(), s, 0.1);
  const LoopScenarioSetup setup = loop_scenario(GetParam());
  Plant plant(Params{}, setup.plant);
  plant.reset(setup.reference.sample(0.0).X);
  ExFastNmpcPd controller(Model{}, s);
  for (int replay = 0; replay < 2; ++replay) {  // and again after a reset
    controller.reset();
    for (const RecordedStep& step : rec.steps) {
      Vec4 torque;
      StepInfo info;
      timed_replay_step(controller, setup.reference, step, torque, info);
      if (replay > 0) continue;
      ASSERT_EQ(plant.measured_position(), step.measurement.q) << "t = " << step.t;
      ASSERT_EQ(plant.measured_velocity(), step.measurement.qd) << "t = " << step.t;
      plant.step(torque);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(LoopStates, EveryScenario, ::testing::ValuesIn(kLoopScenarios),
                         [](const auto& p) { return std::string(to_string(p.param)); });

TEST(TimeLoopStates, ReplaysEveryStepOfTheLoop) {
  ExFastNmpcPdSettings s;
  s.cost.horizon = 5;
  const LoopStateTiming t = time_loop_states(LoopScenario::kRealistic, s, 0.02, 3);
  EXPECT_EQ(t.scenario, LoopScenario::kRealistic);
  EXPECT_EQ(t.horizon, 5);
  EXPECT_NEAR(t.duration, 0.02, 1e-12);
  EXPECT_FALSE(t.tripped);
  EXPECT_EQ(t.replays, 3);
  EXPECT_EQ(t.closed_loop.count, 200);
  EXPECT_EQ(t.replay.count, 600);
  for (const StepTimeQuantiles& q : {t.closed_loop, t.replay}) {  // ordered, not a speed bound
    EXPECT_LE(q.median, q.p99);
    EXPECT_LE(q.p99, q.p999);
    EXPECT_LE(q.p999, q.max);
  }
}

TEST(TimeLoopStates, RefusesABadDurationOrReplayCount) {
  const ExFastNmpcPdSettings s;
  EXPECT_THROW(time_loop_states(LoopScenario::kPaper, s, 0.0, 1), InvalidArgument);
  EXPECT_THROW(time_loop_states(LoopScenario::kPaper, s, std::nan(""), 1), InvalidArgument);
  EXPECT_THROW(time_loop_states(LoopScenario::kPaper, s, 0.01, 0), InvalidArgument);
  ExFastNmpcPdSettings bad;
  bad.cost.horizon = 0;
  EXPECT_THROW(time_loop_states(LoopScenario::kPaper, bad, 0.01, 1), InvalidArgument);
}

}  // namespace
