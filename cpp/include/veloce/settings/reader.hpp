#pragma once
//! The one settings reader: any settings struct with a field list (veloce/field_list.hpp) set
//! from a TOML table, a parsed spec (spec.hpp) or a Python dict (the bindings convert it to a
//! table). The harness (--config, --controller) and Python (veloce_rt.config: TOML files, the
//! CLI's specs, --set) call it; nothing here names a setting, so a field added to a list is
//! read everywhere with no other edit (docs/architecture.md, "Settings: one reader").
//!
//! - Keys: a flat keyword in its Python spelling ("horizon", "observer", "nmpc_torque_limit",
//!   "lambda_"; FieldDoc::flat, python_spelling()), or the dotted C++ path of a field inside a
//!   nested struct ("cost.horizon", "solver.diagonal_scaling", "parameterization.lambda" or
//!   ".lambda_"). A flat keyword that several fields share sets all of them. A nested struct's
//!   name takes a table of its fields ("cost={horizon=5}", [controller.cost]).
//! - Values: TOML values (value.hpp). A field that allows infinity takes inf.
//! - Errors: one FieldError per bad key, naming the key as typed (field_error.hpp).

#include <string>
#include <utility>
#include <vector>

#include <toml++/toml.h>

#include <veloce/field_list.hpp>
#include <veloce/settings/field_error.hpp>
#include <veloce/settings/value.hpp>

namespace veloce::settings {

//! Which key the caller typed for each C++ path set, in order: a validation_error() message
//! names the C++ path ("cost.horizon must ..."), the user reads the key typed ("horizon").
using TypedKeys = std::vector<std::pair<std::string, std::string>>;  // (path, key)

namespace detail {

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
  std::string expected;
  std::vector<std::string> paths;  // the paths set
  template <class T>
  void operator()(const LeafField& leaf, T& member) {
    if (!expected.empty() || !names_leaf(key, leaf)) return;
    ++matched;
    paths.push_back(leaf.path);
    expected = convert(value, member, leaf.doc);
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

}  // namespace detail

template <class S>
bool is_group(S& s, const std::string& key) {
  bool found = false;
  visit_fields(s, detail::GroupFinder{key, "", found});
  return found;
}

//! True when s has a setting of flat keyword `keyword` (Python spelling).
template <class S>
bool has_keyword(const S& s, const std::string& keyword) {
  bool found = false;
  for_each_leaf(s, [&](const LeafField& leaf, const auto&) { found |= python_spelling(leaf.flat) == keyword; });
  return found;
}

//! The flat keyword (Python spelling) of the leaf at C++ path `path`; "" when none.
template <class S>
std::string keyword_of(const S& s, const std::string& path) {
  std::string flat;
  for_each_leaf(s, [&](const LeafField& leaf, const auto&) {
    if (leaf.path == path) flat = python_spelling(leaf.flat);
  });
  return flat;
}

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

//! "unknown name 'key'; valid names: kp, kd, ... (or a dotted path such as cost.horizon)".
template <class S>
std::string unknown_name_message(const S& s, const std::string& key) {
  std::string msg = "unknown name '" + key + "'; valid names:";
  for_each_leaf(s, [&msg](const LeafField& leaf, const auto&) {
    const std::string flat = python_spelling(leaf.flat);
    if ((msg + ",").find(" " + flat + ",") == std::string::npos) msg += " " + flat + ",";
  });
  msg.pop_back();
  std::string example;  // a field of a nested struct, when there is one
  for_each_leaf(s, [&example](const LeafField& leaf, const auto&) {
    if (example.empty() && leaf.path.find('.') != std::string::npos) example = leaf.path;
  });
  return example.empty() ? msg : msg + " (or a dotted path such as " + example + ")";
}

//! Sets the field(s) named key (path or flat keyword) from value: no error when done. typed
//! (when given) records (path, key) of every field set.
template <class S>
FieldErrors assign(S& s, const std::string& key, const toml::node& value, TypedKeys* typed = nullptr) {
  detail::LeafAssigner a{key, value, 0, {}, {}};
  for_each_leaf(s, a);
  if (!a.expected.empty()) return {FieldError{key, "expected " + a.expected + ", got " + describe(value)}};
  if (a.matched == 0) return {FieldError{key, unknown_name_message(s, key)}};
  if (typed != nullptr) {
    for (const std::string& p : a.paths) typed->emplace_back(p, key);
  }
  return {};
}

//! The reader: applies a table of key = value pairs (paths or flat keywords) and sub-tables for
//! nested settings structs ([controller.cost] horizon = 5) to s. prefix is the path of the
//! table in s; skip lists keys the caller reads itself ("kind", "label"). Every bad key gives
//! one FieldError (the good ones are applied); empty: all applied.
template <class S>
FieldErrors apply(S& s, const toml::table& table, const std::vector<std::string>& skip = {},
                  const std::string& prefix = "", TypedKeys* typed = nullptr) {
  FieldErrors errors;
  for (const auto& [k, node] : table) {
    const std::string key(k.str());
    bool skipped = false;
    for (const std::string& x : skip) skipped |= x == key;
    if (skipped) continue;
    const std::string path = prefix + key;
    FieldErrors e = node.is_table() && is_group(s, path) ? apply(s, *node.as_table(), {}, path + ".", typed)
                                                          : assign(s, path, node, typed);
    errors.insert(errors.end(), e.begin(), e.end());
  }
  return errors;
}

//! A validation_error() message ("cost.horizon must lie in [1, 64], got 0") with its leading
//! C++ path replaced by the key the caller typed for it (the last one), or by its flat keyword:
//! every message the user reads names the setting in its Python spelling.
template <class S>
std::string name_as_typed(const std::string& message, const S& s, const TypedKeys& typed = {}) {
  const std::size_t end = message.find_first_of(" :");
  const std::string path = message.substr(0, end);
  const std::string rest = end == std::string::npos ? std::string() : message.substr(end);
  for (auto it = typed.rbegin(); it != typed.rend(); ++it) {
    if (it->first == path) return it->second + rest;
  }
  const std::string flat = keyword_of(s, path);
  return flat.empty() ? message : flat + rest;
}

}  // namespace veloce::settings
