#pragma once
//! One field list per settings struct (docs/architecture.md, "Settings: one field list").
//!
//! Beside each settings struct its header declares
//!
//!   template <class S, class V, field_list_for<S, PdSettings> = 0>
//!   void visit_fields(S& s, V&& v) {
//!     v("kp", s.kp, field_doc("proportional gain [N m/rad]"));
//!     ...
//!   }
//!
//! S is the struct or its const, so one list serves readers and writers. A member that is
//! itself a settings struct (it has visit_fields) is visited the same way: the visitor sees
//! it and may recurse. That list is the only place a setting is named: the Python bindings
//! (bindings/settings_class.hpp), the harness's settings input and its report
//! (rt_harness/include/veloce/harness/settings_io.hpp) and the Python TOML schema
//! (python/veloce_rt/config.py) are generated from it.
//!
//! Field types the consumers understand: double, int, bool, std::uint64_t, std::string,
//! Vec4, std::array<double, 4>, std::array<bool, 4>, an enum with enum_names() (below), and
//! nested settings structs; in result records also long and std::array<int, N> of counts by
//! an enum's values (RunMetrics::status_counts, spelled by enum_names of ControllerStatus).

#include <array>
#include <cstdint>
#include <string>
#include <type_traits>
#include <utility>

#include <veloce/types.hpp>

namespace veloce {

//! What a field list says about one field beyond its name and member.
struct FieldDoc {
  const char* doc = "";        //!< one line, unit in brackets
  const char* flat = nullptr;  //!< the flat keyword spelling when it is not the name (Python, specs)
  bool infinity_allowed = false;  //!< +-inf is a value ("none"), and None / "inf" read as +inf
  std::string (*choices)() = nullptr;  //!< the valid values of a string field, for messages
  //! Results only: the part of a record's output the field belongs to (RunMetrics' "steps":
  //! SimResult.step_statistics() rather than metrics()); nullptr: the record's main part.
  const char* section = nullptr;

  //! The flat keyword of this field (Python ExFastNmpcPd(observer=...), specs, TOML).
  constexpr FieldDoc flat_name(const char* name) const {
    FieldDoc d = *this;
    d.flat = name;
    return d;
  }
  //! The valid values of a string field ("LD_SLSQP, LD_MMA, ..."), for messages.
  constexpr FieldDoc valid_values(std::string (*list)()) const {
    FieldDoc d = *this;
    d.choices = list;
    return d;
  }
  //! +-inf accepted (None and "inf" mean +inf).
  constexpr FieldDoc allow_infinity() const {
    FieldDoc d = *this;
    d.infinity_allowed = true;
    return d;
  }
  //! A result field in the named part of its record's output (FieldDoc::section).
  constexpr FieldDoc in_section(const char* name) const {
    FieldDoc d = *this;
    d.section = name;
    return d;
  }
};

constexpr FieldDoc field_doc(const char* doc) { return FieldDoc{doc}; }

//! enable_if for a visit_fields of T that accepts T and const T.
template <class S, class T>
using field_list_for = std::enable_if_t<std::is_same_v<std::remove_const_t<S>, T>, int>;

//! The same for a result record's list (StepInfo, RunMetrics, ...): a separate name, so that
//! what scans the headers for settings structs (python/tests/test_settings_fields.py) finds
//! the settings alone.
template <class S, class R>
using result_list_for = std::enable_if_t<std::is_same_v<std::remove_const_t<S>, R>, int>;

//! Base with the constness of S: visit_fields of a derived struct visits its base first.
template <class S, class Base>
using like_t = std::conditional_t<std::is_const_v<S>, const Base, Base>;

//! One value of an enum and its spelling.
template <class E>
struct EnumName {
  const char* name;
  E value;
};

namespace detail {
struct NullVisitor {
  template <class T>
  void operator()(const char*, T&, const FieldDoc&) const noexcept {}
};
template <class T, class = void>
struct HasFields : std::false_type {};
template <class T>
struct HasFields<T, std::void_t<decltype(visit_fields(std::declval<T&>(), std::declval<NullVisitor&>()))>>
    : std::true_type {};
template <class T, class = void>
struct HasEnumNames : std::false_type {};
template <class T>
struct HasEnumNames<T, std::void_t<decltype(enum_names(std::declval<T>()))>> : std::true_type {};
}  // namespace detail

//! True for a struct with a field list.
template <class T>
constexpr bool has_fields_v = detail::HasFields<std::remove_const_t<T>>::value;

//! True for an enum that spells its values with enum_names(E) (found by ADL).
template <class T>
constexpr bool has_enum_names_v = std::is_enum_v<T> && detail::HasEnumNames<T>::value;

//! The spelling of an enum value ("" when it has none).
template <class E>
const char* enum_name(E value) noexcept {
  for (const auto& n : enum_names(value)) {
    if (n.value == value) return n.name;
  }
  return "";
}

//! The value of a spelling; false when none matches.
template <class E>
bool enum_from_name(const std::string& name, E& out) noexcept {
  for (const auto& n : enum_names(E{})) {
    if (name == n.name) {
      out = n.value;
      return true;
    }
  }
  return false;
}

//! The number of values of an enum with enum_names().
template <class E>
constexpr std::size_t enum_count() noexcept {
  return enum_names(E{}).size();
}

//! "a, b or c": the spellings of an enum, for messages.
template <class E>
std::string enum_choices() {
  std::string s;
  const auto names = enum_names(E{});
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) s += i + 1 == names.size() ? " or " : ", ";
    s += std::string("'") + names[i].name + "'";
  }
  return s;
}

//! The Python spelling of a field or keyword name: a Python keyword gets a trailing underscore
//! ("lambda" -> "lambda_"). The bindings, the harness's spec and its TOML input all spell the
//! flat keywords this way, so the three accept the same names.
inline std::string python_spelling(const std::string& name) {
  static const char* const keywords[] = {"lambda", "class", "def", "from", "global", "import", "in", "is",
                                         "pass", "return", "with", "yield", "not", "and", "or", "del"};
  for (const char* k : keywords) {
    if (name == k) return name + "_";
  }
  return name;
}

//! One leaf field of a settings tree (a field that is not itself a settings struct).
struct LeafField {
  std::string path;  //!< dotted C++ path from the root, "cost.horizon"
  const char* name;  //!< last path component, "horizon"
  std::string flat;  //!< the flat keyword, "horizon" (FieldDoc::flat or the name)
  FieldDoc doc;
};

namespace detail {
template <class F>
struct LeafVisitor {
  F& f;
  std::string prefix;
  template <class T>
  void operator()(const char* name, T& member, const FieldDoc& doc) {
    if constexpr (has_fields_v<T>) {
      visit_fields(member, LeafVisitor<F>{f, prefix + name + "."});
    } else {
      f(LeafField{prefix + name, name, doc.flat != nullptr ? doc.flat : name, doc}, member);
    }
  }
};
}  // namespace detail

//! Calls f(LeafField, member&) for every leaf of s, depth first in list order. Not for the
//! real-time path (it builds strings).
template <class S, class F>
void for_each_leaf(S& s, F&& f) {
  visit_fields(s, detail::LeafVisitor<std::remove_reference_t<F>>{f, ""});
}

}  // namespace veloce
