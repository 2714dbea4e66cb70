#pragma once
//! Python values in and out of the one settings reader (veloce/settings/reader.hpp): a dict
//! (parsed TOML, keyword settings, the C++ spec parser's result) becomes a toml::table, the
//! reader sets a settings struct from it, and its FieldErrors become one ValueError naming the
//! key in its Python spelling. Nothing here words a settings error.

#include <cmath>
#include <limits>
#include <string>

#include <pybind11/pybind11.h>

#include <toml++/toml.h>

#include <veloce/field_list.hpp>
#include <veloce/settings/reader.hpp>
#include <veloce/settings/spec.hpp>

namespace veloce::bindings {

namespace py = pybind11;

inline std::string short_repr(const py::handle& v) {
  std::string text = py::str(py::repr(v));
  return text.size() > 80 ? text.substr(0, 77) + "..." : text;
}

toml::table to_toml_table(const py::handle& mapping, const std::string& where);

//! A Python value as a TOML node: None is inf (no limit), a bool, an int, a float, a str, a
//! sequence (list, tuple, numpy array) an array, a mapping a table. ValueError naming `where`.
inline void insert_toml(toml::array* array, toml::table* table, const std::string& key, const py::handle& v,
                        const std::string& where) {
  const auto put = [&](auto&& node) {
    if (array != nullptr) {
      array->push_back(std::forward<decltype(node)>(node));
    } else {
      table->insert_or_assign(key, std::forward<decltype(node)>(node));
    }
  };
  if (v.is_none()) {
    put(std::numeric_limits<double>::infinity());
  } else if (PyBool_Check(v.ptr()) || (py::hasattr(v, "dtype") && !py::hasattr(v, "__len__") &&
                                       py::str(v.attr("dtype").attr("kind")).cast<std::string>() == "b")) {
    put(PyObject_IsTrue(v.ptr()) == 1);  // numpy bool_ too
  } else if (py::isinstance<py::int_>(v) || (py::hasattr(v, "dtype") && py::hasattr(v, "__index__") && !py::hasattr(v, "__len__"))) {
    try {
      put(static_cast<int64_t>(py::module_::import("operator").attr("index")(v).cast<long long>()));
    } catch (const py::error_already_set&) {
      throw py::value_error(where + ": integer out of range, got " + short_repr(v));
    } catch (const py::cast_error&) {
      throw py::value_error(where + ": integer out of range, got " + short_repr(v));
    }
  } else if (py::isinstance<py::float_>(v) || (py::hasattr(v, "dtype") && py::hasattr(v, "__float__") && !py::hasattr(v, "__len__"))) {
    put(v.cast<double>());
  } else if (py::isinstance<py::str>(v)) {
    put(v.cast<std::string>());
  } else if (py::isinstance<py::dict>(v) || py::hasattr(v, "keys")) {
    put(to_toml_table(v, where));
  } else if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v) || py::hasattr(v, "tolist")) {
    const py::object items = py::hasattr(v, "tolist") ? v.attr("tolist")() : py::reinterpret_borrow<py::object>(v);
    if (!py::isinstance<py::list>(items) && !py::isinstance<py::tuple>(items)) {
      insert_toml(array, table, key, items, where);  // a 0-d array: its scalar
      return;
    }
    toml::array a;
    for (const py::handle& item : items) insert_toml(&a, nullptr, "", item, where);
    put(std::move(a));
  } else {
    throw py::value_error(where + ": expected a number, true/false, a string, a list or a table, got " + short_repr(v));
  }
}

inline toml::table to_toml_table(const py::handle& mapping, const std::string& where) {
  if (!py::isinstance<py::dict>(mapping) && !py::hasattr(mapping, "keys")) {
    throw py::value_error(where + ": expected a table, got " + short_repr(mapping));
  }
  const py::dict d = py::dict(py::reinterpret_borrow<py::object>(mapping));
  toml::table t;
  for (const auto& [k, v] : d) {
    const std::string key = py::str(k);
    insert_toml(nullptr, &t, key, v, where.empty() ? key : where + ": " + key);
  }
  return t;
}

//! A TOML node as the Python value the TOML reader gives (tomllib): dict, list, int, float...
inline py::object from_toml(const toml::node& n) {
  if (const auto* t = n.as_table()) {
    py::dict d;
    for (const auto& [k, v] : *t) d[py::str(std::string(k.str()))] = from_toml(v);
    return std::move(d);
  }
  if (const auto* a = n.as_array()) {
    py::list l;
    for (const toml::node& v : *a) l.append(from_toml(v));
    return std::move(l);
  }
  if (n.is_boolean()) return py::bool_(n.as_boolean()->get());
  if (n.is_integer()) return py::int_(n.as_integer()->get());
  if (n.is_floating_point()) return py::float_(n.as_floating_point()->get());
  if (n.is_string()) return py::str(n.as_string()->get());
  return py::str(settings::describe(n));
}

//! ValueError "where: <the first error>" when there are errors.
inline void raise_errors(const settings::FieldErrors& errors, const std::string& where) {
  if (errors.empty()) return;
  const std::string text = errors.front().text();
  throw py::value_error(where.empty() ? text : where + ": " + text);
}

//! The value the caller gave for `key` ("cost.horizon" in {"cost": {"horizon": 3}}, or the key
//! itself), walking the nested mappings.
inline py::object given_value(const py::handle& table, const std::string& key) {
  py::object node = py::reinterpret_borrow<py::object>(table);
  std::string rest = key;
  while (true) {
    if (!py::hasattr(node, "keys")) return py::none();
    if (node.attr("__contains__")(py::str(rest)).cast<bool>()) return node[py::str(rest)];
    const std::size_t dot = rest.find('.');
    if (dot == std::string::npos) return py::none();
    node = node[py::str(rest.substr(0, dot))];
    rest = rest.substr(dot + 1);
  }
}

//! {flat keyword: value as given} of the settings a table set (typed: what the reader
//! recorded), in the table's order (a toml::table is sorted; a Python dict keeps the order
//! typed, and of two keys naming one setting the later counts, as in a spec).
template <class S>
py::dict typed_dict(const py::handle& table, const settings::TypedKeys& typed, const S& s) {
  py::dict out;
  for (const py::handle& k : py::reinterpret_borrow<py::object>(table).attr("keys")()) {
    const std::string top = py::str(k);
    for (const auto& [path, key] : typed) {
      if (key == top || key.rfind(top + ".", 0) == 0) out[py::str(settings::keyword_of(s, path))] = given_value(table, key);
    }
  }
  return out;
}

//! The reader on a Python mapping: s (defaults, or the kind's fixed settings) set from table;
//! returns {flat keyword: value as given} of every setting the table set (a sub-table's or a
//! dotted path's fields by their flat keywords), in order. ValueError "where: key: why".
template <class S>
py::dict read_settings_table(S& s, const py::handle& table, const std::string& where) {
  const toml::table t = to_toml_table(table, where);
  settings::TypedKeys typed;
  raise_errors(settings::apply(s, t, {}, "", &typed), where);
  return typed_dict(table, typed, s);
}

}  // namespace veloce::bindings
