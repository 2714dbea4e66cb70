//! PlantOptions and Plant: veloce::PlantOptions / veloce::Plant (plant.hpp), the simulated
//! robot of docs/model.md section 4.

#include <cstdint>
#include <sstream>
#include <string>

#include <pybind11/pybind11.h>

#include <veloce/error.hpp>
#include <veloce/plant.hpp>

#include "conversions.hpp"
#include "fields.hpp"
#include "settings_class.hpp"
#include "wrappers.hpp"

namespace veloce::bindings {

namespace {

std::uint64_t seed_from(const py::handle& v) { return uint64_from(v, "seed"); }

// From the field list beside PlantOptions (plant.hpp).
const FieldTable<PlantOptions>& plant_option_fields() {
  static const FieldTable<PlantOptions> table = flat_table<PlantOptions>();
  return table;
}

void validate_options(const PlantOptions& o) {
  const std::string error = o.validation_error();
  if (!error.empty()) throw InvalidArgument("plant options: " + error);
}

// validate = false where a Plant is built from the options: its constructor validates them
// (once, docs/architecture.md).
PlantOptions options_from(const py::handle& base, const py::dict& kwargs, const char* type_name,
                          bool validate = true) {
  PlantOptions o;
  if (!base.is_none()) {
    try {
      o = py::cast<PlantOptions>(base);
    } catch (const py::cast_error&) {
      throw py::value_error("options: expected a PlantOptions or None, got " + std::string(py::str(py::repr(base))));
    }
  }
  apply_kwargs(o, plant_option_fields(), kwargs, type_name, "option");
  if (validate) validate_options(o);
  return o;
}

std::string step_failure(ModelStatus status, double time) {
  std::ostringstream msg;
  msg << "plant state: " << to_string(status) << " during the step from t = " << time
      << " s; the state is kept at its last good value";
  return msg.str();
}

}  // namespace

void wrap_plant(py::module_& m) {
  // --- PlantOptions ------------------------------------------------------------------
  py::class_<PlantOptions> options(m, "PlantOptions", R"pbdoc(
    Options of the plant simulator; the defaults are the project's reference robot
    (encoders, velocity by backward difference with a low pass, friction, 127 N m limit).

    PlantOptions(**options) replaces the given options and validates (ValueError naming
    the option); PlantOptions.ideal(**options) starts from every effect off;
    PlantOptions.realistic(seed=0, **options) from every effect of a real robot on
    (model error, current loop, cogging and ripple, Stribeck friction, the structural
    mode, the delay and the following-error trip: docs/model.md section 6).
  )pbdoc");
  options.def(py::init([](const py::kwargs& kwargs) { return options_from(py::none(), kwargs, "PlantOptions"); }),
              "PlantOptions(**options): the defaults with the given options replaced, validated.");
  options.def_static(
      "ideal",
      [](const py::kwargs& kwargs) {
        return options_from(py::cast(PlantOptions::ideal()), kwargs, "PlantOptions.ideal");
      },
      "Every effect off (exact sensors, no friction, no limit, no delay, no payload), then the given options.");
  options.def_static(
      "realistic",
      [](const py::object& seed, const py::kwargs& kwargs) {
        return options_from(py::cast(PlantOptions::realistic(seed_from(seed))), kwargs, "PlantOptions.realistic");
      },
      py::arg("seed") = 0,
      "The default robot with every effect of a real one on (docs/model.md section 6): the true robot drawn from "
      "seed, current-loop lag, cogging and ripple, Stribeck friction, the structural mode, the one-period delay and "
      "the following-error trip; then the given options.");
  def_fields(options, plant_option_fields(), "PlantOptions");
  options.def("validate", &validate_options, "Raises ValueError naming the first invalid option.");
  options.def("validation_error", &PlantOptions::validation_error, "An empty string when valid, else why not.");
  options.def_property_readonly_static(
      "field_names",
      [](const py::object&) {
        py::list names;
        for (const auto& f : plant_option_fields()) names.append(f.name);
        return py::tuple(names);
      },
      "Names of the options, in order.");
  options.def_static("schema", &schema_of<PlantOptions>, "Every option: keyword, path, name, type, doc, allow_inf, default.");
  def_read<PlantOptions>(options);

  // --- Plant ---------------------------------------------------------------------------
  py::class_<Plant> cls(m, "Plant", R"pbdoc(
    The simulated VELOCE robot: the model integrated by RK4 with the torque held over each
    control period, plus saturation, quantizing encoders, velocity by backward difference
    and a low pass, Coulomb and viscous friction, a payload and an optional one-period
    delay. Deterministic.

    Plant(params=None, options=None, **options): params a VeloceParams (defaults when
    None), options a PlantOptions (defaults when None) with the keyword options applied
    on top, e.g. Plant(substeps=8, velocity="exact"). Plant.ideal(...) starts from every
    effect off, Plant.realistic(seed=0, params=None, ...) from the realistic robot, whose
    true parameters (true_params) are drawn from the nominal ones. The plant starts at rest
    at the home pose.
  )pbdoc");
  cls.def(py::init([](const py::object& params, const py::object& opts, const py::kwargs& kwargs) {
            return Plant(params_from(params), options_from(opts, kwargs, "Plant", false));
          }),
          py::arg("params") = py::none(), py::arg("options") = py::none());
  cls.def_static(
      "ideal",
      [](const py::object& params, const py::kwargs& kwargs) {
        return Plant(params_from(params), options_from(py::cast(PlantOptions::ideal()), kwargs, "Plant.ideal", false));
      },
      py::arg("params") = py::none(), "A plant with every effect off (then the keyword options): the model exactly.");
  cls.def_static(
      "realistic",
      [](const py::object& seed, const py::object& params, const py::kwargs& kwargs) {
        return Plant(params_from(params),
                     options_from(py::cast(PlantOptions::realistic(seed_from(seed))), kwargs, "Plant.realistic", false));
      },
      py::arg("seed") = 0, py::arg("params") = py::none(),
      "A plant of PlantOptions.realistic(seed) (then the keyword options), around the nominal params (defaults "
      "when None): the true robot is drawn from them.");
  cls.def(
      "reset",
      [](Plant& plant, const py::object& X_obj, const py::object& Xd_obj) {
        const Vec4 X = to_vec4(X_obj, "X");
        const Vec4 Xd = Xd_obj.is_none() ? Vec4::Zero() : to_vec4(Xd_obj, "Xd");
        plant.reset(X, Xd);
      },
      py::arg("X"), py::arg("Xd") = py::none(),
      "Puts the plate at pose X with velocity Xd (at rest when None), time 0. ValueError when X is unreachable or "
      "singular.");
  cls.def(
      "step",
      [](Plant& plant, const py::object& tau_obj) {
        const Vec4 tau = to_vec4(tau_obj, "tau");
        const double t = plant.time();
        const PlantStepInfo info = plant.step(tau);
        if (info.status != ModelStatus::kOk) throw py::value_error(step_failure(info.status, t));
        return to_numpy(info.applied_torque);
      },
      py::arg("tau"),
      "Advances one period under the commanded torque; returns the torque that reached the joints (after delay and "
      "saturation). ValueError when the state becomes invalid (it is kept at its last good value).");
  cls.def(
      "try_step",
      [](Plant& plant, const py::object& tau_obj) {
        const Vec4 tau = to_vec4(tau_obj, "tau");
        const PlantStepInfo info = plant.step(tau);
        return py::make_tuple(info.status, to_numpy(info.applied_torque));
      },
      py::arg("tau"), "(ModelStatus, applied torque): like step, but reports a failed step instead of raising.");
  cls.def_property_readonly(
      "q", [](const Plant& p) { return to_numpy(p.measured_position()); }, "measured (encoder) joint angles [rad]");
  cls.def_property_readonly(
      "qd", [](const Plant& p) { return to_numpy(p.measured_velocity()); }, "measured joint velocities [rad/s]");
  cls.def_property_readonly(
      "q_true", [](const Plant& p) { return to_numpy(p.joint_position()); }, "true joint angles [rad]");
  cls.def_property_readonly(
      "qd_true", [](const Plant& p) { return to_numpy(p.joint_velocity()); }, "true joint velocities [rad/s]");
  cls.def_property_readonly(
      "q_motor", [](const Plant& p) { return to_numpy(p.motor_position()); },
      "true rotor angles, which the encoders measure (q_true when the chain is rigid) [rad]");
  cls.def_property_readonly(
      "qd_motor", [](const Plant& p) { return to_numpy(p.motor_velocity()); }, "true rotor velocities [rad/s]");
  cls.def_property_readonly(
      "motor_torque", [](const Plant& p) { return to_numpy(p.motor_torque()); },
      "electromagnetic torque at the end of the last period (after the current-loop lag, with ripple) [N m]");
  cls.def_property_readonly(
      "true_params", [](const Plant& p) { return p.model().params(); },
      "A copy of the true robot's VeloceParams: the nominal ones with the drawn model error and the payload.");
  cls.def_property_readonly(
      "nominal_params", [](const Plant& p) { return p.nominal_model().params(); },
      "A copy of the nominal VeloceParams the plant was built from (with the payload), before the draw.");
  cls.def_property_readonly("joint_stiffness", &Plant::joint_stiffness,
                            "stiffness k of each rotor-arm spring [N m/rad]; 0 when rigid");
  cls.def_property_readonly("joint_damping", &Plant::joint_damping,
                            "damping c of each rotor-arm damper [N m s/rad]; 0 when rigid");
  cls.def(
      "friction_torque",
      [](const Plant& p, const py::object& v) { return to_numpy(p.friction_torque(to_vec4_or_scalar(v, "velocity"))); },
      py::arg("velocity"), "The actuator friction law at these rotor velocities [N m]: Coulomb, Stribeck, viscous.");
  cls.def_property_readonly(
      "X", [](const Plant& p) { return to_numpy(p.pose()); }, "true pose (x, y, z, alpha) [m, rad]");
  cls.def_property_readonly(
      "Xd", [](const Plant& p) { return to_numpy(p.pose_velocity()); }, "true pose velocity [m/s, rad/s]");
  cls.def_property_readonly("time", &Plant::time, "simulated time since the last reset [s]");
  cls.def_property_readonly(
      "period", [](const Plant& p) { return p.options().period; }, "control period [s]");
  cls.def_property_readonly(
      "model", [](const Plant& p) { return p.model(); },
      "A copy of the true robot model (a Veloce; its payload includes the plant's payload_mass).");
  cls.def_property_readonly(
      "options", [](const Plant& p) { return p.options(); }, "A copy of the PlantOptions.");
  cls.def("__repr__", [](const Plant& p) {
    std::ostringstream s;
    s << "<Plant t=" << p.time() << " s, X=" << std::string(py::str(py::repr(to_numpy(p.pose()).attr("tolist")())))
      << ">";
    return s.str();
  });
}

}  // namespace veloce::bindings
