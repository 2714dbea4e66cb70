//! VeloceParams: veloce::Params (params.hpp), the robot's geometry and inertia.

#include <pybind11/pybind11.h>

#include <veloce/params.hpp>

#include "conversions.hpp"
#include "fields.hpp"
#include "settings_class.hpp"
#include "wrappers.hpp"

namespace veloce::bindings {

namespace {

// From the field list beside Params (params.hpp).
const FieldTable<Params>& params_fields() {
  static const FieldTable<Params> table = flat_table<Params>();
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
  cls.def_static("schema", &schema_of<Params>, "Every field: keyword, path, name, type, doc, allow_inf, default.");
  def_read<Params>(cls);
  m.attr("Params") = cls;  // the C++ name (VeloceParams kept)
}

}  // namespace veloce::bindings
