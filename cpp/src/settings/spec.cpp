#include <veloce/settings/spec.hpp>

#include <cctype>

namespace veloce::settings {

namespace {

// Python's str.strip(): every kind of whitespace at both ends.
std::string strip(const std::string& s) {
  std::size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

}  // namespace

toml::table spec_value(const std::string& text) {
  try {
    toml::table t = toml::parse("v = " + text);
    if (t.contains("v") && t.size() == 1) return t;
  } catch (const toml::parse_error&) {
  }
  toml::table t;
  t.insert("v", text);
  return t;
}

std::vector<std::string> split_assignments(const std::string& text) {
  std::vector<std::string> parts;
  std::string cur;
  int depth = 0;
  char quote = 0;
  for (char c : text) {
    if (quote != 0) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '[' || c == '{' || c == '(') {
      ++depth;
    } else if (c == ']' || c == '}' || c == ')') {
      --depth;
    }
    if (c == ',' && depth == 0 && quote == 0) {
      parts.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  parts.push_back(cur);
  std::vector<std::string> out;
  for (const std::string& p : parts) {
    std::string t = strip(p);
    if (!t.empty()) out.push_back(std::move(t));
  }
  return out;
}

Assignments parse_assignments(const std::string& text) {
  Assignments a;
  for (const std::string& part : split_assignments(text)) {
    const std::size_t eq = part.find('=');
    const std::string name = eq == std::string::npos ? std::string() : strip(part.substr(0, eq));
    if (name.empty()) {
      a.errors.push_back(FieldError{part, "'" + part + "': expected NAME=VALUE"});
      continue;
    }
    const std::string value = strip(part.substr(eq + 1));
    if (value.empty()) {
      a.errors.push_back(FieldError{name, "empty value"});
      continue;
    }
    toml::table v = spec_value(value);
    bool replaced = false;
    for (auto& item : a.items) {
      if (item.first == name) {
        item.second = std::move(v);  // a dict: the first position, the last value
        replaced = true;
      }
    }
    if (!replaced) a.items.emplace_back(name, std::move(v));
  }
  return a;
}

bool take_assignment(Assignments& a, const std::string& name) {
  for (auto it = a.items.begin(); it != a.items.end(); ++it) {
    if (it->first == name) {
      a.items.erase(it);
      return true;
    }
  }
  return false;
}

ControllerSpecText split_controller_spec(const std::string& text) {
  const std::size_t colon = text.find(':');
  if (colon == std::string::npos) return {text, ""};
  return {text.substr(0, colon), text.substr(colon + 1)};
}

}  // namespace veloce::settings
