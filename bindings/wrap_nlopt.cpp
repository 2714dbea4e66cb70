//! The NLopt backends (nlopt_solver.hpp, nlopt_parameterized_nmpc.hpp, classical_nmpc.hpp) and
//! the solver comparison (solver_comparison.hpp), with their settings as flat keyword fields:
//!   NloptParameterizedNmpc(algorithm="LD_SLSQP", horizon=5, xtol_rel=1e-6, ...),
//!   ClassicalNmpc(horizon=5, algorithm="LD_MMA", rate_limit=0.05, ...),
//!   compare_solvers(horizons=[1, 5], algorithms=["LD_SLSQP"], ...) -> dict.
//! An unknown algorithm name raises ValueError listing the valid ones.

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <veloce/classical_nmpc.hpp>
#include <veloce/error.hpp>
#include <veloce/nlopt_parameterized_nmpc.hpp>
#include <veloce/nlopt_solver.hpp>
#include <veloce/solver_comparison.hpp>

#include "controller_fields.hpp"
#include "conversions.hpp"
#include "fields.hpp"
#include "result_fields.hpp"
#include "settings_class.hpp"
#include "wrappers.hpp"

namespace veloce::bindings {

namespace {

//! The NLopt settings fields, reachable through access(owner) -> NloptSettings&.
const FieldTable<NloptSettings>& nlopt_setting_fields() {
  static const FieldTable<NloptSettings> table = flat_table<NloptSettings>();
  return table;
}

py::dict timing_dict(const TimingStatistics& t) {
  py::dict d;
  d["median"] = t.median;
  d["p99"] = t.p99;
  d["max"] = t.max;
  d["mean"] = t.mean;
  return d;
}

py::dict run_dict(const ComparisonRun& r) {
  py::dict d;
  d["family"] = r.family;
  d["solver"] = r.solver;
  d["horizon"] = r.horizon;
  d["decision_size"] = r.decision_size;
  d["duration_s"] = r.duration;
  d["shortened"] = r.shortened;
  d["budget_limited"] = r.budget_limited;
  d["steps"] = r.steps;
  d["compute_us"] = timing_dict(r.compute_us);
  d["exfast_window_us"] = timing_dict(r.exfast_window);
  d["speed_ratio_median"] = r.speed_ratio_median;
  d["speed_ratio_p99"] = r.speed_ratio_p99;
  d["mean_iterations"] = r.mean_iterations;
  py::dict status;  // every ControllerStatus by its spelling (to_string), zeros too
  for (const auto& n : enum_names(ControllerStatus{})) status[n.name] = r.status_counts[static_cast<std::size_t>(n.value)];
  d["status_counts"] = status;
  d["tracking"] = result_dict(r.tracking);
  d["exfast_window_tracking"] = result_dict(r.exfast_tracking_window);
  py::dict gap;
  gap["samples"] = r.cost_gap.samples;
  gap["relative_median"] = r.cost_gap.relative_median;
  gap["relative_max"] = r.cost_gap.relative_max;
  gap["reducible_median"] = r.cost_gap.reducible_median;
  gap["reducible_max"] = r.cost_gap.reducible_max;
  gap["absolute_max"] = r.cost_gap.absolute_max;
  d["cost_gap"] = gap;
  d["error"] = r.error;
  return d;
}

template <class T>
T cast_or_default(const py::object& obj, const char* name, const char* type_name) {
  if (obj.is_none()) return T{};
  try {
    return py::cast<T>(obj);
  } catch (const py::cast_error&) {
    throw py::value_error(std::string(name) + ": expected a " + type_name + " or None, got " +
                          std::string(py::str(py::repr(obj))));
  }
}

template <class Controller_, class PyClass>
void def_nmpc_properties(PyClass& cls) {
  cls.def_property_readonly(
      "nmpc_torque", [](const Controller_& c) { return to_numpy(c.nmpc_torque()); }, "Γ_NMPC of the last step [N m]");
  cls.def_property_readonly(
      "pd_torque", [](const Controller_& c) { return to_numpy(c.pd_torque()); }, "Γ_PD of the last step [N m]");
  cls.def_property_readonly(
      "estimated_pose", [](const Controller_& c) { return to_numpy(c.observer().pose()); },
      "the observer's pose estimate of the last step");
  cls.def_property_readonly(
      "estimated_velocity", [](const Controller_& c) { return to_numpy(c.observer().velocity()); },
      "the observer's velocity estimate of the last step");
  cls.def_property_readonly("last_nlopt_code", &Controller_::last_nlopt_code,
                            "NLopt's nlopt_result of the last solve (negative: an NLopt failure)");
}

}  // namespace

void wrap_nlopt(py::module_& m) {
  m.def(
      "nlopt_algorithms", [] { return py::tuple(py::cast(nlopt_algorithm_names())); },
      "The NLopt algorithms the NLopt backends accept (all honour bound constraints).");

  py::class_<NloptSettings> nlopt_settings(m, "NloptSettings", R"pbdoc(
    Settings of an NLopt solve: algorithm, tolerances (0 switches one off), maxeval, maxtime [s].
  )pbdoc");
  def_settings_from_list<NloptSettings>(nlopt_settings, "NloptSettings");
  py::class_<TorqueSequenceSettings> seq(m, "TorqueSequenceSettings",
                                         "The decision of the classical NMPC beyond the cost: T_e, Γ_max, rate limit, δ.");
  def_settings_from_list<TorqueSequenceSettings>(seq, "TorqueSequenceSettings", false);

  // --- The parameterized NMPC-PD solved by NLopt ------------------------------------------
  py::class_<NloptParameterizedNmpcSettings> ns(m, "NloptNmpcSettings", R"pbdoc(
    Settings of NloptParameterizedNmpc (C++ NloptParameterizedNmpcSettings): those of the
    Ex-Fast NMPC-PD but the fast gradient solver's, with the NLopt settings as solver. Nested
    as in C++ and flat as keywords; field_names and schema() list them (from the field list).
  )pbdoc");
  def_settings_from_list<NloptParameterizedNmpcSettings>(ns, "NloptNmpcSettings");
  m.attr("NloptParameterizedNmpcSettings") = ns;  // the C++ name (NloptNmpcSettings kept)

  py::class_<NloptParameterizedNmpc, Controller> nl(m, "NloptParameterizedNmpc", R"pbdoc(
    The exponentially parameterized NMPC-PD of the Ex-Fast NMPC-PD (same problem, cost, exact
    gradients and warm start) solved by NLopt: the paper's slower alternative.

    NloptParameterizedNmpc(settings=None, params=None, **settings), e.g.
    NloptParameterizedNmpc(algorithm="LN_BOBYQA", horizon=5, xtol_rel=1e-8).
    An unknown algorithm raises ValueError listing the valid ones (nlopt_algorithms()).
  )pbdoc");
  nl.def(py::init([](const py::object& settings, const py::object& params, const py::kwargs& kwargs) {
           const NloptParameterizedNmpcSettings s =
               controller_settings<NloptParameterizedNmpcSettings>(settings, kwargs, "NloptParameterizedNmpc");
           const Model model(params_from(params));
           return construct_validated(s, kwargs, [&] { return std::make_unique<NloptParameterizedNmpc>(model, s); });
         }),
         py::arg("settings") = py::none(), py::arg("params") = py::none());
  nl.def_property_readonly("settings", [](const NloptParameterizedNmpc& c) { return c.settings(); });
  nl.def_property_readonly("algorithm", [](const NloptParameterizedNmpc& c) { return c.settings().solver.algorithm; });
  nl.def_property_readonly(
      "decision", [](const NloptParameterizedNmpc& c) { return to_numpy_vector(c.decision()); },
      "the decision p (and s for q >= 2) of the last step");
  def_nmpc_properties<NloptParameterizedNmpc>(nl);

  // --- The classical NMPC -----------------------------------------------------------------
  py::class_<ClassicalNmpcSettings> cs(m, "ClassicalNmpcSettings", R"pbdoc(
    Settings of ClassicalNmpc: the PD term, the torque sequence, the cost, forward kinematics,
    the observer and the NLopt solver. Nested as in C++ and flat as keywords; field_names and
    schema() list them (from the field list).
  )pbdoc");
  def_settings_from_list<ClassicalNmpcSettings>(cs, "ClassicalNmpcSettings");

  py::class_<ClassicalNmpc, Controller> cl(m, "ClassicalNmpc", R"pbdoc(
    The classical NMPC: the whole torque sequence over the horizon (4 N_p variables, in units of
    the torque bound, box [-8, 8] N m, optional rate bounds) optimized to convergence by NLopt on
    the cost of the parameterized NMPC, warm-started by shifting the last solution, plus the PD term.

    ClassicalNmpc(settings=None, params=None, **settings), e.g.
    ClassicalNmpc(horizon=5, algorithm="LD_SLSQP", rate_limit=0.05).
    An unknown algorithm raises ValueError listing the valid ones (nlopt_algorithms()).
  )pbdoc");
  cl.def(py::init([](const py::object& settings, const py::object& params, const py::kwargs& kwargs) {
           const ClassicalNmpcSettings s = controller_settings<ClassicalNmpcSettings>(settings, kwargs, "ClassicalNmpc");
           const Model model(params_from(params));
           return construct_validated(s, kwargs, [&] { return std::make_unique<ClassicalNmpc>(model, s); });
         }),
         py::arg("settings") = py::none(), py::arg("params") = py::none());
  cl.def_property_readonly("settings", [](const ClassicalNmpc& c) { return c.settings(); });
  cl.def_property_readonly("algorithm", [](const ClassicalNmpc& c) { return c.settings().solver.algorithm; });
  cl.def_property_readonly(
      "decision",
      [](const ClassicalNmpc& c) {
        const SequenceVector& u = c.decision();
        py::array_t<double> out({static_cast<py::ssize_t>(u.size() / 4), py::ssize_t{4}});
        for (Eigen::Index i = 0; i < u.size(); ++i) out.mutable_data()[i] = u[i];
        return out;
      },
      "the torque sequence of the last step, shape (N_p, 4), in units of nmpc_torque_limit");
  def_nmpc_properties<ClassicalNmpc>(cl);

  // --- The comparison ---------------------------------------------------------------------
  m.def(
      "compare_solvers",
      [](const std::vector<int>& horizons, const std::vector<std::string>& algorithms, const py::object& duration_fast,
         const py::object& duration_slow, const py::object& cost_samples, const py::object& slow_run_budget_s,
         const py::object& min_slow_steps, const py::object& probe_steps, const py::object& run_parameterized,
         const py::object& run_classical,
         const py::object& exfast, const py::object& nlopt, const py::object& classical, const py::object& plant,
         const py::object& params) {
        SolverComparisonSettings s;
        s.horizons = horizons;
        s.algorithms = algorithms;
        // Strict scalars (no bools or strings as numbers), each error naming the Python keyword.
        s.duration_fast = to_double(duration_fast, "duration_fast");
        if (s.duration_fast < 0.0) {
          throw py::value_error("duration_fast: must be >= 0 (0: the whole scenario), got " +
                                std::string(py::str(py::repr(duration_fast))));
        }
        s.duration_slow = to_double(duration_slow, "duration_slow");
        const auto small_int = [](const py::object& v, const char* name) {
          const long long x = to_int(v, name);
          if (x < -1000000000LL || x > 1000000000LL) throw py::value_error(std::string(name) + ": integer out of range");
          return static_cast<int>(x);
        };
        s.cost_samples = small_int(cost_samples, "cost_samples");
        s.slow_run_budget_s = to_double(slow_run_budget_s, "slow_run_budget_s");
        s.min_slow_steps = small_int(min_slow_steps, "min_slow_steps");
        s.probe_steps = small_int(probe_steps, "probe_steps");
        s.run_parameterized = to_bool(run_parameterized, "run_parameterized");
        s.run_classical = to_bool(run_classical, "run_classical");
        if (!exfast.is_none()) s.exfast = cast_or_default<ExFastNmpcPdSettings>(exfast, "exfast", "ExFastSettings");
        if (!nlopt.is_none()) s.nlopt = cast_or_default<NloptSettings>(nlopt, "nlopt", "NloptSettings");
        if (!classical.is_none()) {
          s.classical = cast_or_default<ClassicalNmpcSettings>(classical, "classical", "ClassicalNmpcSettings");
        }
        if (!plant.is_none()) s.plant = cast_or_default<PlantOptions>(plant, "plant", "PlantOptions");
        s.params = params_from(params);
        const std::string error = s.validation_error();
        if (!error.empty()) throw py::value_error(error);
        SolverComparison result;
        {
          py::gil_scoped_release release;
          result = compare_solvers(s);
        }
        py::list runs;
        for (const ComparisonRun& r : result.runs) runs.append(run_dict(r));
        py::dict out;
        out["runs"] = runs;
        out["wall_time_s"] = result.wall_time_s;
        out["period_s"] = s.plant.period;
        out["duration_fast_s"] = s.duration_fast;
        out["duration_slow_s"] = s.duration_slow;
        out["cost_samples"] = s.cost_samples;
        out["slow_run_budget_s"] = s.slow_run_budget_s;
        out["min_slow_steps"] = s.min_slow_steps;
        py::dict nl_settings;
        for (const auto& f : nlopt_setting_fields()) nl_settings[py::str(f.name)] = f.get(s.nlopt);
        out["nlopt_settings"] = nl_settings;
        py::dict ref_settings;
        for (const auto& f : nlopt_setting_fields()) ref_settings[py::str(f.name)] = f.get(s.reference);
        out["reference_settings"] = ref_settings;
        return out;
      },
      py::arg("horizons") = std::vector<int>{1, 5, 10, 20},
      py::arg("algorithms") = std::vector<std::string>{"LD_SLSQP", "LD_MMA", "LD_LBFGS", "LN_COBYLA", "LN_BOBYQA"},
      py::arg("duration_fast") = 13.0, py::arg("duration_slow") = 0.1, py::arg("cost_samples") = 10,
      py::arg("slow_run_budget_s") = 60.0, py::arg("min_slow_steps") = 20, py::arg("probe_steps") = 5,
      py::arg("run_parameterized") = true, py::arg("run_classical") = true, py::arg("exfast") = py::none(),
      py::arg("nlopt") = py::none(), py::arg("classical") = py::none(), py::arg("plant") = py::none(),
      py::arg("params") = py::none(),
      R"pbdoc(
    The computation-time comparison of the paper's Fig. 4, run in C++ (the GIL is released).

    Per horizon: the Ex-Fast NMPC-PD over duration_fast seconds of the paper's scenario (0:
    all of it; negative is a ValueError), then for every algorithm the NLopt-parameterized NMPC and the classical NMPC over
    duration_slow seconds (a shortened run from t = 0), each paired with a fresh Ex-Fast run over
    the same window just before it (speed ratios use that pair). A slow run that a probe_steps probe
    says would take more than slow_run_budget_s of wall time is shortened further (to no fewer
    than min_slow_steps steps; 'budget_limited' in its record). exfast, nlopt (tolerances; the
    algorithm is set per run), classical and plant are settings objects (None: defaults).
    Returns {'runs': [...], 'wall_time_s', ...}; every run has family, solver, horizon,
    compute_us {median, p99, max, mean}, speed ratios, status counts, tracking RMSE and the cost
    gap to a tight-tolerance reference optimum at cost_samples sampled steps.
  )pbdoc");
}

}  // namespace veloce::bindings
