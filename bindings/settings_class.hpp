#pragma once
//! Python classes of the settings structs, generated from their field lists
//! (veloce/field_list.hpp): no setting is named here (docs/architecture.md, "Settings: one
//! field list").
//!
//! - Nested 1:1, as in C++: ExFastSettings().cost.horizon, .solver.diagonal_scaling,
//!   .parameterization.lambda_ (a C++ name that is a Python keyword gets a trailing "_").
//! - Flat keywords, the convenience of constructors, specs and TOML: every leaf by its flat
//!   spelling (FieldDoc::flat, else its name): ExFastNmpcPd(horizon=5, observer=False,
//!   lambda_=150). A flat keyword several leaves share ("period") sets them all. The flat
//!   keywords are the class's field_names, its to_dict() and its repr (as before the nested
//!   classes existed: logs and pickles keep their form).
//! - Where a flat keyword is also the name of a nested struct ("observer": ObserverSettings and
//!   the flat observer.enabled), the attribute is the struct (1:1), and assigning a value
//!   that is not one sets the flat field.
//! - schema() lists every leaf (flat keyword, C++ path, type, doc); read(table) is the one
//!   settings reader (veloce/settings/reader.hpp) on a Python mapping.

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/typing.h>

#include <veloce/error.hpp>
#include <veloce/field_list.hpp>

#include "conversions.hpp"
#include "fields.hpp"
#include "settings_reader.hpp"

namespace veloce::bindings {

//! The Python spelling of a C++ name: a Python keyword gets a trailing underscore.
inline std::string python_name(const std::string& name) { return python_spelling(name); }

// --- values ------------------------------------------------------------------------------

template <class T>
py::object value_to_py(const T& v) {
  if constexpr (std::is_same_v<T, double>) {
    return py::float_(v);
  } else if constexpr (std::is_same_v<T, bool>) {
    return py::bool_(v);
  } else if constexpr (std::is_same_v<T, int> || std::is_same_v<T, std::uint64_t>) {
    return py::int_(v);
  } else if constexpr (std::is_same_v<T, std::string>) {
    return py::str(v);
  } else if constexpr (std::is_enum_v<T>) {
    return py::str(enum_name(v));
  } else if constexpr (std::is_same_v<T, Vec4>) {
    return to_numpy(v);
  } else if constexpr (std::is_same_v<T, std::array<double, 4>>) {
    return to_numpy(Vec4(v[0], v[1], v[2], v[3]));
  } else if constexpr (std::is_same_v<T, std::array<bool, 4>>) {
    return py::make_tuple(v[0], v[1], v[2], v[3]);
  } else {
    static_assert(sizeof(T) == 0, "field type without a Python conversion");
  }
}

inline std::uint64_t uint64_from(const py::handle& v, const char* name) {
  // Any integer (Python or numpy), not a bool or a float.
  py::object i;
  if (!py::isinstance<py::bool_>(v)) {
    try {
      i = py::module_::import("operator").attr("index")(v);
    } catch (const py::error_already_set&) {
    }
  }
  if (!i) throw py::value_error(std::string(name) + ": expected an integer, got " + std::string(py::str(py::repr(v))));
  if (i.attr("__lt__")(0).cast<bool>() || i.attr("bit_length")().cast<int>() > 64) {
    throw py::value_error(std::string(name) + ": must lie in [0, 2**64), got " + std::string(py::str(i)));
  }
  return i.cast<std::uint64_t>();
}

//! Sets member from a Python value; ValueError naming `name` (the keyword as typed).
template <class T>
void value_from_py(const py::handle& v, T& member, const char* name, const FieldDoc& doc) {
  if constexpr (std::is_same_v<T, double>) {
    if (doc.infinity_allowed && v.is_none()) {
      member = std::numeric_limits<double>::infinity();
    } else {
      member = to_double(v, name, doc.infinity_allowed);
    }
  } else if constexpr (std::is_same_v<T, bool>) {
    member = to_bool(v, name);
  } else if constexpr (std::is_same_v<T, int>) {
    const long long x = to_int(v, name);
    if (x < std::numeric_limits<int>::min() || x > std::numeric_limits<int>::max()) {
      throw py::value_error(std::string(name) + ": integer out of range");
    }
    member = static_cast<int>(x);
  } else if constexpr (std::is_same_v<T, std::uint64_t>) {
    member = uint64_from(v, name);
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (!py::isinstance<py::str>(v)) {
      throw py::value_error(std::string(name) + ": expected a str, got " + std::string(py::str(py::repr(v))) +
                            (doc.choices != nullptr ? "; valid: " + doc.choices() : std::string()));
    }
    member = py::cast<std::string>(v);
  } else if constexpr (std::is_enum_v<T>) {
    if (!py::isinstance<py::str>(v) || !enum_from_name(py::cast<std::string>(v), member)) {
      throw py::value_error(std::string(name) + ": expected " + enum_choices<T>() + ", got " +
                            std::string(py::str(py::repr(v))));
    }
  } else if constexpr (std::is_same_v<T, Vec4>) {
    member = to_vec4_or_scalar(v, name);
  } else if constexpr (std::is_same_v<T, std::array<double, 4>>) {
    const Vec4 a = to_vec4(v, name);
    for (int i = 0; i < 4; ++i) member[static_cast<std::size_t>(i)] = a[i];
  } else if constexpr (std::is_same_v<T, std::array<bool, 4>>) {
    if (!py::isinstance<py::sequence>(v) && !py::hasattr(v, "__len__")) {
      throw py::value_error(std::string(name) + ": expected a sequence of 4 bools, got " +
                            std::string(py::str(py::repr(v))));
    }
    const py::sequence seq = py::reinterpret_borrow<py::sequence>(py::module_::import("builtins").attr("list")(v));
    if (seq.size() != 4) throw py::value_error(std::string(name) + ": expected 4 bools, got " + std::to_string(seq.size()));
    for (std::size_t i = 0; i < 4; ++i) member[i] = to_bool(seq[i], name);
  } else {
    static_assert(sizeof(T) == 0, "field type without a Python conversion");
  }
}

template <class T>
const char* type_name_of() {
  if constexpr (std::is_same_v<T, double>) return "float";
  else if constexpr (std::is_same_v<T, bool>) return "bool";
  else if constexpr (std::is_same_v<T, int> || std::is_same_v<T, std::uint64_t>) return "int";
  else if constexpr (std::is_same_v<T, std::string>) return "str";
  else if constexpr (std::is_enum_v<T>) return "enum";
  else if constexpr (std::is_same_v<T, Vec4>) return "vec4";
  else if constexpr (std::is_same_v<T, std::array<double, 4>>) return "float4";
  else return "bool4";
}

// --- typed properties ----------------------------------------------------------------------

//! The Python types of a field of type T in a property's signature: what the getter returns
//! (G) and what the setter takes (S; typing::Union checks nothing itself, value_from_py does).
template <class T>
struct PyTypes {  // Vec4: a number for all four, or 4 numbers
  using G = py::array_t<double>;
  using S = py::typing::Union<py::float_, py::int_, py::typing::Iterable<py::float_>>;
};
template <>
struct PyTypes<std::array<double, 4>> {
  using G = py::array_t<double>;
  using S = py::typing::Union<py::typing::Iterable<py::float_>>;  // Union: checked by value_from_py (ValueError)
};
template <>
struct PyTypes<double> {
  using G = py::float_;
  using S = py::typing::Union<py::float_, py::int_>;
};
template <>
struct PyTypes<bool> {
  using G = py::bool_;
  using S = py::typing::Union<py::bool_>;
};
template <>
struct PyTypes<int> {
  using G = py::int_;
  using S = py::typing::Union<py::int_>;
};
template <>
struct PyTypes<std::uint64_t> : PyTypes<int> {};
template <>
struct PyTypes<std::string> {
  using G = py::str;
  using S = py::typing::Union<py::str>;
};
template <>
struct PyTypes<std::array<bool, 4>> {
  using G = py::typing::Tuple<bool, bool, bool, bool>;
  using S = py::typing::Union<py::typing::Iterable<py::bool_>>;
};

//! Field::define for a field of type T (infinity allowed: the setter also takes None).
template <class Owner, class T>
std::function<void(py::class_<Owner>&, const Field<Owner>&)> typed_property(bool infinity_allowed) {
  using Types = std::conditional_t<std::is_enum_v<T>, PyTypes<std::string>, PyTypes<T>>;
  using G = typename Types::G;
  return [infinity_allowed](py::class_<Owner>& cls, const Field<Owner>& f) {
    const auto get = [get = f.get](const Owner& o) -> G { return py::reinterpret_borrow<G>(get(o)); };
    if constexpr (std::is_same_v<T, double>) {
      if (infinity_allowed) {
        cls.def_property(
            f.name.c_str(), get,
            [set = f.set](Owner& o, const py::typing::Optional<py::typing::Union<py::float_, py::int_>>& v) { set(o, v); },
            f.doc.c_str());
        return;
      }
    }
    cls.def_property(
        f.name.c_str(), get, [set = f.set](Owner& o, const typename Types::S& v) { set(o, v); }, f.doc.c_str());
  };
}

// --- reaching a member of any Owner by its position in the list --------------------------

namespace detail {
// Finds the member of type T at position index without building the paths: attribute access
// stays a walk over the list of members. Leaves: depth first, as for_each_leaf counts (nested
// structs are entered, not counted); else the direct members of visit_fields, each counted.
template <class T, bool kLeaves>
struct MemberAt {
  std::size_t index;
  std::size_t i = 0;
  T* found = nullptr;
  template <class U>
  void operator()(const char*, U& member, const FieldDoc&) {
    if (found != nullptr) return;
    if constexpr (kLeaves && has_fields_v<U>) {
      visit_fields(member, *this);
    } else {
      if constexpr (std::is_same_v<U, T>) {
        if (i == index) found = &member;
      }
      ++i;
    }
  }
};
}  // namespace detail

//! The leaf of type T at position index of for_each_leaf(o).
template <class T, class Owner>
T& leaf_at(Owner& o, std::size_t index) {
  detail::MemberAt<T, true> f{index};
  visit_fields(o, f);
  return *f.found;
}

//! The direct member of type T at position index of visit_fields(o).
template <class T, class Owner>
T& direct_at(Owner& o, std::size_t index) {
  detail::MemberAt<T, false> f{index};
  visit_fields(o, f);
  return *f.found;
}

// --- tables --------------------------------------------------------------------------------

//! The flat table: one Field per flat keyword (Python spelling), setting every leaf sharing it.
template <class Owner>
FieldTable<Owner> flat_table() {
  FieldTable<Owner> t;
  Owner probe;
  std::size_t index = 0;
  for_each_leaf(probe, [&](const LeafField& leaf, auto& member) {
    using T = std::decay_t<decltype(member)>;
    const std::string name = python_name(leaf.flat);
    const std::size_t i = index++;
    const FieldDoc doc = leaf.doc;
    for (Field<Owner>& f : t) {
      if (f.name == name) {  // a shared keyword: set this leaf too, read the first
        auto previous = f.set;
        f.set = [previous, i, doc, name](Owner& o, const py::handle& v) {
          previous(o, v);
          value_from_py(v, leaf_at<T>(o, i), name.c_str(), doc);
        };
        return;
      }
    }
    std::string text = leaf.doc.doc;
    if (leaf.path != leaf.flat) text += " (" + leaf.path + ")";
    t.push_back(Field<Owner>{
        name, text, [i](const Owner& o) -> py::object { return value_to_py(leaf_at<T>(const_cast<Owner&>(o), i)); },
        [i, doc, name](Owner& o, const py::handle& v) { value_from_py(v, leaf_at<T>(o, i), name.c_str(), doc); },
        typed_property<Owner, T>(doc.infinity_allowed)});
  });
  return t;
}

//! The direct table: the struct's own leaves by their C++ names (Python spelling).
template <class Owner>
FieldTable<Owner> direct_table() {
  FieldTable<Owner> t;
  Owner probe;
  std::size_t index = 0;
  visit_fields(probe, [&](const char* cname, auto& member, const FieldDoc& doc) {
    using T = std::decay_t<decltype(member)>;
    const std::size_t i = index++;
    if constexpr (!has_fields_v<T>) {
      const std::string name = python_name(cname);
      t.push_back(Field<Owner>{
          name, doc.doc, [i](const Owner& o) -> py::object { return value_to_py(direct_at<T>(const_cast<Owner&>(o), i)); },
          [i, doc, name](Owner& o, const py::handle& v) { value_from_py(v, direct_at<T>(o, i), name.c_str(), doc); },
          typed_property<Owner, T>(doc.infinity_allowed)});
    }
  });
  return t;
}

//! Every leaf as a dict (flat keyword, C++ path, type, doc, allow_inf, enum choices): the
//! schema the Python TOML reader is generated from.
template <class Owner>
py::list schema_of() {
  py::list out;
  Owner probe;
  for_each_leaf(probe, [&](const LeafField& leaf, auto& member) {
    using T = std::decay_t<decltype(member)>;
    py::dict d;
    d["keyword"] = python_name(leaf.flat);
    d["path"] = leaf.path;
    d["name"] = python_name(leaf.name);
    d["type"] = type_name_of<T>();
    d["doc"] = leaf.doc.doc;
    d["allow_inf"] = leaf.doc.infinity_allowed;
    d["default"] = value_to_py(member);
    py::list choices;
    if constexpr (std::is_enum_v<T>) {
      for (const auto& n : enum_names(T{})) choices.append(n.name);
    }
    d["choices"] = choices;
    out.append(d);
  });
  return out;
}

//! A validation_error() message with its leading C++ path ("parameterization.lambda must ...")
//! replaced by the Python keyword the caller typed for it (its flat keyword, or its direct C++
//! name), else by its flat keyword: the reader's name_as_typed (veloce/settings/reader.hpp),
//! the one place a C++ path becomes a Python name.
template <class Owner>
std::string python_message(const std::string& message, const Owner& s, const py::dict& typed) {
  settings::TypedKeys keys;
  for (const auto& [k, v] : typed) {
    const std::string key = py::str(k);
    for_each_leaf(s, [&](const LeafField& leaf, const auto&) {
      const bool direct = leaf.path.find('.') == std::string::npos && key == python_name(leaf.name);
      if (direct || key == python_name(leaf.flat)) keys.emplace_back(leaf.path, key);
    });
  }
  return settings::name_as_typed(message, s, keys);
}

//! Defaults (or a settings object) with keywords applied: no validation here, the C++
//! constructor that receives the settings validates once (see construct_validated).
template <class Settings>
Settings settings_from_kwargs(const py::handle& base, const py::dict& kwargs, const FieldTable<Settings>& table,
                              const char* type_name) {
  Settings s;
  if (!base.is_none()) {
    try {
      s = py::cast<Settings>(base);
    } catch (const py::cast_error&) {
      const std::string settings_name = py::str(py::type::of<Settings>().attr("__name__"));
      throw py::value_error("settings: expected a " + settings_name + " or None, got " +
                            std::string(py::str(py::repr(base))));
    }
  }
  apply_kwargs(s, table, kwargs, type_name, "setting");
  return s;
}

//! make() with an InvalidArgument of the settings' validation raised as ValueError naming the
//! Python keyword.
template <class Settings, class Make>
auto construct_validated(const Settings& s, const py::dict& typed, Make&& make) -> decltype(make()) {
  try {
    return make();
  } catch (const InvalidArgument&) {
    // The constructor's one validation failed: its message, without the "exfast settings: "
    // prefix, with the Python keyword (the check is run again only on this error path).
    const std::string error = s.validation_error();
    if (error.empty()) throw;  // not a settings problem (e.g. the model)
    throw py::value_error(python_message(error, s, typed));
  }
}

//! Properties for the nested settings structs of Owner (1:1 C++ names), returning the member
//! itself (assigning to its fields changes the owner). A name that is also a flat keyword of
//! `table` keeps the flat setter for values that are not the nested type.
template <class Owner, class PyClass>
void def_groups(PyClass& cls, FieldTable<Owner>& table) {
  Owner probe;
  std::size_t index = 0;
  visit_fields(probe, [&](const char* cname, auto& member, const FieldDoc& doc) {
    using T = std::decay_t<decltype(member)>;
    const std::size_t i = index++;
    if constexpr (has_fields_v<T>) {
      const std::string name = python_name(cname);
      std::function<void(Owner&, const py::handle&)> flat_set;
      for (Field<Owner>& f : table) {
        if (f.name == name) {
          flat_set = f.set;
          f.set = [i, flat_set](Owner& o, const py::handle& v) {
            if (py::isinstance<T>(v)) {
              direct_at<T>(o, i) = py::cast<T>(v);
            } else {
              flat_set(o, v);
            }
          };
        }
      }
      cls.def_property(
          name.c_str(), [i](Owner& o) -> T& { return direct_at<T>(o, i); },
          [i, flat_set, name](Owner& o, const py::object& v) {
            if (py::isinstance<T>(v)) {
              direct_at<T>(o, i) = py::cast<T>(v);
            } else if (flat_set) {
              flat_set(o, v);
            } else {
              const std::string type = py::str(py::type::of<T>().attr("__name__"));
              throw py::value_error(name + ": expected a " + type + ", got " + std::string(py::str(py::repr(v))));
            }
          },
          py::return_value_policy::reference_internal, doc.doc);
    }
  });
}

//! cls.read(table, where=""): the one settings reader (veloce/settings/reader.hpp) on a
//! mapping (parsed TOML, keyword settings): {flat keyword: value as given} of what it sets;
//! ValueError "where: key: why" naming the key as typed. Names and types only: the values'
//! ranges are checked once, by the constructor that receives them.
template <class Settings, class PyClass>
void def_read(PyClass& cls) {
  cls.def_static(
      "read",
      [](const py::object& table, const std::string& where) {
        Settings s;
        return read_settings_table(s, table, where);
      },
      py::arg("table"), py::arg("where") = "",
      "The settings a table (flat keywords, dotted C++ paths, sub-tables of the nested structs) sets, "
      "by flat keyword; ValueError naming the key.");
}

//! A settings struct as a Python class from its field list: the keyword constructor
//! (validated), the flat fields (field_names, to_dict, repr, ==, copy, pickle), the direct
//! fields by C++ name, the nested structs, validation_error() and schema().
//! flat = false for a struct that is only ever nested (ObserverSettings): its keywords and
//! field_names are then its C++ names.
template <class Settings, class PyClass>
void def_settings_from_list(PyClass& cls, const char* type_name, bool flat = true) {
  static FieldTable<Settings> table = flat ? flat_table<Settings>() : direct_table<Settings>();
  // Direct fields whose C++ name is not a flat keyword (nmpc_enabled beside nmpc).
  for (const Field<Settings>& f : direct_table<Settings>()) {
    bool is_flat = false;
    for (const Field<Settings>& g : table) is_flat |= g.name == f.name;
    if (!is_flat) def_field_property(cls, f);
  }
  def_fields(cls, table, type_name);
  // def_fields defined the flat properties; the nested structs take their names back (and a
  // flat keyword that is also a struct's name accepts the struct).
  def_groups(cls, table);
  static FieldTable<Settings> accepted = [] {
    FieldTable<Settings> all = table;
    for (const Field<Settings>& f : direct_table<Settings>()) {
      bool known = false;
      for (const Field<Settings>& g : all) known |= g.name == f.name;
      if (!known) all.push_back(f);
    }
    return all;
  }();
  cls.def(py::init([type_name](const py::kwargs& kwargs) {
            Settings s = settings_from_kwargs<Settings>(py::none(), kwargs, accepted, type_name);
            const std::string error = s.validation_error();
            if (!error.empty()) throw py::value_error(python_message(error, s, kwargs));
            return s;
          }),
          "Defaults with the given settings replaced, validated (ValueError naming the setting).");
  cls.def("validation_error", &Settings::validation_error, "An empty string when valid, else why not.");
  cls.def_property_readonly_static(
      "field_names",
      [](const py::object&) {
        py::list names;
        for (const auto& f : table) names.append(f.name);
        return py::tuple(names);
      },
      "The flat keywords, in order.");
  cls.def_static("schema", &schema_of<Settings>,
                 "Every leaf setting: keyword (flat), path (C++), name, type, doc, allow_inf, default, choices.");
  def_read<Settings>(cls);
}

//! The settings of a controller constructor: a settings object or None, then keywords (the
//! flat ones, the direct C++ names, the nested structs by name).
template <class Settings>
Settings controller_settings(const py::handle& base, const py::dict& kwargs, const char* type_name) {
  static FieldTable<Settings> accepted = [] {
    FieldTable<Settings> all = flat_table<Settings>();
    for (const Field<Settings>& f : direct_table<Settings>()) {
      bool known = false;
      for (const Field<Settings>& g : all) known |= g.name == f.name;
      if (!known) all.push_back(f);
    }
    // nested structs by name, when not a flat keyword
    Settings probe;
    std::size_t index = 0;
    visit_fields(probe, [&](const char* cname, auto& member, const FieldDoc& doc) {
      using T = std::decay_t<decltype(member)>;
      const std::size_t i = index++;
      if constexpr (has_fields_v<T>) {
        const std::string name = python_name(cname);
        Field<Settings>* flat = nullptr;
        for (Field<Settings>& g : all) {
          if (g.name == name) flat = &g;
        }
        auto set_group = [i, name](Settings& o, const py::handle& v) {
          const std::string type = py::str(py::type::of<T>().attr("__name__"));
          if (!py::isinstance<T>(v)) {
            throw py::value_error(name + ": expected a " + type + ", got " + std::string(py::str(py::repr(v))));
          }
          direct_at<T>(o, i) = py::cast<T>(v);
        };
        if (flat != nullptr) {
          auto flat_set = flat->set;
          flat->set = [flat_set, set_group](Settings& o, const py::handle& v) {
            if (py::isinstance<T>(v)) {
              set_group(o, v);
            } else {
              flat_set(o, v);
            }
          };
        } else {
          all.push_back(Field<Settings>{name, doc.doc, [](const Settings&) -> py::object { return py::none(); }, set_group});
        }
      }
    });
    return all;
  }();
  return settings_from_kwargs<Settings>(base, kwargs, accepted, type_name);
}

}  // namespace veloce::bindings
