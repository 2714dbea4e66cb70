//! Controllers: veloce::Controller and its implementations (controller.hpp, pd_controller.hpp,
//! pd_feedforward.hpp, ex_fast_nmpc_pd.hpp), with their settings as flat keyword fields:
//!   PD(kp=4000, kd=110, torque_limit=8), PDFeedforward(kp=4000, feedforward_scale=1),
//!   ExFastNmpcPd(horizon=5, delta_max=0.02, ...).
//! Settings objects (PdSettings, PdFeedforwardSettings, ExFastSettings) take the same keywords.

#include <string>

#include <pybind11/pybind11.h>

#include <veloce/error.hpp>
#include <veloce/ex_fast_nmpc_pd.hpp>
#include <veloce/pd_controller.hpp>
#include <veloce/pd_feedforward.hpp>

#include "conversions.hpp"
#include "controller_fields.hpp"
#include "fields.hpp"
#include "result_fields.hpp"
#include "settings_class.hpp"
#include "wrappers.hpp"

namespace veloce::bindings {

void wrap_controllers(py::module_& m) {
  def_enum_from_names<ControllerStatus>(m, "ControllerStatus", "Outcome of one control step.");

  py::class_<Controller> base(m, "Controller", R"pbdoc(
    A torque controller at a fixed period (the C++ real-time interface). step() computes one
    torque from a joint measurement, a reference and the time; simulate() and the real-time
    harness run any Controller.
  )pbdoc");
  base.def(
      "step",
      [](Controller& c, const py::object& q, const py::object& qd, const Reference& reference, const py::object& t_obj) {
        const double t = to_double(t_obj, "t");  // NaN or inf time: ValueError here (a fault inside step())
        const Measurement meas{to_vec4_unchecked(q, "q"), to_vec4_unchecked(qd, "qd")};
        Vec4 torque;
        const StepInfo info = c.step(meas, reference, t, torque);
        return py::make_tuple(to_numpy(torque), result_dict<EnumAs::kName>(info));
      },
      py::arg("q"), py::arg("qd"), py::arg("reference"), py::arg("t"),
      result_doc<StepInfo>(
          "(torque, info): one control step. q and qd must have shape (4,); NaN or out-of-range values are accepted "
          "on purpose and put the controller in its latched fault state (zero torque), as on the robot. t must be "
          "a finite number [s] (ValueError otherwise). info is the step's StepInfo (status spelled 'ok', "
          "'max_iterations', 'time_limit', 'solver_failure' or 'fault'):")
          .c_str());
  base.def_property_readonly_static(
      "step_info_fields", [](const py::object&) { return result_field_names<StepInfo>(); },
      "The keys of step()'s info dict (StepInfo's field list).");
  base.def("reset", &Controller::reset, "Forgets warm starts, filters and a latched fault.");
  base.def_property_readonly("name", [](const Controller& c) { return std::string(c.name()); });
  base.def_property_readonly("faulted", &Controller::faulted, "True while a fault is latched.");

  // --- PD ---------------------------------------------------------------------------------
  py::class_<PdSettings> pd_settings(m, "PdSettings", "Settings of the joint-space PD (Table II defaults).");
  def_settings_from_list<PdSettings>(pd_settings, "PD");

  // The structs nested in the NMPC settings, 1:1 with C++ (their fields by C++ name).
  py::class_<ParameterizationSettings> par(m, "ParameterizationSettings",
                                           "The exponential parameterization of the NMPC torque (Table II).");
  def_settings_from_list<ParameterizationSettings>(par, "ParameterizationSettings", false);
  py::class_<NmpcCostSettings> cost(m, "NmpcCostSettings", "Cost and prediction of the NMPC.");
  def_settings_from_list<NmpcCostSettings>(cost, "NmpcCostSettings", false);
  py::class_<ObserverSettings> obs(m, "ObserverSettings", R"pbdoc(
    The model-based state observer. Truthy when enabled, so that code reading the flat
    ``settings.observer`` as a bool keeps working.
  )pbdoc");
  def_settings_from_list<ObserverSettings>(obs, "ObserverSettings", false);
  obs.def("__bool__", [](const ObserverSettings& o) { return o.enabled; });
  py::class_<FastGradientSettings> fg(m, "FastGradientSettings", "The fast gradient solver (Algorithm 1).");
  def_settings_from_list<FastGradientSettings>(fg, "FastGradientSettings", false);

  py::class_<PdController, Controller> pd(m, "PD", R"pbdoc(
    The standard joint-space PD of the paper: Sat(Kp (q_d - q) + Kd (qd_d - qd)).

    PD(settings=None, **settings), e.g. PD(kp=4000, kd=110, torque_limit=8).
  )pbdoc");
  pd.def(py::init([](const py::object& settings, const py::kwargs& kwargs) {
           const PdSettings s = controller_settings<PdSettings>(settings, kwargs, "PD");
           return construct_validated(s, kwargs, [&] { return PdController(s); });
         }),
         py::arg("settings") = py::none());
  pd.def_property_readonly("settings", [](const PdController& c) { return c.settings(); });

  // --- PD + inverse-dynamics feedforward ---------------------------------------------------
  py::class_<PdFeedforwardSettings> ff_settings(m, "PdFeedforwardSettings",
                                                "Settings of the PD + feedforward: the PD's (Table II defaults) and "
                                                "feedforward_scale.");
  def_settings_from_list<PdFeedforwardSettings>(ff_settings, "PdFeedforwardSettings");

  py::class_<PdFeedforwardController, Controller> ff(m, "PDFeedforward", R"pbdoc(
    PD plus the inverse-dynamics feedforward of the desired trajectory (computed torque, the
    industrial baseline): Sat(s_ff ID(X_d, Xd_d, Xdd_d) + Kp (q_d - q) + Kd (qd_d - qd)), with
    ID the inverse dynamics of the controller's model at the reference sample.

    PDFeedforward(settings=None, params=None, **settings): params the VeloceParams of the
    controller's model (the nominal robot when None), e.g. PDFeedforward(kp=4000, kd=110).
  )pbdoc");
  ff.def(py::init([](const py::object& settings, const py::object& params, const py::kwargs& kwargs) {
           const PdFeedforwardSettings s = controller_settings<PdFeedforwardSettings>(settings, kwargs, "PDFeedforward");
           const Model model(params_from(params));
           return construct_validated(s, kwargs, [&] { return PdFeedforwardController(model, s); });
         }),
         py::arg("settings") = py::none(), py::arg("params") = py::none());
  ff.def_property_readonly("settings", [](const PdFeedforwardController& c) { return c.settings(); });
  ff.def_property_readonly(
      "feedforward_torque", [](const PdFeedforwardController& c) { return to_numpy(c.feedforward_torque()); },
      "s_ff times the inverse-dynamics torque of the last step, before saturation [N m]");

  // --- Ex-Fast NMPC-PD --------------------------------------------------------------------
  py::class_<ExFastNmpcPdSettings> ex_settings(m, "ExFastSettings", R"pbdoc(
    Settings of the Ex-Fast NMPC-PD, nested as in C++ (pd, parameterization, cost,
    forward_kinematics, observer, solver) and flat as keywords (field_names: horizon,
    lambda_, observer, ...; docs/architecture.md, docs/controllers.md).
  )pbdoc");
  def_settings_from_list<ExFastNmpcPdSettings>(ex_settings, "ExFastNmpcPd");
  m.attr("ExFastNmpcPdSettings") = ex_settings;  // the C++ name (ExFastSettings kept)

  py::class_<ExFastNmpcPd, Controller> ex(m, "ExFastNmpcPd", R"pbdoc(
    The paper's Ex-Fast NMPC-PD (eq. 13): the exponentially parameterized NMPC solved by the
    fast gradient solver, plus the PD term, saturated.

    ExFastNmpcPd(settings=None, params=None, **settings): params the VeloceParams of the
    controller's model (the nominal robot when None), e.g. ExFastNmpcPd(horizon=5).
  )pbdoc");
  ex.def(py::init([](const py::object& settings, const py::object& params, const py::kwargs& kwargs) {
           const ExFastNmpcPdSettings s = controller_settings<ExFastNmpcPdSettings>(settings, kwargs, "ExFastNmpcPd");
           const Model model(params_from(params));
           return construct_validated(s, kwargs, [&] { return ExFastNmpcPd(model, s); });
         }),
         py::arg("settings") = py::none(), py::arg("params") = py::none());
  ex.def_property_readonly("settings", [](const ExFastNmpcPd& c) { return c.settings(); });
  ex.def_property_readonly(
      "nmpc_torque", [](const ExFastNmpcPd& c) { return to_numpy(c.nmpc_torque()); }, "Γ_NMPC of the last step");
  ex.def_property_readonly(
      "pd_torque", [](const ExFastNmpcPd& c) { return to_numpy(c.pd_torque()); }, "Γ_PD of the last step");
  ex.def_property_readonly(
      "estimated_pose", [](const ExFastNmpcPd& c) { return to_numpy(c.observer().pose()); },
      "the observer's pose estimate of the last step");
  ex.def_property_readonly(
      "estimated_velocity", [](const ExFastNmpcPd& c) { return to_numpy(c.observer().velocity()); },
      "the observer's velocity estimate of the last step");
  ex.def_property_readonly(
      "estimated_disturbance", [](const ExFastNmpcPd& c) { return to_numpy(c.observer().disturbance()); },
      "the observer's acceleration offset d of the last step");
  ex.def_property_readonly(
      "estimated_inertia_error", [](const ExFastNmpcPd& c) { return c.inertia_estimate().inertia_error(); },
      "the observer's rotor-inertia estimate θ = ΔI_act / I_act (0 unless inertia_adaptation_hz > 0)");
  ex.def_property_readonly(
      "decision", [](const ExFastNmpcPd& c) { return to_numpy_vector(c.decision()); },
      "the decision p (and s for q >= 2) of the last step");
}

}  // namespace veloce::bindings
