//! VeloceParams: veloce::Params (params.hpp), the robot's geometry and inertia.

#include <pybind11/pybind11.h>

#include <veloce/params.hpp>

#include "conversions.hpp"
#include "fields.hpp"
#include "wrappers.hpp"

namespace veloce::bindings {

namespace {

const FieldTable<Params>& params_fields() {
  static const FieldTable<Params> table = [] {
    FieldTable<Params> t = {
        real_field("base_radius", &Params::base_radius, "R: distance of each motor axis from the centre [m]"),
        real_field("arm_length", &Params::arm_length, "L_a: motor axis to elbow [m]"),
        real_field("forearm_length", &Params::forearm_length, "L_f: elbow to plate joint [m]"),
        real_field("plate_radius", &Params::plate_radius, "r: plate joint distance from the plate centre [m]"),
        real_field("screw_lead", &Params::screw_lead, "lead of the screw between the plate parts [m/rev]"),
        real_field("upper_offset", &Params::upper_offset,
                   "h_0: height of the upper plate part over the lower one at alpha = 0 [m]"),
    };
    t.push_back({"actuator_azimuths", "theta_i: azimuth of each actuator, shape (4,) [rad]",
                 [](const Params& p) -> py::object {
                   return to_numpy(Vec4(p.actuator_azimuths[0], p.actuator_azimuths[1], p.actuator_azimuths[2],
                                        p.actuator_azimuths[3]));
                 },
                 [](Params& p, const py::handle& v) {
                   const Vec4 a = to_vec4(v, "actuator_azimuths");
                   for (int i = 0; i < 4; ++i) p.actuator_azimuths[i] = a[i];
                 }});
    t.push_back({"drives_upper",
                 "delta_i: whether chain i drives the upper plate part, a tuple of 4 bools",
                 [](const Params& p) -> py::object {
                   return py::make_tuple(p.drives_upper[0], p.drives_upper[1], p.drives_upper[2],
                                         p.drives_upper[3]);
                 },
                 [](Params& p, const py::handle& v) {
                   if (!py::isinstance<py::sequence>(v) && !py::hasattr(v, "__len__")) {
                     throw py::value_error("drives_upper: expected a sequence of 4 bools, got " +
                                           std::string(py::str(py::repr(v))));
                   }
                   const py::sequence seq = py::reinterpret_borrow<py::sequence>(
                       py::module_::import("builtins").attr("list")(v));
                   if (seq.size() != 4) {
                     throw py::value_error("drives_upper: expected 4 bools, got " + std::to_string(seq.size()));
                   }
                   for (int i = 0; i < 4; ++i) p.drives_upper[i] = to_bool(seq[i], "drives_upper");
                 }});
    const FieldTable<Params> inertial = {
        real_field("plate_mass", &Params::plate_mass, "M_tp: travelling plate, both parts [kg]"),
        real_field("forearm_mass", &Params::forearm_mass, "M_forearm: one forearm [kg]"),
        real_field("actuator_inertia", &Params::actuator_inertia, "I_act: one motor rotor [kg m^2]"),
        real_field("arm_inertia", &Params::arm_inertia, "I_arm: one arm about the motor axis [kg m^2]"),
        real_field("tool_inertia", &Params::tool_inertia, "I_tool: rotating tool about z [kg m^2]"),
        real_field("upper_mass_share", &Params::upper_mass_share,
                   "share of the plate mass M carried by the upper part, in (0, 1) [-]"),
        real_field("payload_mass", &Params::payload_mass, "extra mass carried by the lower plate part [kg]"),
        real_field("gravity", &Params::gravity, "g, acting along -z [m/s^2]"),
    };
    t.insert(t.end(), inertial.begin(), inertial.end());
    return t;
  }();
  return table;
}

}  // namespace

void wrap_params(py::module_& m) {
  py::class_<Params> cls(m, "VeloceParams", R"pbdoc(
    Physical parameters of the VELOCE robot (docs/model.md sections 1 and 3).

    VeloceParams(**fields) starts from the defaults (Table I of the seed for masses and
    inertias, docs/model.md section 1 for the geometry), sets the given fields and validates: a bad value
    raises ValueError naming the field, an unknown field raises TypeError. Assigning an
    attribute later checks its type only; validate() (and Veloce/Plant) check the whole.
  )pbdoc");
  cls.def(py::init([](const py::kwargs& kwargs) {
            Params p;
            apply_kwargs(p, params_fields(), kwargs, "VeloceParams");
            p.validate();
            return p;
          }),
          "VeloceParams(**fields): the defaults with the given fields replaced, validated.");
  def_fields(cls, params_fields(), "VeloceParams");
  cls.def("validate", &Params::validate,
          "Raises ValueError naming the first offending field when the robot cannot be built.");
  cls.def("validation_error", &Params::validation_error,
          "An empty string when valid, else the message validate() would raise.");
  cls.def_property_readonly_static(
      "field_names",
      [](const py::object&) {
        py::list names;
        for (const auto& f : params_fields()) names.append(f.name);
        return py::tuple(names);
      },
      "Names of the fields, in order.");
}

}  // namespace veloce::bindings
