#pragma once
//! One value of a settings table (a toml::node) into one field of a settings struct: the
//! conversion of every field type the field lists use (veloce/field_list.hpp), and the words of
//! the message when the value does not fit ("expected a whole number, got 2.5").

#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <string>
#include <type_traits>

#include <toml++/toml.h>  // Debian libtomlplusplus-dev ships toml.h

#include <veloce/field_list.hpp>
#include <veloce/types.hpp>

namespace veloce::settings {

//! A value as the user typed it, for messages: 'text', 2.5, [1, 2], a table, inf.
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
    if (std::isnan(x)) {
      s << "nan";
    } else if (std::isinf(x)) {
      s << (x > 0 ? "inf" : "-inf");
    } else {
      char buf[32];
      const auto result = std::to_chars(buf, buf + sizeof buf, x);  // shortest round-trip form
      s << std::string(buf, result.ptr);
    }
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

//! Sets member from n; returns what was expected ("" when done, member then set).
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

}  // namespace veloce::settings
