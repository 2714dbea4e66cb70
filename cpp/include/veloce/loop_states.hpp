#pragma once
//! The loop's own states, replayed. A closed-loop run of a controller records what the
//! controller was given in each period and its own timing of each step (StepInfo::compute_us);
//! a controller of the same settings, reset, given those inputs again repeats the loop's
//! computation (the step is deterministic without a time budget), so each replayed step can be
//! timed alone, off the loop, on exactly the states the loop visited with that controller.
//! bench_controllers (Google Benchmark), profile_step and `veloce-rt timing`
//! (`_core.loop_state_timing`) replay these recordings; the comparison of the replay's
//! quantiles with the loop's compute_us separates a step's own cost from what the loop around
//! it (plant, logging, the machine) adds.
//!
//! The scenarios are those the tail of the step is judged on: the paper scenario and a fast
//! pick-and-place on the default plant, and the paper scenario on the realistic robot.

#include <vector>

#include <veloce/clock.hpp>
#include <veloce/closed_loop.hpp>
#include <veloce/controller.hpp>
#include <veloce/ex_fast_nmpc_pd.hpp>
#include <veloce/plant.hpp>
#include <veloce/reference.hpp>
#include <veloce/trajectory.hpp>

namespace veloce {

//! One period's input as the controller was given it.
struct RecordedStep {
  Measurement measurement;
  double t = 0.0;  //!< [s]
};

//! A closed-loop run, recorded for replay.
struct LoopRecording {
  std::vector<RecordedStep> steps;  //!< per period, what the controller was given
  std::vector<double> compute_us;   //!< per period, the loop's StepInfo::compute_us [µs]
  ClosedLoopEnd end;                //!< how the loop ended (a trip shortens the recording)
};

//! Runs `periods` periods of `controller` on `plant` tracking `reference` (both as the caller
//! left them: reset them first) and records every step.
LoopRecording record_closed_loop(Controller& controller, Plant& plant, const Reference& reference, long periods);

//! The scenarios of the loop-state benchmark.
enum class LoopScenario {
  kPaper,             //!< the paper scenario (docs/model.md §7), default plant
  kFastPickAndPlace,  //!< pick_and_place(model, 0.25): 0.25 s moves, default plant
  kRealistic,         //!< the paper scenario on the realistic robot, PlantOptions::realistic(0)
};

//! Every LoopScenario, in the order of the enum.
inline constexpr LoopScenario kLoopScenarios[] = {LoopScenario::kPaper, LoopScenario::kFastPickAndPlace,
                                                  LoopScenario::kRealistic};

//! "paper", "fast_pick_and_place", "realistic".
const char* to_string(LoopScenario scenario) noexcept;

//! The move time of kFastPickAndPlace [s].
inline constexpr double kFastPickAndPlaceMoveTime = 0.25;

//! A scenario's reference and plant options.
struct LoopScenarioSetup {
  PointToPointTrajectory reference;
  PlantOptions plant;
};
LoopScenarioSetup loop_scenario(LoopScenario scenario, const Model& model = Model{});

//! The first `duration` seconds (at most the scenario's) of an Ex-Fast NMPC-PD with `settings`
//! in the scenario's closed loop, the plant reset at rest at the reference's start. Throws
//! InvalidArgument for a duration that is not positive and finite.
LoopRecording record_loop_scenario(LoopScenario scenario, const ExFastNmpcPdSettings& settings, double duration = 2.0);

//! One recorded step replayed and timed on its own [µs]: the step call alone between two clock
//! reads (the loop's compute_us is the controller's own reading inside it). The step's torque
//! and StepInfo are written to `torque` and `info`.
inline double timed_replay_step(Controller& controller, const Reference& reference, const RecordedStep& step,
                                Vec4& torque, StepInfo& info) noexcept {
  const double start = monotonic_us();
  info = controller.step(step.measurement, reference, step.t, torque);
  return monotonic_us() - start;
}

//! Nearest-rank quantiles (nearest_rank.hpp) of per-step times, in the samples' unit.
struct StepTimeQuantiles {
  long count = 0;
  double median = 0.0, p99 = 0.0, p999 = 0.0, max = 0.0;
};

//! The quantiles of `samples` (sorted here; all zero without samples).
StepTimeQuantiles step_time_quantiles(std::vector<double> samples);

//! The replay's and the loop's per-step times of one scenario and settings.
struct LoopStateTiming {
  LoopScenario scenario = LoopScenario::kPaper;
  int horizon = 0;              //!< N_p
  double duration = 0.0;        //!< recorded [s]
  bool tripped = false;         //!< the drives tripped: the recording ends there
  int replays = 0;
  StepTimeQuantiles closed_loop;  //!< the recording run's StepInfo::compute_us [µs]
  StepTimeQuantiles replay;       //!< every replayed step, timed_replay_step [µs]
};

//! Records `duration` seconds of the scenario with `settings` (record_loop_scenario), then
//! replays the recording `replays` times (≥ 1; the controller reset before each) and times
//! every step. Throws InvalidArgument for invalid settings, duration or replays.
LoopStateTiming time_loop_states(LoopScenario scenario, const ExFastNmpcPdSettings& settings, double duration,
                                 int replays = 1);

}  // namespace veloce
