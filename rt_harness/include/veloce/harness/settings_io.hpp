#pragma once
//! Any settings struct with a field list (veloce/field_list.hpp) in and out of the harness:
//! its JSON for the report (every field, C++ names, nested as in C++), and its values from a
//! TOML table or from "name=value" assignments of the spec language the Python CLI speaks
//! (docs/harness.md). Nothing here names a setting: a field added to a list shows up in the
//! report, the spec and the TOML input with no other edit (rt_harness/tests/test_harness_settings.cpp).
//!
//! The language is exactly the Python CLI's (python/veloce_rt/config.py parse_controller and
//! validate_settings; python/tests/test_harness_spec_parity.py feeds both the same specs):
//! - Keys: a flat keyword in its Python spelling ("horizon", "observer", "nmpc_torque_limit",
//!   "lambda_"; FieldDoc::flat, python_spelling()), or the dotted C++ path of a field inside a
//!   nested struct ("cost.horizon", "solver.diagonal_scaling", "parameterization.lambda" or
//!   ".lambda_"). A flat keyword that several fields share sets all of them. A nested struct's
//!   name takes a table of its fields ("cost={horizon=5}", [controller.cost]).
//! - Values: TOML syntax (1, 2.5, true, [1, 2, 3, 4], "text", inf), a bare word as a string.
//!   A field that allows infinity takes inf (there is no "none" word: Python's None is inf).
//! - A key given twice: the last value counts (a Python dict).

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <toml++/toml.h>  // Debian libtomlplusplus-dev ships toml.h

#include <veloce/field_list.hpp>
#include <veloce/types.hpp>

#include <veloce/harness/json_writer.hpp>

namespace veloce::harness {

// --- JSON ---------------------------------------------------------------------------------

namespace detail {

struct JsonFieldWriter {
  JsonWriter& w;
  template <class T>
  void operator()(const char* name, const T& member, const FieldDoc&) {
    w.key(name);
    write(member);
  }
  template <class T>
  void write(const T& member) {
    if constexpr (has_fields_v<T>) {
      w.begin_object();
      visit_fields(member, *this);
      w.end_object();
    } else if constexpr (std::is_enum_v<T>) {
      w.value(enum_name(member));
    } else if constexpr (std::is_same_v<T, Vec4>) {
      w.begin_array(true);
      for (int i = 0; i < 4; ++i) w.value(member[i]);
      w.end_array();
    } else if constexpr (std::is_same_v<T, std::array<double, 4>> || std::is_same_v<T, std::array<bool, 4>>) {
      w.begin_array(true);
      for (const auto x : member) w.value(x);
      w.end_array();
    } else {
      w.value(member);  // double (non-finite: null), int, bool, std::uint64_t, std::string
    }
  }
};

}  // namespace detail

//! Writes s as a JSON object: every field by its C++ name, nested structs as objects, enums by
//! their spelling, vectors as arrays, a non-finite number as null.
template <class S>
void write_fields(JsonWriter& w, const S& s) {
  detail::JsonFieldWriter{w}.write(s);
}

//! write_fields into a compact string.
template <class S>
std::string fields_json(const S& s) {
  std::ostringstream out;
  JsonWriter w(out, 0);
  write_fields(w, s);
  return out.str();
}

// --- values -------------------------------------------------------------------------------

//! The value of a spec assignment: TOML syntax, or the text itself as a string.
inline toml::table spec_value(const std::string& text) {
  try {
    toml::table t = toml::parse("v = " + text);
    if (t.contains("v")) return t;
  } catch (const toml::parse_error&) {
  }
  toml::table t;
  t.insert("v", text);
  return t;
}

namespace detail {

inline std::string describe(const toml::node& n) {
  std::ostringstream s;
  if (n.is_string()) {
    s << "'" << n.as_string()->get() << "'";
  } else if (n.is_table()) {
    s << "a table";
  } else if (n.is_array()) {
    s << "[";
    const toml::array& a = *n.as_array();
    for (std::size_t i = 0; i < a.size(); ++i) s << (i ? ", " : "") << describe(a[i]);
    s << "]";
  } else if (n.is_boolean()) {
    s << (n.as_boolean()->get() ? "true" : "false");
  } else if (n.is_integer()) {
    s << n.as_integer()->get();
  } else if (n.is_floating_point()) {
    const double x = n.as_floating_point()->get();
    s << (std::isnan(x) ? "nan" : std::isinf(x) ? (x > 0 ? "inf" : "-inf") : json_number(x));
  } else {
    s << "a date or time";
  }
  return s.str();
}

inline bool number_of(const toml::node& n, double& out) {
  if (n.is_integer()) {
    out = static_cast<double>(n.as_integer()->get());
    return true;
  }
  if (n.is_floating_point()) {
    out = n.as_floating_point()->get();
    return true;
  }
  return false;
}

// Sets member from n; returns what was expected ("" when done).
template <class T>
std::string convert(const toml::node& n, T& member, const FieldDoc& doc) {
  if constexpr (std::is_same_v<T, double>) {
    double x = 0.0;
    if (!number_of(n, x)) return doc.infinity_allowed ? "a number, or inf" : "a number";
    if (std::isnan(x) || (std::isinf(x) && !doc.infinity_allowed)) return "a finite number";
    member = x;
    return {};
  } else if constexpr (std::is_same_v<T, bool>) {
    if (!n.is_boolean()) return "true or false";
    member = n.as_boolean()->get();
    return {};
  } else if constexpr (std::is_same_v<T, int>) {
    if (!n.is_integer()) return "a whole number";
    const std::int64_t x = n.as_integer()->get();
    if (x < std::numeric_limits<int>::min() || x > std::numeric_limits<int>::max()) return "a whole number in range";
    member = static_cast<int>(x);
    return {};
  } else if constexpr (std::is_same_v<T, std::uint64_t>) {
    if (!n.is_integer() || n.as_integer()->get() < 0) return "a whole number >= 0";
    member = static_cast<std::uint64_t>(n.as_integer()->get());
    return {};
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (!n.is_string()) return doc.choices != nullptr ? "one of " + doc.choices() : std::string("a string");
    member = n.as_string()->get();
    return {};
  } else if constexpr (std::is_enum_v<T>) {
    const std::string choices = "one of " + enum_choices<T>();
    if (!n.is_string()) return choices;
    return enum_from_name(n.as_string()->get(), member) ? std::string() : choices;
  } else if constexpr (std::is_same_v<T, Vec4> || std::is_same_v<T, std::array<double, 4>>) {
    constexpr bool scalar_ok = std::is_same_v<T, Vec4>;
    const char* expected = scalar_ok ? "a number or an array of 4 numbers" : "an array of 4 numbers";
    double x = 0.0;
    if (scalar_ok && number_of(n, x)) {
      if (!std::isfinite(x)) return "finite numbers";
      for (int i = 0; i < 4; ++i) member[i] = x;
      return {};
    }
    if (!n.is_array() || n.as_array()->size() != 4) return expected;
    T v = member;
    for (int i = 0; i < 4; ++i) {
      if (!number_of((*n.as_array())[static_cast<std::size_t>(i)], x)) return expected;
      if (!std::isfinite(x)) return "finite numbers";
      v[i] = x;
    }
    member = v;
    return {};
  } else if constexpr (std::is_same_v<T, std::array<bool, 4>>) {
    if (!n.is_array() || n.as_array()->size() != 4) return "an array of 4 booleans";
    T v = member;
    for (std::size_t i = 0; i < 4; ++i) {
      const toml::node& e = (*n.as_array())[i];
      if (!e.is_boolean()) return "an array of 4 booleans";
      v[i] = e.as_boolean()->get();
    }
    member = v;
    return {};
  } else {
    static_assert(sizeof(T) == 0, "field type without a TOML conversion");
    return {};
  }
}

// True when key names leaf: its flat keyword (Python spelling), or, for a leaf of a nested
// struct, its dotted path with the last name in C++ or Python spelling.
inline bool names_leaf(const std::string& key, const LeafField& leaf) {
  if (key == python_spelling(leaf.flat)) return true;
  const std::size_t dot = leaf.path.rfind('.');
  if (dot == std::string::npos) return false;  // a top-level field is reached by its flat keyword
  return key == leaf.path || key == leaf.path.substr(0, dot + 1) + python_spelling(leaf.name);
}

// Assigns every leaf key names.
struct LeafAssigner {
  const std::string& key;
  const toml::node& value;
  int matched = 0;
  std::string error;
  std::vector<std::string>* paths = nullptr;  // the paths set, when wanted
  template <class T>
  void operator()(const LeafField& leaf, T& member) {
    if (!error.empty() || !names_leaf(key, leaf)) return;
    ++matched;
    if (paths != nullptr) paths->push_back(leaf.path);
    const std::string expected = convert(value, member, leaf.doc);
    if (!expected.empty()) error = key + ": expected " + expected + ", got " + describe(value);
  }
};

// True when key names a nested settings struct of s (a TOML table may set it).
struct GroupFinder {
  const std::string& key;
  std::string prefix;
  bool& found;
  template <class T>
  void operator()(const char* name, T& member, const FieldDoc&) {
    if constexpr (has_fields_v<T>) {
      const std::string path = prefix + name;
      if (path == key) found = true;
      visit_fields(member, GroupFinder{key, path + ".", found});
    }
  }
};

template <class S>
bool is_group(S& s, const std::string& key) {
  bool found = false;
  visit_fields(s, GroupFinder{key, "", found});
  return found;
}

}  // namespace detail

//! Every key a settings struct accepts: its flat keywords, then the dotted paths that differ.
template <class S>
std::vector<std::string> setting_keys(const S& s) {
  std::vector<std::string> keys;
  const auto add = [&keys](const std::string& k) {
    for (const std::string& have : keys) {
      if (have == k) return;
    }
    keys.push_back(k);
  };
  for_each_leaf(s, [&](const LeafField& leaf, const auto&) { add(python_spelling(leaf.flat)); });
  for_each_leaf(s, [&](const LeafField& leaf, const auto&) {
    if (leaf.path.find('.') != std::string::npos) add(leaf.path);
  });
  return keys;
}

//! Sets the field(s) named key (path or flat keyword) from value. Returns "" when done, else a
//! one-line message naming key (an unknown key lists the valid ones).
//! Which key the caller typed for each path set: error messages of validation_error() name
//! the C++ path ("cost.horizon must ..."), the user should read the key typed ("horizon").
using TypedKeys = std::vector<std::pair<std::string, std::string>>;  // (path, key)

template <class S>
std::string assign_setting(S& s, const std::string& key, const toml::node& value, TypedKeys* typed = nullptr) {
  std::vector<std::string> paths;
  detail::LeafAssigner a{key, value, 0, {}, &paths};
  for_each_leaf(s, a);
  if (!a.error.empty()) return a.error;
  if (a.matched > 0) {
    if (typed != nullptr) {
      for (const std::string& p : paths) typed->emplace_back(p, key);
    }
    return {};
  }
  std::string msg = "unknown setting '" + key + "'; the settings are";
  for_each_leaf(s, [&msg](const LeafField& leaf, const auto&) {
    const std::string flat = python_spelling(leaf.flat);
    if (msg.find(" " + flat + ",") == std::string::npos) msg += " " + flat + ",";
  });
  msg.pop_back();
  std::string example;  // a field of a nested struct, when there is one
  for_each_leaf(s, [&example](const LeafField& leaf, const auto&) {
    if (example.empty() && leaf.path.find('.') != std::string::npos) example = leaf.path;
  });
  return example.empty() ? msg : msg + " (or a dotted path such as " + example + ")";
}

//! Applies a TOML table: key = value pairs (paths or flat keywords) and sub-tables for nested
//! settings structs ([controller.cost] horizon = 5). prefix is the path of the table in s.
//! skip lists keys the caller reads itself (e.g. "kind"). Returns "" or the first error.
template <class S>
std::string apply_table(S& s, const toml::table& table, const std::vector<std::string>& skip = {},
                        const std::string& prefix = "", TypedKeys* typed = nullptr) {
  for (const auto& [k, node] : table) {
    const std::string key(k.str());
    bool skipped = false;
    for (const std::string& x : skip) skipped |= x == key;
    if (skipped) continue;
    const std::string path = prefix + key;
    if (node.is_table() && detail::is_group(s, path)) {
      const std::string error = apply_table(s, *node.as_table(), {}, path + ".", typed);
      if (!error.empty()) return error;
      continue;
    }
    const std::string error = assign_setting(s, path, node, typed);
    if (!error.empty()) return error;
  }
  return {};
}

//! Splits "a=1,b=[1,2],c='x,y'" on the commas outside brackets and quotes.
std::vector<std::string> split_assignments(const std::string& text);

//! Applies "name=value,name=value" (the part after "kind:" of a controller spec). Returns ""
//! or the first error, naming the setting as typed.
//! The assignments of a spec, parsed: (name, value) in the order of first appearance, a name
//! given twice holding its last value (as the Python dict of parse_assignments). "" or the
//! first error in `error`.
struct Assignments {
  std::vector<std::pair<std::string, toml::table>> items;  //!< value under key "v"
  std::string error;
};
Assignments parse_assignments(const std::string& text);

//! Removes `name` from a spec ("label", which names a controller in the Python tables; the
//! harness runs one and reports its kind); false when absent.
bool take_assignment(Assignments& a, const std::string& name);

//! Applies parsed assignments: a key that names a nested struct takes a table of its fields.
template <class S>
std::string apply_assignments(S& s, const Assignments& parsed, TypedKeys* typed = nullptr) {
  if (!parsed.error.empty()) return parsed.error;
  for (const auto& [name, v] : parsed.items) {
    toml::table one;
    one.insert(name, *v.get("v"));
    const std::string error = apply_table(s, one, {}, "", typed);
    if (!error.empty()) return error;
  }
  return {};
}

template <class S>
std::string apply_assignments(S& s, const std::string& text, TypedKeys* typed = nullptr) {
  return apply_assignments(s, parse_assignments(text), typed);
}

//! A validation_error() message ("cost.horizon must lie in [1, 64], got 0") with its leading
//! C++ path replaced by the key the caller typed for it (the last one), or by its flat keyword.
template <class S>
std::string name_as_typed(const std::string& message, const S& s, const TypedKeys& typed) {
  const std::size_t end = message.find_first_of(" :");
  const std::string path = message.substr(0, end);
  const std::string rest = end == std::string::npos ? std::string() : message.substr(end);
  for (auto it = typed.rbegin(); it != typed.rend(); ++it) {
    if (it->first == path) return it->second + rest;
  }
  std::string flat;
  for_each_leaf(s, [&](const LeafField& leaf, const auto&) {
    if (leaf.path == path) flat = python_spelling(leaf.flat);
  });
  return flat.empty() ? message : flat + rest;
}

}  // namespace veloce::harness
