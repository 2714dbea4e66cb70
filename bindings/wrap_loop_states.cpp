//! The loop's own states replayed (loop_states.hpp):
//!   loop_state_timing(scenarios=["paper", ...], horizons=[1, 5, 10, 20], duration=2.0, replays=1)
//! -> a list of dicts, one per scenario and horizon. An unknown scenario raises ValueError
//! listing the valid ones.

#include <string>
#include <vector>

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <veloce/loop_states.hpp>

#include "conversions.hpp"
#include "wrappers.hpp"

namespace veloce::bindings {

namespace {

py::dict quantiles_dict(const StepTimeQuantiles& q) {
  py::dict d;
  d["count"] = q.count;
  d["median"] = q.median;
  d["p99"] = q.p99;
  d["p99_9"] = q.p999;
  d["max"] = q.max;
  return d;
}

LoopScenario scenario_from(const std::string& name) {
  std::string valid;
  for (LoopScenario s : kLoopScenarios) {
    if (name == to_string(s)) return s;
    valid += std::string(valid.empty() ? "" : ", ") + to_string(s);
  }
  throw py::value_error("scenarios: unknown '" + name + "'; valid: " + valid);
}

}  // namespace

void wrap_loop_states(py::module_& m) {
  std::vector<std::string> all;
  for (LoopScenario s : kLoopScenarios) all.emplace_back(to_string(s));
  m.def(
      "loop_state_timing",
      [](const std::vector<std::string>& scenarios, const std::vector<int>& horizons, const py::object& duration,
         const py::object& replays) {
        std::vector<LoopScenario> chosen;
        for (const std::string& name : scenarios) chosen.push_back(scenario_from(name));
        const double d = to_double(duration, "duration");
        const long long r = to_int(replays, "replays");
        if (r < 1 || r > 1000) throw py::value_error("replays: must lie in [1, 1000], got " + std::to_string(r));
        std::vector<LoopStateTiming> results;
        {
          py::gil_scoped_release release;
          for (LoopScenario s : chosen) {
            for (int n : horizons) {
              ExFastNmpcPdSettings settings;
              settings.cost.horizon = n;
              results.push_back(time_loop_states(s, settings, d, static_cast<int>(r)));
            }
          }
        }
        py::list out;
        for (const LoopStateTiming& t : results) {
          py::dict row;
          row["scenario"] = to_string(t.scenario);
          row["horizon"] = t.horizon;
          row["duration_s"] = t.duration;
          row["tripped"] = t.tripped;
          row["replays"] = t.replays;
          row["closed_loop_us"] = quantiles_dict(t.closed_loop);
          row["replay_us"] = quantiles_dict(t.replay);
          out.append(row);
        }
        return out;
      },
      py::arg("scenarios") = all, py::arg("horizons") = std::vector<int>{1, 5, 10, 20}, py::arg("duration") = 2.0,
      py::arg("replays") = 1,
      R"pbdoc(
    Per-step time of the default Ex-Fast NMPC-PD on its own closed loop's states (the GIL is released).

    For every scenario ('paper': the paper scenario, default plant; 'fast_pick_and_place':
    pick_and_place with 0.25 s moves, default plant; 'realistic': the paper scenario on
    PlantOptions.realistic(0)) and every horizon N_p: the first `duration` seconds of the closed
    loop are recorded (what the controller was given, and its StepInfo.compute_us), then a
    controller of the same settings, reset, replays the recording `replays` times, each step
    timed alone. Returns a list of {scenario, horizon, duration_s, tripped, replays,
    closed_loop_us, replay_us}, each *_us {count, median, p99, p99_9, max} (nearest rank) [us].
    An invalid horizon, duration (positive, finite) or replays (1 to 1000) is a ValueError.
  )pbdoc");
}

}  // namespace veloce::bindings
