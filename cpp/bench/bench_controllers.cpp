// One control step of the PD, the PD + feedforward and the Ex-Fast NMPC-PD at N_p ∈ {1, 5, 10, 20}
// and a long horizon (N_p = 20 with prediction_step_periods = 10: 20 ms of prediction), with the
// default solver (projected Gauss–Newton with fast-gradient box QPs) and, as "Legacy", Algorithm 1
// on the cost itself with the last decision as warm start (the solver before issue 10), so that
// both are measured in one run.
//
// The controllers are driven through measurements recorded from a closed-loop run of the paper
// scenario on the default plant, so warm starts, observer and solver see what they see in
// operation. Each benchmark iteration is one step() call timed on its own; besides Google
// Benchmark's mean, the per-step median and p99 [ns] are reported as counters.
//
//   build/dev/cpp/bench/bench_controllers --benchmark_counters_tabular=true
#include <algorithm>
#include <memory>
#include <vector>

#include <benchmark/benchmark.h>

#include <veloce/clock.hpp>
#include <veloce/veloce.hpp>

#include "recorded_run.hpp"

namespace {

using namespace veloce;

using bench::Recorded;

// Measurements of a closed-loop run of the Ex-Fast NMPC-PD (the default one) over the first
// 2 s of the paper scenario, which include motions and a dwell (recorded_run.hpp).
const std::vector<Recorded>& recording() {
  static const std::vector<Recorded> data = bench::record_paper_scenario(paper_scenario(Model{}));
  return data;
}

void run(benchmark::State& state, Controller& controller) {
  static const PointToPointTrajectory traj = paper_scenario(Model{});
  const std::vector<Recorded>& rec = recording();
  std::vector<double> ns;
  ns.reserve(1 << 20);
  std::size_t k = 0;
  controller.reset();
  for (auto _ : state) {
    const Recorded& r = rec[k];
    Vec4 torque;
    const double start = monotonic_us();
    const StepInfo info = controller.step(r.measurement, traj, r.t, torque);
    const double elapsed = monotonic_us() - start;
    benchmark::DoNotOptimize(torque);
    benchmark::DoNotOptimize(info);
    state.SetIterationTime(elapsed * 1e-6);
    if (ns.size() < ns.capacity()) ns.push_back(elapsed * 1e3);
    if (++k == rec.size()) {
      k = 0;
      controller.reset();
    }
  }
  std::sort(ns.begin(), ns.end());
  if (!ns.empty()) {
    state.counters["p50_ns"] = ns[ns.size() / 2];
    state.counters["p99_ns"] = ns[std::min(ns.size() - 1, ns.size() * 99 / 100)];
    state.counters["p999_ns"] = ns[std::min(ns.size() - 1, ns.size() * 999 / 1000)];
    state.counters["max_ns"] = ns.back();
  }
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

}  // namespace

BENCHMARK(BM_PdStep)->UseManualTime()->MinTime(1.0);
BENCHMARK(BM_PdFeedforwardStep)->UseManualTime()->MinTime(1.0);
BENCHMARK(BM_ExFastStep)
    ->Args({1, 1})
    ->Args({5, 1})
    ->Args({10, 1})
    ->Args({20, 1})
    ->Args({20, 10})
    ->UseManualTime()
    ->MinTime(1.0);
BENCHMARK(BM_ExFastGradientOnlyStep)
    ->Args({1, 1})
    ->Args({20, 10})
    ->UseManualTime()
    ->MinTime(1.0);
BENCHMARK(BM_ExFastLegacyStep)
    ->Args({1, 1})
    ->Args({5, 1})
    ->Args({10, 1})
    ->Args({20, 1})
    ->Args({20, 10})
    ->UseManualTime()
    ->MinTime(0.5);

BENCHMARK_MAIN();
