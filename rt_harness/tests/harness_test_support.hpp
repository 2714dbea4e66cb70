#pragma once
// Options and system calls the harness tests share: short runs under SCHED_OTHER that touch
// no machine-wide setting, whoever runs them.

#include <cerrno>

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

}  // namespace veloce::harness::testing
