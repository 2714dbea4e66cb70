//! TimeScalingSettings, TimeScaling (the governor as a Reference) and TimeScalingStatus
//! (veloce/time_scaling.hpp).

#include <pybind11/pybind11.h>

#include <veloce/time_scaling.hpp>

#include "conversions.hpp"
#include "result_fields.hpp"
#include "settings_class.hpp"
#include "wrappers.hpp"

namespace veloce::bindings {

void wrap_time_scaling(py::module_& m) {
  py::enum_<TimeScalingStatus>(m, "TimeScalingStatus", "What the time-scaling governor did in a period.")
      .value("NOMINAL", TimeScalingStatus::kNominal, "s' = 1, s'' = 0: the reference as programmed")
      .value("SCALED", TimeScalingStatus::kScaled, "slowed down or speeding back up, within the margin")
      .value("SATURATED", TimeScalingStatus::kSaturated, "following the braking curve needs more than the margin leaves")
      .value("HOLDING", TimeScalingStatus::kHolding, "the path ahead cannot be held at any speed: the reference is held");

  py::class_<TimeScalingSettings> settings(m, "TimeScalingSettings", R"pbdoc(
    Settings of the time-scaling governor (docs/time_scaling.md): margin (share of the torque
    limit kept for the feedback), torque_limit [N m], grid_step [s], max_path_acceleration [1/s^2],
    max_time_factor.
  )pbdoc");
  def_settings_from_list<TimeScalingSettings>(settings, "TimeScalingSettings");

  py::class_<TimeScaling, Reference> ts(m, "TimeScaling", R"pbdoc(
    The time-scaling governor: `reference` at the governed time s(t), slowed down where its nominal
    torque would pass (1 - margin) torque_limit (docs/time_scaling.md).

    TimeScaling(reference, settings=None, params=None, period=1e-4, **settings), e.g.
    TimeScaling(vr.pick_and_place(0.15), margin=0.25, torque_limit=8). The reference is kept alive by it.
    simulate(..., time_scaling=...) builds one itself; this class is for planning and inspection:
    time_optimal_duration, planned_duration, max_path_speed(s), nominal_torque(s, s_dot, s_ddot),
    and advance(t) for a loop of one's own.
  )pbdoc");
  ts.def(py::init([](const Reference& reference, const py::object& settings_obj, const py::object& params,
                     const py::object& period, const py::kwargs& kwargs) {
           // The keywords through the settings class itself: its checks and messages (an unknown
           // setting is a TypeError naming it, a bad value a ValueError), on top of `settings`.
           const py::object cls = py::type::of<TimeScalingSettings>();
           py::dict given;
           if (!settings_obj.is_none()) {
             if (!py::isinstance<TimeScalingSettings>(settings_obj)) {
               throw py::value_error("settings: expected a TimeScalingSettings or None");
             }
             given = settings_obj.attr("to_dict")();
           }
           for (const auto& [key, value] : kwargs) given[key] = value;
           const TimeScalingSettings s = cls(**given).cast<TimeScalingSettings>();
           const double T = to_double(period, "period");
           return TimeScaling(reference, Model(params_from(params)), T, s);
         }),
         py::arg("reference"), py::arg("settings") = py::none(), py::arg("params") = py::none(),
         py::arg("period") = kDefaultPeriod, py::keep_alive<1, 2>());
  ts.def("reset", &TimeScaling::reset, "Starts over: s = 0 at the next advance(), s' = 1.");
  ts.def(
      "advance", [](TimeScaling& g, const py::object& t) { return result_dict(g.advance(to_double(t, "t"))); },
      py::arg("t"), result_doc<TimeScalingStep>("The governor's step for the period starting at t [s], a dict:").c_str());
  ts.def_property_readonly("path", &TimeScaling::path, py::return_value_policy::reference_internal);
  ts.def_property_readonly("settings", &TimeScaling::settings);
  ts.def_property_readonly("period", &TimeScaling::period);
  ts.def_property_readonly("feasible", &TimeScaling::feasible,
                           "True when the path can be followed to its end within the limit (with the margin)");
  ts.def_property_readonly("hold_at", &TimeScaling::hold_at, "path time the governor holds before when not feasible [s]; inf otherwise");
  ts.def_property_readonly("planned_duration", &TimeScaling::planned_duration,
                           "the governed path's duration planned on the grid with the margin [s]; inf when it holds");
  ts.def_property_readonly("time_optimal_duration", &TimeScaling::time_optimal_duration,
                           "the time-optimal bound: shortest duration at s' <= 1 with the full torque limit, the same "
                           "nominal model and grid [s]");
  ts.def_property_readonly("path_time", &TimeScaling::path_time, "s at the last advance() [s]");
  ts.def_property_readonly("time_lost", &TimeScaling::time_lost, "t - s at the last advance() [s]");
  ts.def_property_readonly("path_speed", &TimeScaling::path_speed, "s' at the last advance()");
  ts.def(
      "max_path_speed", [](const TimeScaling& g, const py::object& s) { return g.max_path_speed(to_double(s, "s")); },
      py::arg("s"), "The braking curve: the largest s' from which the rest of the path can be followed, at path time s.");
  ts.def(
      "time_optimal_time",
      [](const TimeScaling& g, const py::object& s) { return g.time_optimal_time(to_double(s, "s")); },
      py::arg("s"),
      "The time-optimal bound of the path up to path time s: the shortest time to reach s at s' <= 1 with the "
      "full torque limit, on the governor's grid (linear between its points) [s]; inf from where the path holds.");
  ts.def(
      "nominal_torque",
      [](const TimeScaling& g, const py::object& s, const py::object& s_dot, const py::object& s_ddot) {
        return to_numpy(g.nominal_torque(to_double(s, "s"), to_double(s_dot, "s_dot"), to_double(s_ddot, "s_ddot")));
      },
      py::arg("s"), py::arg("s_dot"), py::arg("s_ddot"),
      "The nominal torque a(s) s'' + b(s) s'^2 + c(s) of the scaled path, from the grid [N m].");
}

}  // namespace veloce::bindings
