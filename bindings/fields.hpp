#pragma once
//! The Python side of a settings struct: a table of fields (name, doc, get, set) and what is
//! made of it: properties, keyword construction, __repr__, to_dict(), ==, copy and pickle.
//! The tables are generated from the structs' field lists (settings_class.hpp), never
//! written by hand.

#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <pybind11/pybind11.h>

#include "conversions.hpp"

namespace veloce::bindings {

//! One public field of Owner as Python sees it.
template <class Owner>
struct Field {
  std::string name;
  std::string doc;
  std::function<py::object(const Owner&)> get;
  std::function<void(Owner&, const py::handle&)> set;  //!< raises ValueError naming the field
  //! Defines the property with the field's Python types in its signature (int, float, bool,
  //! str, a numpy array, ...), so that the generated stub (_core.pyi) carries them; empty: the
  //! property is untyped (object).
  std::function<void(py::class_<Owner>&, const Field<Owner>&)> define = {};
};

template <class Owner>
using FieldTable = std::vector<Field<Owner>>;

//! Sets each keyword as a field; an unknown keyword is a TypeError listing the fields.
template <class Owner>
void apply_kwargs(Owner& o, const FieldTable<Owner>& table, const py::dict& kwargs, const char* type_name,
                  const char* noun = "field") {
  for (const auto& item : kwargs) {
    const std::string key = py::cast<std::string>(py::str(item.first));
    bool found = false;
    for (const Field<Owner>& f : table) {
      if (f.name == key) {
        f.set(o, item.second);
        found = true;
        break;
      }
    }
    if (!found) {
      std::ostringstream msg;
      msg << type_name << ": unknown " << noun << " '" << key << "'; the " << noun << "s are";
      for (const Field<Owner>& f : table) msg << " " << f.name;
      throw py::type_error(msg.str());
    }
  }
}

template <class Owner>
py::dict fields_to_dict(const Owner& o, const FieldTable<Owner>& table) {
  py::dict d;
  for (const Field<Owner>& f : table) d[py::str(f.name)] = f.get(o);
  return d;
}

//! Type(name=value, ...) with Python reprs of the values.
template <class Owner>
std::string fields_repr(const Owner& o, const FieldTable<Owner>& table, const char* type_name) {
  std::ostringstream s;
  s << type_name << "(";
  bool first = true;
  for (const Field<Owner>& f : table) {
    py::object v = f.get(o);
    // numpy arrays print as plain lists, which read back as the same value
    if (py::hasattr(v, "tolist")) v = v.attr("tolist")();
    s << (first ? "" : ", ") << f.name << "=" << std::string(py::str(py::repr(v)));
    first = false;
  }
  s << ")";
  return s.str();
}

template <class Owner>
bool fields_equal(const Owner& a, const Owner& b, const FieldTable<Owner>& table) {
  const py::module_ np = py::module_::import("numpy");
  for (const Field<Owner>& f : table) {
    if (!py::cast<bool>(np.attr("array_equal")(f.get(a), f.get(b)))) return false;
  }
  return true;
}

//! The property of one field: typed when the field says how (Field::define), else untyped.
template <class Owner, class PyClass>
void def_field_property(PyClass& cls, const Field<Owner>& f) {
  if constexpr (std::is_same_v<PyClass, py::class_<Owner>>) {
    if (f.define) {
      f.define(cls, f);
      return;
    }
  }
  cls.def_property(
      f.name.c_str(), [get = f.get](const Owner& o) { return get(o); },
      [set = f.set](Owner& o, const py::object& v) { set(o, v); }, f.doc.c_str());
}

//! Properties for every field plus to_dict, __repr__, __eq__, __copy__, __deepcopy__ and
//! pickling. The constructor is left to the caller (it usually takes **kwargs and
//! validates): see make_from_kwargs.
template <class Owner, class PyClass>
void def_fields(PyClass& cls, const FieldTable<Owner>& table, const char* type_name) {
  for (std::size_t i = 0; i < table.size(); ++i) {
    def_field_property(cls, table[i]);
  }
  cls.def(
      "to_dict", [&table](const Owner& o) { return fields_to_dict(o, table); },
      "The fields as a dict (arrays as numpy arrays); Type(**d) rebuilds the object.");
  cls.def("__repr__", [&table, type_name](const Owner& o) { return fields_repr(o, table, type_name); });
  cls.def("__eq__", [&table](const Owner& a, const py::object& b) -> py::object {
    if (!py::isinstance<Owner>(b)) return py::reinterpret_borrow<py::object>(Py_NotImplemented);
    return py::bool_(fields_equal(a, py::cast<const Owner&>(b), table));
  });
  cls.attr("__hash__") = py::none();
  cls.def("__copy__", [](const Owner& o) { return Owner(o); });
  cls.def("__deepcopy__", [](const Owner& o, const py::object&) { return Owner(o); }, py::arg("memo"));
  cls.def(py::pickle([&table](const Owner& o) { return fields_to_dict(o, table); },
                     [&table, type_name](const py::dict& d) {
                       Owner o;
                       apply_kwargs(o, table, d, type_name);
                       return o;
                     }));
}

}  // namespace veloce::bindings
