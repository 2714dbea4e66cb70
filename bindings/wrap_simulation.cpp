//! simulate() and SimResult: the closed loop of simulation.hpp, run entirely in C++ (the GIL
//! is released), and the RMSE criteria of seed eq. (14)-(16).

#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <veloce/simulation.hpp>
#include <veloce/time_scaling.hpp>

#include "conversions.hpp"
#include "result_fields.hpp"
#include "wrappers.hpp"

namespace veloce::bindings {

namespace {

// The log's arrays are read-only numpy views of the C++ buffers with the SimResult as their
// base object (it lives as long as any view does): converting a log to numpy costs no copy.
template <class T>
py::array view(const py::object& self, const T* data, std::vector<py::ssize_t> shape) {
  std::vector<py::ssize_t> strides;
  if (shape.size() == 2) {
    strides = {static_cast<py::ssize_t>(4 * sizeof(T)), static_cast<py::ssize_t>(sizeof(T))};
  } else {
    strides = {static_cast<py::ssize_t>(sizeof(T))};
  }
  py::array out(py::dtype::of<T>(), shape, strides, data, self);
  out.attr("flags").attr("writeable") = false;
  return out;
}

template <class Matrix>
py::array rows(const py::object& self, Matrix SimulationLog::*member) {
  const SimulationLog& l = self.cast<const SimulationLog&>();
  return view(self, (l.*member).data(), {static_cast<py::ssize_t>(l.steps), py::ssize_t{4}});
}

template <class Vector>
py::array column(const py::object& self, Vector SimulationLog::*member) {
  const SimulationLog& l = self.cast<const SimulationLog&>();
  return view(self, (l.*member).data(), {static_cast<py::ssize_t>(l.steps)});
}

// The log's stored arrays in the order a run log keeps them: name, member, kept in every saved
// run log (python runs.LOG_ARRAYS: all but iteration_bound), doc. SimResult's properties and
// SimResult.log_columns {name: dtype} of the saved ones are generated from it.
template <class V>
void visit_log_columns(V&& v) {
  v("X_d", &SimulationLog::X_d, true, "desired pose");
  v("X_error", &SimulationLog::X_error, true, "X_d - X, the measured Cartesian tracking error");
  v("X_true_error", &SimulationLog::X_true_error, true, "X_d - X_true");
  v("q_d", &SimulationLog::q_d, true, "desired joint angles");
  v("q_error", &SimulationLog::q_error, true, "q_d - q, the measured joint tracking error");
  v("q_true_error", &SimulationLog::q_true_error, true, "q_d - q_true");
  v("qd", &SimulationLog::qd, true, "measured joint velocities [rad/s]");
  v("tau", &SimulationLog::tau, true, "torque commanded by the controller [N m]");
  v("tau_applied", &SimulationLog::tau_applied, true, "torque that reached the joints [N m]");
  v("iterations", &SimulationLog::iterations, true, "optimizer iterations per step");
  v("iteration_bound", &SimulationLog::iteration_bound, false,
    "the solver's a-priori bound on iterations per step (fast gradient certificate; -1: none)");
  v("compute_us", &SimulationLog::compute_us, true, "the controller's timing of its step [us]");
  v("cost", &SimulationLog::cost, true, "the solver's cost at its solution");
  v("status", &SimulationLog::status, true, "ControllerStatus per step");
}

// measured = desired − error, formed in double by SimulationLog (one reconstruction for every
// reader) straight into a new read-only array of steps × 4 doubles, built on access.
py::array reconstructed(const SimulationLog& l, const LogMatrix SimulationLog::*desired,
                        const LogMatrixF SimulationLog::*error) {
  py::array_t<double> out({static_cast<py::ssize_t>(l.steps), py::ssize_t{4}});
  if (l.steps > 0) l.reconstruct(l.*desired, l.*error, out.mutable_data());
  out.attr("flags").attr("writeable") = false;
  return out;
}

// SimResult.metrics(): RunMetrics' main part by its field list, plus the fault's figures.
// Numbers only (runs.run reads every value as a float): the fault's time and reason are
// SimResult.fault_time and fault_reason.
py::dict run_metrics_dict(const RunMetrics& m) {
  py::dict d = result_dict(m);
  const int faults = m.status_counts[static_cast<std::size_t>(ControllerStatus::kFault)];
  d["fault_steps"] = faults;
  d["faulted"] = faults > 0;
  return d;
}

// SimResult.step_statistics(): RunMetrics' "steps" section by its field list, plus "steps" and
// "compute" under the names of the run logs' metadata (runs.run: "compute" {median_us, ...}).
py::dict step_statistics_dict(const RunMetrics& m) {
  py::dict compute;
  compute["median_us"] = m.compute_p50_us;
  compute["p99_us"] = m.compute_p99_us;
  compute["p99_9_us"] = m.compute_p99_9_us;
  compute["max_us"] = m.compute_max_us;
  compute["mean_us"] = m.compute_mean_us;
  py::dict d;
  d["steps"] = m.steps;
  d["compute"] = compute;
  for (const auto& item : result_dict(m, "steps")) d[item.first] = item.second;
  return d;
}

// The saturation torque of the metrics: the caller's, else the controller's output limit
// (settings.torque_limit of every controller class), else Table II's 8 N m.
double saturation_torque_of(Controller& controller, const py::object& given) {
  if (!given.is_none()) return to_double(given, "saturation_torque", true);
  const py::object self = py::cast(&controller, py::return_value_policy::reference);
  const py::object settings = py::getattr(self, "settings", py::none());
  const py::object limit = settings.is_none() ? py::object(py::none()) : py::getattr(settings, "torque_limit", py::none());
  return limit.is_none() ? RunMetricsSettings{}.saturation_torque : py::cast<double>(limit);
}

// simulate(time_scaling=...): None/False, True, a dict of settings, or a TimeScalingSettings.
std::optional<TimeScalingSettings> time_scaling_of(Controller& controller, const py::object& given) {
  if (given.is_none()) return std::nullopt;
  if (py::isinstance<py::bool_>(given)) {
    if (!given.cast<bool>()) return std::nullopt;
    TimeScalingSettings s;
    s.torque_limit = saturation_torque_of(controller, py::none());
    return s;
  }
  if (py::isinstance<TimeScalingSettings>(given)) return given.cast<TimeScalingSettings>();
  if (py::isinstance<py::dict>(given)) {
    py::dict kwargs(py::reinterpret_borrow<py::dict>(given).attr("copy")());
    if (!kwargs.contains("torque_limit")) kwargs["torque_limit"] = saturation_torque_of(controller, py::none());
    const py::object cls = py::module_::import("veloce_rt._core").attr("TimeScalingSettings");
    return cls(**kwargs).cast<TimeScalingSettings>();
  }
  throw py::value_error("time_scaling: expected None, a bool, a dict of TimeScalingSettings or a TimeScalingSettings, got " +
                        std::string(py::str(py::repr(given))));
}

}  // namespace

void wrap_simulation(py::module_& m) {
  py::class_<SimulationLog> log(m, "SimResult", R"pbdoc(
    The log of a closed-loop run, one row per control period (the state at its start).
    Arrays: t, X (measured: forward kinematics of the encoders with the nominal model), X_true, X_d, q (encoders),
    q_true, q_d, qd, tau (commanded), tau_applied, iterations, iteration_bound, compute_us, cost, status; and the
    stored tracking errors X_error = X_d - X, X_true_error, q_error, q_true_error (float32).
    Stored: X_d and q_d in float64, the four errors, qd, tau, tau_applied, compute_us and cost in float32,
    iterations and iteration_bound in int32, status in int8 (193 B a row); t, X, X_true, q and q_true are
    float64 arrays built on access (desired - error in double, within 6e-8 of the error of the loop's values).
  )pbdoc");
  log.def_property_readonly("steps", [](const SimulationLog& l) { return l.steps; });
  log.def_property_readonly("period", [](const SimulationLog& l) { return l.period; });
  log.def_property_readonly("error", [](const SimulationLog& l) { return l.error; },
                            "why the run stopped early; empty when it ran to the end");
  log.def_property_readonly("tripped", [](const SimulationLog& l) { return l.tripped; },
                            "the following-error trip (PlantOptions.following_error_limit) stopped the run");
  log.def_property_readonly(
      "trip_time",
      [](const SimulationLog& l) -> py::object { return l.tripped ? py::object(py::float_(l.trip_time)) : py::none(); },
      "time of the sample that tripped [s]; None when the run did not trip");
  log.def_property_readonly("faulted", [](const SimulationLog& l) { return l.faulted; },
                            "the controller reported ControllerStatus.FAULT on some step (it then outputs zero "
                            "torque, latched): the run went on without control, its metrics describe that");
  log.def_property_readonly(
      "fault_time",
      [](const SimulationLog& l) -> py::object { return l.faulted ? py::object(py::float_(l.fault_time)) : py::none(); },
      "time of the first fault step [s]; None when the controller never faulted");
  log.def_property_readonly("fault_reason", [](const SimulationLog& l) { return l.fault_reason; },
                            "the first fault: its time and step, what was measured, how many steps were in fault; "
                            "empty when the controller never faulted");
  log.def_property_readonly("simulated_steps", [](const SimulationLog& l) { return l.simulated_steps; },
                            "control periods simulated (steps is the number of logged rows)");
  log.def_property_readonly("log_every", [](const SimulationLog& l) { return l.log_every; },
                            "the rows are the periods k = 0, log_every, 2 log_every, ...");
  // Every array is a read-only view of the C++ log (no copy); np.array(result.X) copies.
  log.def_property_readonly(
      "t",
      [](const SimulationLog& l) {
        py::array_t<double> t(l.steps);
        double* out = t.mutable_data();
        for (int r = 0; r < l.steps; ++r) out[r] = l.time(r);
        t.attr("flags").attr("writeable") = false;
        return t;
      },
      "time of each row [s]: row r is the period k = r log_every, at k T_e (derived from the row index, not "
      "stored, so this is the one array that is built on access)");
  const char* built = "float64, built on access from the stored float32 error: desired - error in double";
  log.def_property_readonly("X", [](const SimulationLog& l) { return reconstructed(l, &SimulationLog::X_d, &SimulationLog::X_error); },
                            (std::string("measured pose (forward kinematics of the encoders); ") + built).c_str());
  log.def_property_readonly("X_true", [](const SimulationLog& l) { return reconstructed(l, &SimulationLog::X_d, &SimulationLog::X_true_error); },
                            (std::string("the plant's true pose; ") + built).c_str());
  log.def_property_readonly("q", [](const SimulationLog& l) { return reconstructed(l, &SimulationLog::q_d, &SimulationLog::q_error); },
                            (std::string("measured joint angles (encoders); ") + built).c_str());
  log.def_property_readonly("q_true", [](const SimulationLog& l) { return reconstructed(l, &SimulationLog::q_d, &SimulationLog::q_true_error); },
                            (std::string("true joint angles; ") + built).c_str());
  // The stored arrays, from their list (visit_log_columns); log_columns names the saved ones.
  py::dict saved;
  visit_log_columns([&](const char* name, auto member, bool in_run_logs, const char* doc) {
    using Stored = typename std::remove_reference_t<decltype(std::declval<SimulationLog&>().*member)>;
    const std::string dtype = py::str(py::dtype::of<typename Stored::Scalar>());
    log.def_property_readonly(
        name,
        [member](const py::object& s) {
          if constexpr (Stored::ColsAtCompileTime == 4) {
            return rows(s, member);
          } else {
            return column(s, member);
          }
        },
        (std::string(doc) + " (stored, " + dtype + ")").c_str());
    if (in_run_logs) saved[py::str(name)] = dtype;
  });
  log.attr("log_columns") = saved;
  log.def(
      "rmse",
      [](const SimulationLog& l, bool use_true_state) {
        return result_dict(tracking_metrics(l, use_true_state));
      },
      py::arg("use_true_state") = false,
      result_doc<TrackingMetrics>("Eq. (14)-(16) over the logged rows, errors desired - measured (or desired - true), "
                                  "a dict:")
          .c_str());
  log.def(
      "metrics",
      [](const SimulationLog& l) {
        py::dict d = run_metrics_dict(l.metrics);
        // The governor's figures, numbers as every value here (nominal ones without a governor).
        const TimeScalingMetrics& ts = l.time_scaling;
        d["time_scaled"] = ts.enabled;
        d["time_lost_s"] = ts.time_lost_s;
        d["min_path_speed"] = ts.min_path_speed;
        d["slowed_share"] = ts.slowed_share;
        return d;
      },
      result_doc<RunMetrics>(
          "The run's metrics, accumulated in C++ over every simulated step (docs/scenarios.md), a dict of numbers: "
          "RunMetrics' fields (its field list, but the steps section: step_statistics())")
          .append("\n  fault_steps: steps the controller was in ControllerStatus.FAULT"
                  "\n  faulted: fault_steps > 0"
                  "\nand the time-scaling governor's time_scaled, time_lost_s (NaN when the path was not finished), "
                  "min_path_speed, slowed_share (share of periods with s' < 1): 0, 0, 1, 0 without a governor.")
          .c_str());
  log.def_property_readonly_static(
      "run_metrics_fields", [](const py::object&) { return result_field_names<RunMetrics>(); },
      "Every field of RunMetrics' list: the keys of metrics() and of step_statistics().");
  log.def_property_readonly_static(
      "time_scaling_fields", [](const py::object&) { return result_field_names<TimeScalingMetrics>(); },
      "The keys of time_scaling (TimeScalingMetrics' field list; also the harness report's time_scaling).");
  log.def_property_readonly("time_scaling", [](const SimulationLog& l) { return result_dict(l.time_scaling); },
                            result_doc<TimeScalingMetrics>("the time-scaling governor's figures (docs/time_scaling.md), a dict:")
                                .c_str());
  log.def_property_readonly("time_lost_s", [](const SimulationLog& l) { return l.time_scaling.time_lost_s; },
                            "the run's end time minus the path's duration [s] (0 without a governor; NaN when the "
                            "path was not finished)");
  log.def_property_readonly("min_path_speed", [](const SimulationLog& l) { return l.time_scaling.min_path_speed; },
                            "min s' over the run (1 without a governor)");
  log.def_property_readonly("slowed_share", [](const SimulationLog& l) { return l.time_scaling.slowed_share; },
                            "share of periods with s' < 1 (0 without a governor)");
  log.def_property_readonly("path_rmse_tra_mm", [](const SimulationLog& l) { return l.metrics.path_rmse_tra_mm; },
                            "RMS distance of the true position from the reference's geometric path [mm]");

  log.def(
      "step_statistics", [](const SimulationLog& l) { return step_statistics_dict(l.metrics); },
      result_doc<RunMetrics>(
          "The controller's per-step figures over every simulated step, whatever log_every kept, a dict: steps; "
          "compute {median_us, p99_us, p99_9_us, max_us, mean_us} (the compute_* below, under the run logs' names); "
          "and RunMetrics' steps section (status_counts: of the statuses that occurred, by ControllerStatus name):",
          "steps")
          .c_str());
  log.def(
      "compute_percentile_us", [](const SimulationLog& l, double p) {
        if (!(p >= 0.0 && p <= 100.0)) throw py::value_error("p: expected a percentile in [0, 100], got " + std::to_string(p));
        return l.compute_histogram.percentile(p);
      },
      py::arg("p"),
      "Nearest-rank percentile p in [0, 100] of the computation time over every simulated step [us], within "
      "0.481 % of the exact value (the first and last ranks exact; NaN without steps).");

  m.def(
      "simulate",
      [](Controller& controller, const Reference& reference, const py::object& plant_obj, const py::object& duration,
         const py::object& log_every, const py::object& saturation_torque, const py::object& motor_constant,
         const py::object& time_scaling) {
        double d = 0.0;
        if (!duration.is_none()) {
          d = to_double(duration, "duration");
          if (!(d > 0.0)) throw py::value_error("duration: must be positive, got " + std::to_string(d));
        }
        const long long every = to_int(log_every, "log_every");
        if (every < 1 || every > 1000000000LL) {
          throw py::value_error("log_every: expected an integer >= 1, got " + std::to_string(every));
        }
        SimulationOptions options;
        options.duration = d;
        options.log_every = static_cast<int>(every);
        options.time_scaling = time_scaling_of(controller, time_scaling);
        Plant fresh;
        Plant* plant = &fresh;
        if (!plant_obj.is_none()) {
          try {
            plant = &py::cast<Plant&>(plant_obj);
          } catch (const py::cast_error&) {
            throw py::value_error("plant: expected a Plant or None, got " + std::string(py::str(py::repr(plant_obj))));
          }
        }
        RunMetricsSettings metrics;
        metrics.saturation_torque = saturation_torque_of(controller, saturation_torque);
        metrics.motor_constant = to_double(motor_constant, "motor_constant");
        if (const std::string e = metrics.validation_error(); !e.empty()) throw py::value_error(e);
        py::gil_scoped_release release;
        return simulate(controller, reference, *plant, options, metrics);
      },
      py::arg("controller"), py::arg("trajectory"), py::arg("plant") = py::none(), py::arg("duration") = py::none(),
      py::arg("log_every") = 1, py::kw_only(), py::arg("saturation_torque") = py::none(),
      py::arg("motor_constant") = RunMetricsSettings{}.motor_constant, py::arg("time_scaling") = py::none(),
      "Runs the closed loop in C++: the plant (the default Plant() when None) is reset at rest at the trajectory's "
      "start, the controller is reset, and the run lasts `duration` seconds (the trajectory's duration when None). "
      "The log keeps every `log_every`-th control period (memory: 193 B per kept row: X_d, q_d float64; the tracking errors, qd, tau, tau_applied, compute_us and cost float32; X, X_true, q, q_true and t are built on access); SimResult.metrics() "
      "covers every period. saturation_torque [N m] (None: the controller's settings.torque_limit) and "
      "motor_constant k_m [N m/sqrt(W)] set how metrics() counts saturation and copper loss. time_scaling puts the governor "
      "(docs/time_scaling.md) between the trajectory and the controller: None or False: none; True: the defaults with "
      "the controller's settings.torque_limit; a dict: those TimeScalingSettings, torque_limit the controller's unless "
      "given; a TimeScalingSettings: as it is. The run then covers `duration` of the trajectory's own time, plus the "
      "time the governor loses (SimResult.time_scaling).");
}

}  // namespace veloce::bindings
