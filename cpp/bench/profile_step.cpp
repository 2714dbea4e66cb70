// Instruction counts and the iteration distribution of one Ex-Fast NMPC-PD step, on the same
// recorded closed-loop measurements bench_controllers replays (the first 2 s of the paper
// scenario, default plant, controlled by the default Ex-Fast NMPC-PD). Wall-clock times on a
// shared VM are noisy; callgrind's instruction counts are repeatable, so before/after figures
// of the solver are taken with this driver (docs/controllers.md, "Cost of one step"):
//
//   valgrind --tool=callgrind --toggle-collect='veloce::ParameterizedNmpcPd::step*'
//            build/dev/cpp/bench/profile_step [horizon] [prediction_step_periods] [replays]
//                                             [active_set_solves] [only_iterations]
//
// The counters are zeroed after the recording (CALLGRIND_ZERO_STATS, a no-op outside valgrind),
// so the collected Ir divided by the printed number of replayed steps is the instructions per
// step. It also prints the distribution of statuses and box-QP iterations over those steps,
// and wall-time quantiles of every step and of each step's fastest replay (the algorithm's
// own tail, without the machine's).
//
// With only_iterations = k ≥ 0 (and replays ≥ 2) the program toggles callgrind's collection
// itself: the first replay finds the steps with exactly k box-QP iterations, the later replays
// count those steps only (the replays are deterministic, the same steps again). Run it with
// --collect-atstart=no instead of --toggle-collect; Ir / printed count is then the cost of
// such a step, e.g. k = 1 for the median step:
//
//   valgrind --tool=callgrind --collect-atstart=no build/dev/cpp/bench/profile_step 1 1 2 0 1
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <utility>
#include <vector>

#include <veloce/veloce.hpp>

#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#else
#define CALLGRIND_ZERO_STATS
#define CALLGRIND_TOGGLE_COLLECT
#endif

using namespace veloce;

int main(int argc, char** argv) {
  const int horizon = argc > 1 ? std::atoi(argv[1]) : 1;
  const int periods = argc > 2 ? std::atoi(argv[2]) : 1;
  const int replays = argc > 3 ? std::atoi(argv[3]) : 1;
  const int active_set_solves = argc > 4 ? std::atoi(argv[4]) : FastGradientSettings{}.active_set_solves;
  const int only_iterations = argc > 5 ? std::atoi(argv[5]) : -1;
  if (horizon < 1 || periods < 1 || replays < 1 || active_set_solves < 0 || active_set_solves > 64 ||
      (only_iterations >= 0 && replays < 2)) {
    std::fprintf(stderr,
                 "usage: profile_step [horizon>=1] [prediction_step_periods>=1] [replays>=1] [active_set_solves 0..64]"
                 " [only_iterations>=0, needs replays>=2]\n");
    return 2;
  }
  const Model model;
  const PointToPointTrajectory traj = paper_scenario(model);

  // The recording of bench_controllers' controller comparison: the default Ex-Fast NMPC-PD in
  // closed loop, 2 s (the same inputs whatever the horizon and solver setting profiled here).
  const std::vector<RecordedStep> rec = record_loop_scenario(LoopScenario::kPaper, ExFastNmpcPdSettings{}).steps;

  ExFastNmpcPdSettings s;
  s.cost.horizon = horizon;
  s.cost.prediction_step_periods = periods;
  s.solver.active_set_solves = active_set_solves;
  ExFastNmpcPd controller(model, s);
  CALLGRIND_ZERO_STATS;  // count the replay only
  std::map<int, int> iterations;
  std::map<ControllerStatus, int> status;
  long steps = 0;
  // Wall time of every step [ns], and per recorded step its minimum over the replays: the
  // replays repeat the same computation, so the minimum is the step's own cost with the
  // machine's interruptions removed, and its tail is the algorithm's tail.
  std::vector<double> all, fastest(rec.size(), 1e300);
  all.reserve(rec.size() * static_cast<std::size_t>(replays));
  std::vector<int> first_iterations(rec.size(), -1);  // per step, in the first replay
  long selected = 0;                                  // steps counted with only_iterations
  for (int r = 0; r < replays; ++r) {
    controller.reset();
    for (std::size_t k = 0; k < rec.size(); ++k) {
      Vec4 torque;
      StepInfo info;
      const bool collect = only_iterations >= 0 && r > 0 && first_iterations[k] == only_iterations;
      if (collect) {
        CALLGRIND_TOGGLE_COLLECT;
      }
      const double ns = timed_replay_step(controller, traj, rec[k], torque, info) * 1e3;
      if (collect) {
        CALLGRIND_TOGGLE_COLLECT;
        ++selected;
        if (info.iterations != only_iterations) {
          std::fprintf(stderr, "replay %d differs from the first at step %zu\n", r, k);
          return 1;
        }
      }
      all.push_back(ns);
      fastest[k] = std::min(fastest[k], ns);
      if (r == 0) {
        ++iterations[info.iterations];
        ++status[info.status];
        first_iterations[k] = info.iterations;
      }
      ++steps;
    }
  }
  std::printf("horizon %d, prediction_step_periods %d: %ld replayed steps (plus %zu recording steps)\n", horizon,
              periods, steps, rec.size());
  std::printf("status:");
  for (const auto& [k, v] : status) std::printf(" %s %d", to_string(k), v);
  std::printf("\nbox-QP iterations per step (count):");
  for (const auto& [k, v] : iterations) std::printf(" %d:%d", k, v);
  std::printf("\n");
  const auto quantiles = [](const char* what, std::vector<double> v) {
    const StepTimeQuantiles q = step_time_quantiles(std::move(v));
    std::printf("%s [ns]: p50 %.0f  p99 %.0f  p99.9 %.0f  max %.0f\n", what, q.median, q.p99, q.p999, q.max);
  };
  if (only_iterations >= 0) {
    std::printf("collected: %ld steps with %d box-QP iterations (replays 2..%d)\n", selected, only_iterations, replays);
  }
  quantiles("every step", all);
  if (replays > 1) quantiles("per step, fastest of the replays", fastest);
  return 0;
}
