#pragma once
// Options and system calls the harness tests share: short runs under SCHED_OTHER that touch
// no machine-wide setting, whoever runs them.

#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <string>

#include <gtest/gtest.h>

#include <veloce/harness/options.hpp>
#include <veloce/harness/realtime.hpp>

namespace veloce::harness::testing {

//! A short unprivileged run: SCHED_OTHER, no PM QoS request, no summary.
inline HarnessOptions short_run(ControllerKind controller, long cycles) {
  HarnessOptions o;
  o.controller = controller;
  o.controller_kind = to_string(controller);
  o.cycles = cycles;
  o.priority = 0;
  o.cpu_dma_latency_us = -1;
  o.quiet = true;
  return o;
}

//! System calls that succeed without doing anything: the machine stays untouched.
inline SystemCalls accepting_calls() {
  SystemCalls c;
  c.lock_memory = [] { return 0; };
  c.unlock_memory = [] { return 0; };
  c.set_fifo = [](int) { return 0; };
  c.set_other = [] { return 0; };
  c.set_affinity = [](int) { return 0; };
  return c;
}

//! A machine that refuses everything an unprivileged user may be refused.
inline SystemCalls refusing_calls() {
  SystemCalls c = accepting_calls();
  c.lock_memory = [] { return ENOMEM; };
  c.set_fifo = [](int) { return EPERM; };
  c.set_affinity = [](int) { return EINVAL; };
  return c;
}

// The text of the JSON value of "key": up to the next comma or closing brace at its level.
inline std::string json_value(const std::string& json, const std::string& object, const std::string& key) {
  const std::size_t at = json.find("\"" + object + "\": {");
  if (at == std::string::npos) return "<no object " + object + ">";
  const std::size_t k = json.find("\"" + key + "\": ", at);
  if (k == std::string::npos) return "<no key " + key + ">";
  const std::size_t b = k + key.size() + 4;
  std::size_t e = b;
  int depth = 0;
  for (; e < json.size(); ++e) {
    const char c = json[e];
    if (c == '{' || c == '[') ++depth;
    if (c == '}' || c == ']') {
      if (depth == 0) break;
      --depth;
    }
    if (c == ',' && depth == 0) break;
  }
  std::string v = json.substr(b, e - b);
  while (!v.empty() && std::isspace(static_cast<unsigned char>(v.back()))) v.pop_back();
  return v;
}

inline double json_number(const std::string& json, const std::string& object, const std::string& key) {
  const std::string v = json_value(json, object, key);
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  EXPECT_TRUE(end != v.c_str() && *end == '\0') << key << ": " << v;
  return x;
}

}  // namespace veloce::harness::testing
