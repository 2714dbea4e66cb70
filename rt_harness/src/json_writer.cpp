#include <veloce/harness/json_writer.hpp>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace veloce::harness {

std::string json_escape(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\b':
        out += "\\b";
        break;
      case '\f':
        out += "\\f";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
          out += buf;
        } else {
          out += c;  // UTF-8 passes through unchanged
        }
    }
  }
  return out;
}

std::string json_number(double x) {
  if (!std::isfinite(x)) return "null";
  char buf[32];
  const auto result = std::to_chars(buf, buf + sizeof buf, x);  // shortest round-trip form
  return std::string(buf, result.ptr);
}

void JsonWriter::newline(std::size_t depth) {
  if (indent_ <= 0) return;
  out_ << '\n' << std::string(depth * static_cast<std::size_t>(indent_), ' ');
}

void JsonWriter::before_value() {
  if (stack_.empty()) {
    if (wrote_top_) throw std::logic_error("JsonWriter: a second top-level value");
    wrote_top_ = true;
    return;
  }
  Level& level = stack_.back();
  if (level.object) {
    if (!level.key_pending) throw std::logic_error("JsonWriter: a value in an object needs a key first");
    level.key_pending = false;
    return;
  }
  if (!level.empty) out_ << (level.compact ? ", " : ",");
  if (!level.compact) newline(stack_.size());
  level.empty = false;
}

JsonWriter& JsonWriter::key(std::string_view name) {
  if (stack_.empty() || !stack_.back().object) throw std::logic_error("JsonWriter: a key outside an object");
  Level& level = stack_.back();
  if (level.key_pending) throw std::logic_error("JsonWriter: two keys in a row");
  if (!level.empty) out_ << ',';
  newline(stack_.size());
  out_ << '"' << json_escape(name) << "\":" << (indent_ > 0 ? " " : "");
  level.empty = false;
  level.key_pending = true;
  return *this;
}

JsonWriter& JsonWriter::begin_object() {
  before_value();
  out_ << '{';
  stack_.push_back({true, false});
  return *this;
}

JsonWriter& JsonWriter::end_object() {
  if (stack_.empty() || !stack_.back().object || stack_.back().key_pending) {
    throw std::logic_error("JsonWriter: end_object without a matching begin_object");
  }
  const bool empty = stack_.back().empty;
  stack_.pop_back();
  if (!empty) newline(stack_.size());
  out_ << '}';
  return *this;
}

JsonWriter& JsonWriter::begin_array(bool compact) {
  before_value();
  out_ << '[';
  stack_.push_back({false, compact});
  return *this;
}

JsonWriter& JsonWriter::end_array() {
  if (stack_.empty() || stack_.back().object) throw std::logic_error("JsonWriter: end_array without begin_array");
  const Level level = stack_.back();
  stack_.pop_back();
  if (!level.empty && !level.compact) newline(stack_.size());
  out_ << ']';
  return *this;
}

JsonWriter& JsonWriter::value(std::string_view s) {
  before_value();
  out_ << '"' << json_escape(s) << '"';
  return *this;
}

JsonWriter& JsonWriter::value(double x) {
  before_value();
  out_ << json_number(x);
  return *this;
}

JsonWriter& JsonWriter::value(bool b) {
  before_value();
  out_ << (b ? "true" : "false");
  return *this;
}

JsonWriter& JsonWriter::integer(const std::string& digits) {
  before_value();
  out_ << digits;
  return *this;
}

JsonWriter& JsonWriter::null() {
  before_value();
  out_ << "null";
  return *this;
}

JsonWriter& JsonWriter::raw(std::string_view json) {
  before_value();
  out_ << json;
  return *this;
}

}  // namespace veloce::harness
