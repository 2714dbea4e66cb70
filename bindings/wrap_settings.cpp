//! The one settings reader for Python (veloce/settings/): the registry of controller kinds, the
//! spec language's parser and the [plant] table's reader (each settings class has its own
//! read(), settings_class.hpp). veloce_rt.config orchestrates with these; it parses and checks
//! no settings itself.

#include <string>

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <veloce/settings/controller_kinds.hpp>
#include <veloce/settings/plant_preset.hpp>
#include <veloce/settings/reader.hpp>
#include <veloce/settings/spec.hpp>

#include "settings_reader.hpp"
#include "wrappers.hpp"

namespace veloce::bindings {

namespace {

namespace vs = veloce::settings;

// The kind of a name or alias; ValueError listing the kinds Python builds.
const vs::ControllerKindInfo& kind_of(const std::string& name) {
  const vs::ControllerKindInfo* info = vs::find_controller_kind(name);
  if (info == nullptr || info->kind == vs::ControllerKind::kNone) {
    throw py::value_error("controller: unknown kind '" + name + "'; expected one of " + vs::controller_kind_list(false));
  }
  return *info;
}

// The parsed assignments of a spec as a dict; ValueError "where: 'x': expected NAME=VALUE".
py::dict assignments_dict(const std::string& text, const std::string& where) {
  const vs::Assignments a = vs::parse_assignments(text);
  raise_errors(a.errors, where);
  py::dict out;  // in the order typed
  for (const auto& [name, v] : a.items) out[py::str(name)] = from_toml(*v.get("v"));
  return out;
}

}  // namespace

void wrap_settings(py::module_& m) {
  m.def(
      "controller_kinds",
      [] {
        py::list out;
        for (const vs::ControllerKindInfo& info : vs::controller_kinds()) {
          py::dict d;
          d["name"] = info.name;
          d["label"] = info.label;
          d["class_name"] = info.class_name;
          d["settings_class"] = info.settings_class;
          d["description"] = info.description;
          d["fixed_settings"] = assignments_dict(info.fixed_settings, info.name);
          out.append(d);
        }
        return out;
      },
      "Every controller kind of the one registry (veloce/settings/controller_kinds.hpp), 'none' (the "
      "harness's baseline) first: name, label, class_name, settings_class, description, fixed_settings.");
  m.def(
      "controller_kind_aliases",
      [] {
        py::dict out;
        for (const auto& [alias, canonical] : vs::controller_kind_aliases()) out[alias] = canonical;
        return out;
      },
      "The other spellings of the kinds: {alias: canonical name}.");
  m.def(
      "canonical_kind", [](const std::string& name) { return std::string(kind_of(name).name); }, py::arg("name"),
      "The canonical name of a kind or alias (stripped, any case); ValueError for an unknown one.");
  m.def("split_assignments", &vs::split_assignments, py::arg("text"),
        "'a=1,b=[1,2]' -> ['a=1', 'b=[1,2]']: split on the commas outside brackets and quotes.");
  m.def(
      "parse_value",
      [](const std::string& text) {
        std::string stripped = text;
        stripped.erase(0, stripped.find_first_not_of(" \t\n\r\f\v"));
        stripped.erase(stripped.find_last_not_of(" \t\n\r\f\v") + 1);
        if (stripped.empty()) throw py::value_error("empty value");
        return from_toml(*vs::spec_value(stripped).get("v"));
      },
      py::arg("text"), "A value of the spec language: TOML syntax (1, 2.5, true, [1, 2], 'text'), else the text.");
  m.def("parse_assignments", &assignments_dict, py::arg("text"), py::arg("where") = "",
        "'name=value,...' -> {name: value} (a name given twice: its last value); ValueError naming the piece.");
  m.def(
      "read_plant",
      [](const py::object& table, const std::string& where) {
        vs::PlantTable t;
        raise_errors(vs::read_plant_table(to_toml_table(table, where), t), where);
        py::dict out;
        out["ideal"] = t.ideal;
        out["realistic"] = t.realistic;
        out["label"] = t.label;
        out["options"] = typed_dict(table, t.options_typed, t.options);
        py::dict robot;
        if (table.contains("robot")) robot = typed_dict(table["robot"], t.robot_typed, t.robot);
        out["robot"] = robot;
        py::dict error;
        if (table.contains("robot_error")) {  // checked by the reader; in the order typed
          for (const py::handle& k : table["robot_error"].attr("keys")()) error[k] = table["robot_error"][k];
        }
        out["robot_error"] = error;
        return out;
      },
      py::arg("table"), py::arg("where") = "[plant]",
      "A [plant] table read (veloce/settings/plant_preset.hpp): ideal, realistic, label, options (the "
      "PlantOptions fields it sets, seed among them), robot (VeloceParams fields), robot_error; ValueError "
      "'where: key: why'.");
}

}  // namespace veloce::bindings
