#pragma once
//! A small streaming JSON writer: objects, arrays, strings (escaped), numbers (shortest
//! round-trip form; NaN and infinity become null, which JSON lacks), booleans and null.

#include <cstdint>
#include <ostream>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace veloce::harness {

//! Escapes s for a JSON string literal (without the quotes).
std::string json_escape(std::string_view s);

//! The shortest decimal that reads back as x; "null" when x is not finite.
std::string json_number(double x);

//! Writes one JSON document. Misuse (a value where a key is due, unbalanced ends) throws
//! std::logic_error: it is a bug in the caller, not a runtime condition.
class JsonWriter {
 public:
  //! indent: spaces per level; 0 writes everything on one line.
  explicit JsonWriter(std::ostream& out, int indent = 2) : out_(out), indent_(indent) {}

  JsonWriter& begin_object();
  JsonWriter& end_object();
  //! compact: the elements go on one line (long numeric arrays such as the histogram).
  JsonWriter& begin_array(bool compact = false);
  JsonWriter& end_array();
  JsonWriter& key(std::string_view name);

  JsonWriter& value(std::string_view s);
  JsonWriter& value(const char* s) { return s ? value(std::string_view(s)) : null(); }
  JsonWriter& value(const std::string& s) { return value(std::string_view(s)); }
  JsonWriter& value(double x);
  JsonWriter& value(bool b);
  template <class T, std::enable_if_t<std::is_integral_v<T> && !std::is_same_v<T, bool>, int> = 0>
  JsonWriter& value(T n) {
    return integer(std::is_signed_v<T> ? std::to_string(static_cast<long long>(n))
                                       : std::to_string(static_cast<unsigned long long>(n)));
  }
  JsonWriter& null();
  //! A complete JSON value produced elsewhere, written as is.
  JsonWriter& raw(std::string_view json);

  //! key(name) then value(v).
  template <class T>
  JsonWriter& field(std::string_view name, const T& v) {
    key(name);
    return value(v);
  }

  //! True once the top-level value is complete.
  bool done() const noexcept { return stack_.empty() && wrote_top_; }

 private:
  struct Level {
    bool object;
    bool compact;
    bool empty = true;
    bool key_pending = false;
  };
  JsonWriter& integer(const std::string& digits);
  void before_value();
  void newline(std::size_t depth);

  std::ostream& out_;
  int indent_;
  std::vector<Level> stack_;
  bool wrote_top_ = false;
};

}  // namespace veloce::harness
