#pragma once
//! Flat field tables of the controller settings: nested C++ settings structs (pd, cost,
//! parameterization, solver, observer) appear to Python as one level of keywords.

#include <string>
#include <utility>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <veloce/ex_fast_nmpc_pd.hpp>
#include <veloce/pd_controller.hpp>
#include <veloce/pd_feedforward.hpp>

#include "conversions.hpp"
#include "fields.hpp"

namespace veloce::bindings {

//! A 4-vector of shape (4,) whose values may be NaN or infinite: measurements handed to a
//! controller on purpose (fault injection), so only the shape is checked.
inline Vec4 to_vec4_unchecked(const py::handle& obj, const char* name) {
  const DoubleArray a = as_double_array(obj, name);
  if (a.ndim() != 1 || a.shape(0) != 4) {
    throw py::value_error(std::string(name) + ": expected shape (4,), got " + shape_string(a));
  }
  return Vec4(a.data()[0], a.data()[1], a.data()[2], a.data()[3]);
}

//! A decision vector as a numpy array of its length.
inline py::array_t<double> to_numpy_vector(const DecisionVector& v) {
  py::array_t<double> out(v.size());
  for (Eigen::Index i = 0; i < v.size(); ++i) out.mutable_data()[i] = v[i];
  return out;
}

//! Field<Owner> over a member reached by access(owner) -> T&.
template <class Owner, class Access>
Field<Owner> nested_real(const char* name, Access access, const char* doc) {
  return {name, doc, [access](const Owner& o) -> py::object { return py::float_(access(const_cast<Owner&>(o))); },
          [access, name](Owner& o, const py::handle& v) { access(o) = to_double(v, name); }};
}
template <class Owner, class Access>
Field<Owner> nested_int(const char* name, Access access, const char* doc) {
  return {name, doc, [access](const Owner& o) -> py::object { return py::int_(access(const_cast<Owner&>(o))); },
          [access, name](Owner& o, const py::handle& v) {
            const long long x = to_int(v, name);
            if (x < -1000000000LL || x > 1000000000LL) throw py::value_error(std::string(name) + ": integer out of range");
            access(o) = static_cast<int>(x);
          }};
}
template <class Owner, class Access>
Field<Owner> nested_bool(const char* name, Access access, const char* doc) {
  return {name, doc, [access](const Owner& o) -> py::object { return py::bool_(access(const_cast<Owner&>(o))); },
          [access, name](Owner& o, const py::handle& v) { access(o) = to_bool(v, name); }};
}
template <class Owner, class Access>
Field<Owner> nested_vec4(const char* name, Access access, const char* doc) {
  return {name, doc, [access](const Owner& o) -> py::object { return to_numpy(access(const_cast<Owner&>(o))); },
          [access, name](Owner& o, const py::handle& v) { access(o) = to_vec4_or_scalar(v, name); }};
}

//! The PD settings fields, reachable through access(owner) -> PdSettings&.
template <class Owner, class Access>
void add_pd_fields(FieldTable<Owner>& t, Access pd) {
  t.push_back(nested_real<Owner>("kp", [pd](Owner& o) -> double& { return pd(o).kp; }, "proportional gain [N m/rad]"));
  t.push_back(nested_real<Owner>("kd", [pd](Owner& o) -> double& { return pd(o).kd; }, "derivative gain [N m s/rad]"));
  t.push_back(nested_real<Owner>("torque_limit", [pd](Owner& o) -> double& { return pd(o).torque_limit; },
                                 "saturation of the output torque [N m]"));
  t.push_back(nested_real<Owner>("max_joint_angle", [pd](Owner& o) -> double& { return pd(o).max_joint_angle; },
                                 "|q| beyond this is a bad measurement (fault) [rad]"));
  t.push_back(nested_real<Owner>("max_joint_velocity",
                                 [pd](Owner& o) -> double& { return pd(o).max_joint_velocity; },
                                 "|qd| beyond this is a bad measurement (fault) [rad/s]"));
}

inline const FieldTable<PdSettings>& pd_setting_fields() {
  static const FieldTable<PdSettings> table = [] {
    FieldTable<PdSettings> t;
    add_pd_fields(t, [](PdSettings& s) -> PdSettings& { return s; });
    return t;
  }();
  return table;
}

//! PD + feedforward: the PD fields, then the feedforward's scale.
inline const FieldTable<PdFeedforwardSettings>& pd_ff_setting_fields() {
  static const FieldTable<PdFeedforwardSettings> table = [] {
    using O = PdFeedforwardSettings;
    FieldTable<O> t;
    add_pd_fields(t, [](O& o) -> PdSettings& { return o.pd; });
    t.push_back(nested_real<O>("feedforward_scale", [](O& o) -> double& { return o.feedforward_scale; },
                               "factor on the inverse-dynamics feedforward (1: full, 0: plain PD)"));
    return t;
  }();
  return table;
}

//! The C++ paths of a validation message ("parameterization.lambda must be ...", "cost.horizon
//! must be ...") rewritten as the Python keywords of the flat field table ("lambda_ must be
//! ..."), so that every message names what the caller typed. The leading path (up to the first
//! space or colon) is looked up: a few renamed fields by their C++ path, the rest by the last
//! path component when that is a field of the table.
template <class Owner>
std::string python_names(const std::string& message, const FieldTable<Owner>& table) {
  static const std::pair<const char*, const char*> renamed[] = {
      {"parameterization.lambda", "lambda_"},
      {"parameterization.torque_limit", "nmpc_torque_limit"},
      {"observer.enabled", "observer"},
      {"observer.bandwidth_hz", "observer_bandwidth_hz"},
      {"observer.damping", "observer_damping"},
      {"observer.period", "period"},
      {"forward_kinematics.max_iterations", "fk_max_iterations"},
      {"forward_kinematics.tolerance", "fk_tolerance"},
      {"lambda", "lambda_"},
  };
  const std::size_t end = message.find_first_of(" :");
  const std::string path = message.substr(0, end);
  const std::string rest = end == std::string::npos ? std::string() : message.substr(end);
  const auto is_field = [&table](const std::string& name) {
    for (const auto& f : table) {
      if (f.name == name) return true;
    }
    return false;
  };
  for (const auto& [cpp, python] : renamed) {
    if (path == cpp && is_field(python)) return python + rest;
  }
  const std::size_t dot = path.rfind('.');
  if (dot != std::string::npos) {
    const std::string last = path.substr(dot + 1);
    if (is_field(last)) return last + rest;
    // e.g. "observer.estimate_disturbance" -> a field of the same name
  }
  return message;
}

//! Settings from defaults (or a settings object) with keywords applied, then validated: the
//! construction path of every controller binding (ValueError naming the field).
template <class Settings>
Settings settings_from(const py::handle& base, const py::dict& kwargs, const FieldTable<Settings>& table,
                       const char* type_name) {
  Settings s;
  if (!base.is_none()) {
    try {
      s = py::cast<Settings>(base);
    } catch (const py::cast_error&) {
      // The Python name of the settings class (PdSettings), not of the controller (PD).
      const std::string settings_name = py::str(py::type::of<Settings>().attr("__name__"));
      throw py::value_error("settings: expected a " + settings_name + " or None, got " +
                            std::string(py::str(py::repr(base))));
    }
  }
  apply_kwargs(s, table, kwargs, type_name, "setting");
  const std::string error = s.validation_error();
  if (!error.empty()) throw py::value_error(python_names(error, table));
  return s;
}

//! A settings struct as a Python class: keyword constructor, fields, validation_error, field_names.
template <class Settings, class PyClass>
void def_settings_class(PyClass& cls, const FieldTable<Settings>& table, const char* type_name) {
  cls.def(py::init([&table, type_name](const py::kwargs& kwargs) {
            return settings_from<Settings>(py::none(), kwargs, table, type_name);
          }),
          "Defaults with the given settings replaced, validated (ValueError naming the setting).");
  def_fields(cls, table, type_name);
  cls.def("validation_error", &Settings::validation_error, "An empty string when valid, else why not.");
  cls.def_property_readonly_static(
      "field_names",
      [&table](const py::object&) {
        py::list names;
        for (const auto& f : table) names.append(f.name);
        return py::tuple(names);
      },
      "Names of the settings, in order.");
}

inline const char* momentum_name(MomentumRule r) { return r == MomentumRule::kNesterov ? "nesterov" : "constant"; }

//! The cost and prediction fields (NmpcCostSettings at owner.cost).
template <class Owner>
void add_cost_fields(FieldTable<Owner>& t) {
  using O = Owner;
  t.push_back(nested_int<O>("horizon", [](O& o) -> int& { return o.cost.horizon; }, "N_p, prediction steps"));
  t.push_back(nested_int<O>("prediction_step_periods", [](O& o) -> int& { return o.cost.prediction_step_periods; },
                            "prediction step h in control periods"));
  t.push_back(nested_real<O>("settling_time", [](O& o) -> double& { return o.cost.settling_time; },
                             "t_r of the reference filter, eq. (5) [s]"));
  t.push_back(nested_vec4<O>("pose_weight", [](O& o) -> Vec4& { return o.cost.pose_weight; },
                             "stage weight W on the pose error (x, y, z, alpha)"));
  t.push_back(nested_real<O>("terminal_weight", [](O& o) -> double& { return o.cost.terminal_weight; },
                             "λ_J, weight of the terminal term"));
  t.push_back(nested_vec4<O>("terminal_pose_weight", [](O& o) -> Vec4& { return o.cost.terminal_pose_weight; },
                             "terminal weight W_p on the pose"));
  t.push_back(nested_vec4<O>("terminal_velocity_weight",
                             [](O& o) -> Vec4& { return o.cost.terminal_velocity_weight; },
                             "terminal weight W_v on the velocity"));
  t.push_back(nested_real<O>("move_weight", [](O& o) -> double& { return o.cost.move_weight; },
                             "move suppression, relative to the first move's curvature"));
  t.push_back(nested_bool<O>("pd_in_prediction", [](O& o) -> bool& { return o.cost.pd_in_prediction; },
                             "predict under Γ_NMPC + Γ_PD (True) or Γ_NMPC alone"));
  t.push_back(nested_bool<O>("reference_feedforward", [](O& o) -> bool& { return o.cost.reference_feedforward; },
                             "add the reference's inverse-dynamics torque to Γ_NMPC + Γ_PD (prediction and output)"));
  t.push_back(nested_int<O>("fk_max_iterations", [](O& o) -> int& { return o.forward_kinematics.max_iterations; },
                            "Newton cap of the measured pose's forward kinematics"));
  t.push_back(nested_real<O>("fk_tolerance", [](O& o) -> double& { return o.forward_kinematics.tolerance; },
                             "forward kinematics tolerance [rad]"));
}

//! The measurement front end: forward kinematics, observer, the PD term's velocity source.
template <class Owner>
void add_estimator_fields(FieldTable<Owner>& t) {
  using O = Owner;
  t.push_back(nested_bool<O>("observer", [](O& o) -> bool& { return o.observer.enabled; },
                             "model-based state observer on (True) or the raw measurement"));
  t.push_back(nested_real<O>("observer_bandwidth_hz", [](O& o) -> double& { return o.observer.bandwidth_hz; },
                             "observer error-dynamics bandwidth [Hz]"));
  t.push_back(nested_real<O>("observer_damping", [](O& o) -> double& { return o.observer.damping; },
                             "observer damping (second-order observer only)"));
  t.push_back(nested_bool<O>("estimate_disturbance", [](O& o) -> bool& { return o.observer.estimate_disturbance; },
                             "observer estimates an acceleration offset (offset-free prediction)"));
  t.push_back(nested_bool<O>("pd_uses_observer", [](O& o) -> bool& { return o.pd_uses_observer; },
                             "the PD term's velocity from the observer (True) or the drive"));
}

//! The parameterized-NMPC settings shared by every NMPC-PD (everything but the solver).
template <class Owner>
void add_nmpc_fields(FieldTable<Owner>& t) {
  using O = Owner;
  add_pd_fields(t, [](O& o) -> PdSettings& { return o.pd; });
  t.push_back(nested_real<O>("lambda_", [](O& o) -> double& { return o.parameterization.lambda; },
                             "λ, decay rate of the exponential parameterization [1/s] (Table II: 180)"));
  t.push_back(nested_int<O>("q", [](O& o) -> int& { return o.parameterization.q; },
                            "ratio of the second exponential's rate: 1 (Table II) or >= 2"));
  t.push_back(Field<O>{"period", "control period T_e [s] (parameterization and observer)",
                       [](const O& o) -> py::object { return py::float_(o.parameterization.period); },
                       [](O& o, const py::handle& v) {
                         o.parameterization.period = to_double(v, "period");
                         o.observer.period = o.parameterization.period;
                       }});
  t.push_back(nested_vec4<O>("delta_max", [](O& o) -> Vec4& { return o.parameterization.delta_max; },
                             "largest NMPC torque change per period, eq. (9), scalar or (4,) [N m]"));
  t.push_back(nested_real<O>("nmpc_torque_limit", [](O& o) -> double& { return o.parameterization.torque_limit; },
                             "bound on the NMPC torque sequence, eq. (7) [N m]"));
  add_cost_fields(t);
  add_estimator_fields(t);
  t.push_back(nested_bool<O>("nmpc", [](O& o) -> bool& { return o.nmpc_enabled; },
                             "False: no NMPC term (the ablation 'PD on the observer's velocity')"));
  t.push_back(nested_bool<O>("shift_warm_start", [](O& o) -> bool& { return o.shift_warm_start; },
                             "warm start from the last plan shifted by one period (True) or the last decision"));
}

inline const FieldTable<ExFastNmpcPdSettings>& exfast_setting_fields() {
  static const FieldTable<ExFastNmpcPdSettings> table = [] {
    using O = ExFastNmpcPdSettings;
    FieldTable<O> t;
    add_nmpc_fields(t);
    t.push_back(nested_int<O>("max_iterations", [](O& o) -> int& { return o.solver.max_iterations; },
                              "fast gradient iteration cap"));
    t.push_back(nested_real<O>("tolerance", [](O& o) -> double& { return o.solver.tolerance; },
                               "fast gradient tolerance on the projected step"));
    t.push_back(Field<O>{"momentum", "'nesterov' (default) or 'constant' (uses beta)",
                         [](const O& o) -> py::object { return py::str(momentum_name(o.solver.momentum)); },
                         [](O& o, const py::handle& v) {
                           const std::string s = py::isinstance<py::str>(v) ? py::cast<std::string>(v) : "";
                           if (s == "nesterov") {
                             o.solver.momentum = MomentumRule::kNesterov;
                           } else if (s == "constant") {
                             o.solver.momentum = MomentumRule::kConstant;
                           } else {
                             throw py::value_error("momentum: expected 'nesterov' or 'constant', got " +
                                                   std::string(py::str(py::repr(v))));
                           }
                         }});
    t.push_back(nested_real<O>("beta", [](O& o) -> double& { return o.solver.beta; },
                               "constant momentum β in [0, 1) (momentum='constant')"));
    t.push_back(nested_real<O>("lipschitz_safety", [](O& o) -> double& { return o.solver.lipschitz_safety; },
                               "factor on the Lipschitz estimate"));
    t.push_back(nested_bool<O>("restart", [](O& o) -> bool& { return o.solver.restart; },
                               "gradient restart of the momentum"));
    t.push_back(nested_bool<O>("gauss_newton", [](O& o) -> bool& { return o.solver.gauss_newton; },
                               "projected Gauss-Newton with fast-gradient box QPs (True) or Algorithm 1 on the cost"));
    t.push_back(nested_int<O>("max_linearizations", [](O& o) -> int& { return o.solver.max_linearizations; },
                              "cap on Gauss-Newton models (evaluations with sensitivities) per step"));
    t.push_back(nested_int<O>("max_qp_iterations", [](O& o) -> int& { return o.solver.max_qp_iterations; },
                              "cap on fast gradient iterations per box QP"));
    t.push_back(nested_real<O>("cost_tolerance", [](O& o) -> double& { return o.solver.cost_tolerance; },
                               "second stopping test: model decrease at most this times |J| [-]"));
    t.push_back(nested_real<O>("time_budget_us", [](O& o) -> double& { return o.solver.time_budget_us; },
                               "solver time budget per step [us]; 0: none (status TIME_LIMIT when hit)"));
    t.push_back(nested_int<O>("active_set_solves", [](O& o) -> int& { return o.solver.active_set_solves; },
                              "active-set solves per box QP before the fast gradient iteration, 0..64; 0: none"));
    return t;
  }();
  return table;
}

}  // namespace veloce::bindings
