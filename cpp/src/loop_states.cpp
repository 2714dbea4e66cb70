#include <veloce/loop_states.hpp>

#include <algorithm>
#include <cmath>
#include <string>

#include <veloce/error.hpp>
#include <veloce/nearest_rank.hpp>

namespace veloce {

namespace {

// The loop's time k T_e (no waiting: the recording is not real time), and the record of each
// step, taken outside the controller's timed region.
struct Recorder : ClosedLoopHooks {
  double period;
  LoopRecording& out;
  Recorder(double T, LoopRecording& recording) : period(T), out(recording) {}
  double release(long k) const noexcept { return static_cast<double>(k) * period; }
  void stepped(ClosedLoopPeriod& p) {
    out.steps.push_back({p.seen, p.t});
    out.compute_us.push_back(p.info.compute_us);
  }
};

}  // namespace

LoopRecording record_closed_loop(Controller& controller, Plant& plant, const Reference& reference, long periods) {
  LoopRecording out;
  const std::size_t n = static_cast<std::size_t>(std::max(0L, periods));
  // Reserved up front, so that no reallocation lands between two of the loop's steps.
  out.steps.reserve(n);
  out.compute_us.reserve(n);
  Recorder recorder(plant.options().period, out);
  out.end = run_closed_loop(controller, &plant, reference, periods, recorder);
  // A tripping period was stepped but not applied: it stays in the recording, since the
  // controller computed it like any other.
  return out;
}

const char* to_string(LoopScenario scenario) noexcept {
  switch (scenario) {
    case LoopScenario::kPaper: return "paper";
    case LoopScenario::kFastPickAndPlace: return "fast_pick_and_place";
    case LoopScenario::kRealistic: return "realistic";
  }
  return "?";
}

LoopScenarioSetup loop_scenario(LoopScenario scenario, const Model& model) {
  switch (scenario) {
    case LoopScenario::kFastPickAndPlace: return {pick_and_place(model, kFastPickAndPlaceMoveTime), PlantOptions{}};
    case LoopScenario::kRealistic: return {paper_scenario(model), PlantOptions::realistic(0)};
    case LoopScenario::kPaper: break;
  }
  return {paper_scenario(model), PlantOptions{}};
}

LoopRecording record_loop_scenario(LoopScenario scenario, const ExFastNmpcPdSettings& settings, double duration) {
  if (!(std::isfinite(duration) && duration > 0.0)) {
    throw InvalidArgument("duration must be positive and finite, got " + std::to_string(duration));
  }
  const Model model;
  const LoopScenarioSetup setup = loop_scenario(scenario, model);
  // The controller's model is the nominal one; the realistic plant draws its true robot from
  // the options' seed around the same nominal parameters.
  Plant plant(Params{}, setup.plant);
  plant.reset(setup.reference.sample(0.0).X);
  ExFastNmpcPd controller(model, settings);
  const double T = setup.plant.period;
  const long periods = std::lround(std::min(duration, setup.reference.duration()) / T);
  return record_closed_loop(controller, plant, setup.reference, periods);
}

StepTimeQuantiles step_time_quantiles(std::vector<double> samples) {
  StepTimeQuantiles q;
  if (samples.empty()) return q;
  std::sort(samples.begin(), samples.end());
  const auto n = static_cast<std::int64_t>(samples.size());
  const auto at = [&](double p) { return samples[static_cast<std::size_t>(nearest_rank(p, n) - 1)]; };
  q.count = static_cast<long>(n);
  q.median = at(50.0);
  q.p99 = at(99.0);
  q.p999 = at(99.9);
  q.max = samples.back();
  return q;
}

LoopStateTiming time_loop_states(LoopScenario scenario, const ExFastNmpcPdSettings& settings, double duration,
                                 int replays) {
  if (replays < 1) throw InvalidArgument("replays must be >= 1, got " + std::to_string(replays));
  const LoopRecording rec = record_loop_scenario(scenario, settings, duration);
  const LoopScenarioSetup setup = loop_scenario(scenario);
  ExFastNmpcPd controller(Model{}, settings);
  std::vector<double> replayed;
  replayed.reserve(rec.steps.size() * static_cast<std::size_t>(replays));
  for (int r = 0; r < replays; ++r) {
    controller.reset();
    for (const RecordedStep& step : rec.steps) {
      Vec4 torque;
      StepInfo info;
      replayed.push_back(timed_replay_step(controller, setup.reference, step, torque, info));
    }
  }
  LoopStateTiming out;
  out.scenario = scenario;
  out.horizon = settings.cost.horizon;
  out.duration = static_cast<double>(rec.steps.size()) * setup.plant.period;
  out.tripped = rec.end.trip.tripped();
  out.replays = replays;
  out.closed_loop = step_time_quantiles(rec.compute_us);
  out.replay = step_time_quantiles(std::move(replayed));
  return out;
}

}  // namespace veloce
