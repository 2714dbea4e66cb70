#pragma once
//! Any settings struct with a field list (veloce/field_list.hpp) out of the harness: its JSON
//! for the report (every field, C++ names, nested as in C++). Nothing here names a setting: a
//! field added to a list shows up in the report with no other edit
//! (rt_harness/tests/test_harness_settings.cpp). Settings come in through the one reader,
//! veloce/settings/ (the TOML tables and specs the Python CLI reads too, docs/harness.md).

#include <array>
#include <sstream>
#include <string>
#include <type_traits>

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

}  // namespace veloce::harness
