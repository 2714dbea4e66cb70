// One control step of the PD, the PD + feedforward and the Ex-Fast NMPC-PD at N_p ∈ {1, 5, 10, 20}
// and a long horizon (N_p = 20 with prediction_step_periods = 10: 20 ms of prediction), with the
// default solver (projected Gauss–Newton with fast-gradient box QPs) and, as "Legacy", Algorithm 1
// on the cost itself with the last decision as warm start (the solver before issue 10), so that
// both are measured in one run.
//
// Two kinds of input (veloce/loop_states.hpp: recorded closed loops, replayed step by step):
// - BM_PdStep … BM_ExFastLegacyStep replay one recording, the default Ex-Fast NMPC-PD (N_p = 1)
//   over the first 2 s of the paper scenario on the default plant, so that every controller and
//   setting is timed on the same inputs;
// - BM_ExFastLoopStates/scenario/N_p replays the default Ex-Fast's own closed loop at that N_p,
//   2 s of each LoopScenario (0 the paper scenario, 1 a fast pick-and-place, 2 the paper
//   scenario on the realistic robot): the states that horizon visits itself, with the loop's own
//   StepInfo::compute_us of the same run beside the replay (loop_*_ns counters).
// Each benchmark iteration is one step() call timed on its own; besides Google Benchmark's mean,
// the per-step median, p99, p99.9 and max [ns] are reported as counters (nearest rank).
//
//   build/dev/cpp/bench/bench_controllers --benchmark_counters_tabular=true
#include <cmath>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <benchmark/benchmark.h>

#include <veloce/veloce.hpp>

namespace {

using namespace veloce;

// The quantiles of per-step times [µs] as counters `<prefix>p50_ns` … `<prefix>max_ns`.
void set_quantile_counters(benchmark::State& state, const char* prefix, const std::vector<double>& us) {
  const StepTimeQuantiles q = step_time_quantiles(us);
  const std::string p(prefix);
  state.counters[p + "p50_ns"] = q.median * 1e3;
  state.counters[p + "p99_ns"] = q.p99 * 1e3;
  state.counters[p + "p999_ns"] = q.p999 * 1e3;
  state.counters[p + "max_ns"] = q.max * 1e3;
}

// Replays `rec` on `reference`, one step per iteration, from the start again (the controller
// reset) after its last step.
void run(benchmark::State& state, Controller& controller, const LoopRecording& rec, const Reference& reference) {
  std::vector<double> us;
  us.reserve(1 << 20);  // the per-step times of the first 2^20 iterations, allocated outside the timing
  std::size_t k = 0;
  controller.reset();
  for (auto _ : state) {
    Vec4 torque;
    StepInfo info;
    const double elapsed = timed_replay_step(controller, reference, rec.steps[k], torque, info);
    benchmark::DoNotOptimize(torque);
    benchmark::DoNotOptimize(info);
    state.SetIterationTime(elapsed * 1e-6);
    if (us.size() < us.capacity()) us.push_back(elapsed);
    if (++k == rec.steps.size()) {
      k = 0;
      controller.reset();
    }
  }
  set_quantile_counters(state, "", us);
}

// The common input of the controller comparison: the default Ex-Fast NMPC-PD over the first 2 s
// of the paper scenario (motions and a dwell) on the default plant.
void run(benchmark::State& state, Controller& controller) {
  static const LoopRecording rec = record_loop_scenario(LoopScenario::kPaper, ExFastNmpcPdSettings{});
  static const PointToPointTrajectory traj = paper_scenario(Model{});
  run(state, controller, rec, traj);
}

void BM_PdStep(benchmark::State& state) {
  PdController pd;
  run(state, pd);
}

void BM_PdFeedforwardStep(benchmark::State& state) {
  PdFeedforwardController ff(Model{});
  run(state, ff);
}

// The default settings at the benchmark's range(0) = N_p, range(1) = prediction_step_periods.
ExFastNmpcPdSettings horizon_settings(const benchmark::State& state) {
  ExFastNmpcPdSettings s;
  s.cost.horizon = static_cast<int>(state.range(0));
  s.cost.prediction_step_periods = static_cast<int>(state.range(1));
  return s;
}

void BM_ExFastStep(benchmark::State& state) {
  ExFastNmpcPd controller(Model{}, horizon_settings(state));
  run(state, controller);
}

// The same with the fast gradient method alone in each box QP, without the active-set phase
// that the default runs first (FastGradientSettings::active_set_solves = 0: the default
// before; docs/controllers.md, "The box QP's active-set phase").
void BM_ExFastGradientOnlyStep(benchmark::State& state) {
  ExFastNmpcPdSettings s = horizon_settings(state);
  s.solver.active_set_solves = 0;
  ExFastNmpcPd controller(Model{}, s);
  run(state, controller);
}

void BM_ExFastLegacyStep(benchmark::State& state) {
  ExFastNmpcPdSettings s = horizon_settings(state);
  s.solver.gauss_newton = false;
  s.shift_warm_start = false;
  ExFastNmpcPd controller(Model{}, s);
  run(state, controller);
}

// The default Ex-Fast NMPC-PD at range(1) = N_p on its own closed loop in the scenario
// range(0) (LoopScenario), 2 s. Google Benchmark calls a benchmark several times (to size its
// iteration count), so each recording is made once and kept.
void BM_ExFastLoopStates(benchmark::State& state) {
  const auto scenario = static_cast<LoopScenario>(state.range(0));
  ExFastNmpcPdSettings s;
  s.cost.horizon = static_cast<int>(state.range(1));
  static std::map<std::pair<int, int>, LoopRecording> recordings;
  const auto key = std::make_pair(static_cast<int>(state.range(0)), s.cost.horizon);
  auto it = recordings.find(key);
  if (it == recordings.end()) it = recordings.emplace(key, record_loop_scenario(scenario, s)).first;
  const LoopRecording& rec = it->second;
  const LoopScenarioSetup setup = loop_scenario(scenario);
  ExFastNmpcPd controller(Model{}, s);
  run(state, controller, rec, setup.reference);
  set_quantile_counters(state, "loop_", rec.compute_us);
  state.counters["tripped"] = rec.end.trip.tripped() ? 1.0 : 0.0;
  state.SetLabel(to_string(scenario));
}

// The time-scaling governor's step (time_scaling.hpp) on the 0.15 s pick-and-place cycle that
// it must slow down (5.2 g against 8 N m), period after period through the cycle, and its
// governed sample at the step's own time, as a controller reads it.
void BM_TimeScalingAdvance(benchmark::State& state) {
  PickAndPlaceOptions o;
  o.cycles = 1;
  o.dwell = 0.1;
  static const PointToPointTrajectory path = pick_and_place(Model{}, 0.15, o);
  TimeScaling governor(path, Model{}, kDefaultPeriod);
  const long periods = std::lround(governor.planned_duration() / kDefaultPeriod);
  std::vector<double> us;
  us.reserve(1 << 20);
  long k = 0;
  for (auto _ : state) {
    const double start = monotonic_us();
    const TimeScalingStep step = governor.advance(static_cast<double>(k) * kDefaultPeriod);
    const double elapsed = monotonic_us() - start;
    benchmark::DoNotOptimize(step);
    state.SetIterationTime(elapsed * 1e-6);
    if (us.size() < us.capacity()) us.push_back(elapsed);
    if (++k == periods) {
      k = 0;
      governor.reset();
    }
  }
  set_quantile_counters(state, "", us);
}

// The (N_p, prediction step periods) points of the step benchmarks: every horizon at one period
// per prediction step, and the long horizon stretched over ten.
void step_points(benchmark::internal::Benchmark* b) {
  for (const int horizon : {1, 5, 10, 20}) b->Args({horizon, 1});
  b->Args({20, 10});
}

}  // namespace

BENCHMARK(BM_TimeScalingAdvance)->UseManualTime()->MinTime(1.0);
BENCHMARK(BM_PdStep)->UseManualTime()->MinTime(1.0);
BENCHMARK(BM_PdFeedforwardStep)->UseManualTime()->MinTime(1.0);
BENCHMARK(BM_ExFastStep)->Apply(step_points)->UseManualTime()->MinTime(1.0);
BENCHMARK(BM_ExFastGradientOnlyStep)
    ->Args({1, 1})
    ->Args({20, 10})
    ->UseManualTime()
    ->MinTime(1.0);
BENCHMARK(BM_ExFastLegacyStep)->Apply(step_points)->UseManualTime()->MinTime(0.5);
BENCHMARK(BM_ExFastLoopStates)
    ->Apply([](benchmark::internal::Benchmark* b) {  // by scenario, then horizon
      for (int scenario : {0, 1, 2}) {
        for (int horizon : {1, 5, 10, 20}) b->Args({scenario, horizon});
      }
    })
    ->ArgNames({"scenario", "N_p"})
    ->UseManualTime()
    ->MinTime(1.0);

BENCHMARK_MAIN();
