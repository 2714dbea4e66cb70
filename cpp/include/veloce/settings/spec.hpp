#pragma once
//! The spec language of the command lines: "KIND:name=value,name=value" (the harness's and the
//! Python CLI's --controller, veloce_rt's --set, --plant, --model): split on the commas
//! outside brackets and quotes, each value TOML syntax or else the text itself as a string
//! ("momentum=constant"). A name given twice: the last value counts, at the first position
//! (a Python dict). The assignments then go through the reader (reader.hpp).

#include <string>
#include <utility>
#include <vector>

#include <toml++/toml.h>

#include <veloce/settings/field_error.hpp>
#include <veloce/settings/reader.hpp>

namespace veloce::settings {

//! The value of a spec assignment: TOML syntax, or the text itself as a string.
toml::table spec_value(const std::string& text);  // the value under key "v"

//! Splits "a=1,b=[1,2],c='x,y'" on the commas outside brackets and quotes; pieces stripped,
//! empty ones dropped.
std::vector<std::string> split_assignments(const std::string& text);

//! The assignments of a spec, parsed: (name, value) in the order of first appearance, a name
//! given twice holding its last value. A piece without NAME=VALUE is an error.
struct Assignments {
  std::vector<std::pair<std::string, toml::table>> items;  //!< value under key "v"
  FieldErrors errors;
};
Assignments parse_assignments(const std::string& text);

//! Removes `name` from a spec ("label", which names a controller in the Python tables; the
//! harness runs one and reports its kind); false when absent.
bool take_assignment(Assignments& a, const std::string& name);

//! "KIND[:SETTINGS]": the kind as typed (not yet looked up, controller_kinds.hpp) and the
//! settings text after the first colon.
struct ControllerSpecText {
  std::string kind;
  std::string settings;
};
ControllerSpecText split_controller_spec(const std::string& text);

//! Applies parsed assignments: a key that names a nested struct takes a table of its fields.
template <class S>
FieldErrors apply_assignments(S& s, const Assignments& parsed, TypedKeys* typed = nullptr) {
  if (!parsed.errors.empty()) return parsed.errors;
  FieldErrors errors;
  for (const auto& [name, v] : parsed.items) {
    toml::table one;
    one.insert(name, *v.get("v"));
    FieldErrors e = apply(s, one, {}, "", typed);
    errors.insert(errors.end(), e.begin(), e.end());
  }
  return errors;
}

template <class S>
FieldErrors apply_assignments(S& s, const std::string& text, TypedKeys* typed = nullptr) {
  return apply_assignments(s, parse_assignments(text), typed);
}

}  // namespace veloce::settings
