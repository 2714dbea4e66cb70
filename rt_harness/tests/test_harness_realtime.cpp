// Real-time setup: refusals become warnings and a SCHED_OTHER run, or an error under
// --require-rt; the preemption model is read from its three sources.

#include <sstream>

#include <gtest/gtest.h>

#include <veloce/harness/errors.hpp>
#include <veloce/harness/harness.hpp>
#include <veloce/harness/system_info.hpp>

#include "harness_test_support.hpp"

namespace vh = veloce::harness;
using vh::testing::accepting_calls;
using vh::testing::refusing_calls;
using vh::testing::short_run;

TEST(Realtime, RefusalsAreWarningsAndTheRunGoesOnUnderSchedOther) {
  vh::HarnessOptions o = short_run(vh::ControllerKind::kNone, 200);
  o.priority = 80;
  std::ostringstream warnings;
  const vh::HarnessRun run = vh::run_harness(o, warnings, refusing_calls());
  const vh::RealtimeState& rt = run.report.realtime;
  EXPECT_FALSE(rt.fifo);
  EXPECT_FALSE(rt.mlockall_ok);
  EXPECT_FALSE(rt.realtime());
  EXPECT_TRUE(rt.refused());
  EXPECT_EQ(rt.priority_requested, 80);
  EXPECT_NE(rt.policy, "SCHED_FIFO");
  EXPECT_EQ(rt.warnings.size(), 2u);
  EXPECT_NE(rt.fifo_error.find("errno"), std::string::npos);
  EXPECT_NE(warnings.str().find("warning: SCHED_FIFO priority 80 refused"), std::string::npos) << warnings.str();
  EXPECT_NE(warnings.str().find("warning: mlockall"), std::string::npos) << warnings.str();
  EXPECT_EQ(run.report.loop.executed, 200);
  std::ostringstream json;
  vh::write_json(run.report, json);
  EXPECT_NE(json.str().find("\"sched_fifo\": false"), std::string::npos);
  EXPECT_NE(json.str().find("SCHED_FIFO priority 80 refused"), std::string::npos);
}

TEST(Realtime, RequireRtTurnsARefusalIntoAnError) {
  vh::HarnessOptions o = short_run(vh::ControllerKind::kNone, 200);
  o.priority = 80;
  o.require_rt = true;
  std::ostringstream warnings;
  try {
    vh::run_harness(o, warnings, refusing_calls());
    FAIL() << "no HarnessError";
  } catch (const vh::HarnessError& e) {
    EXPECT_EQ(e.code(), vh::ExitCode::kRealtimeRefused);
    EXPECT_NE(std::string(e.what()).find("--require-rt"), std::string::npos) << e.what();
  }
}

TEST(Realtime, RequireRtIsSatisfiedWhenNothingIsRefused) {
  vh::HarnessOptions o = short_run(vh::ControllerKind::kNone, 100);
  o.priority = 80;
  o.require_rt = true;
  std::ostringstream warnings;
  const vh::HarnessRun run = vh::run_harness(o, warnings, accepting_calls());
  EXPECT_TRUE(run.report.realtime.realtime());
  EXPECT_TRUE(run.report.realtime.warnings.empty());
  EXPECT_TRUE(warnings.str().empty());
}

TEST(Realtime, AnUnusableCpuIsABadArgument) {
  vh::HarnessOptions o = short_run(vh::ControllerKind::kNone, 100);
  o.cpu = 1023;  // passes the parser; no test machine has it
  std::ostringstream warnings;
  try {
    vh::run_harness(o, warnings, vh::SystemCalls::os());
    FAIL() << "no HarnessError";
  } catch (const vh::HarnessError& e) {
    EXPECT_EQ(e.code(), vh::ExitCode::kBadArguments);
    EXPECT_NE(std::string(e.what()).find("--cpu 1023"), std::string::npos) << e.what();
  }
}

TEST(Realtime, SchedOtherAsAskedIsNoRefusal) {
  vh::RealtimeRequest request;
  request.priority = 0;
  request.cpu_dma_latency_us = -1;
  vh::RealtimeState state = vh::prepare_realtime(request, accepting_calls());
  vh::enter_realtime(request, state, accepting_calls());
  EXPECT_FALSE(state.fifo);
  EXPECT_TRUE(state.mlockall_ok);
  EXPECT_FALSE(state.refused());
  EXPECT_TRUE(state.fifo_error.empty());
  EXPECT_FALSE(state.affinity.empty());
  vh::leave_realtime(state, accepting_calls());
}

namespace {
std::string model_of(const char* realtime, const char* debugfs, const char* cmdline, const char* boot_log,
                     const char* uname_v, std::string* source = nullptr) {
  vh::PreemptionSources s;
  s.sys_kernel_realtime = realtime;
  s.debugfs_preempt = debugfs;
  s.kernel_cmdline = cmdline;
  s.boot_log_mode = boot_log;
  s.uname_version = uname_v;
  return vh::preemption_model(s, source);
}
}  // namespace

TEST(SystemInfo, PreemptionModelFromItsSources) {
  const char* dyn = "#1 SMP PREEMPT_DYNAMIC @0";
  EXPECT_EQ(model_of("1\n", "", "", "", dyn), "PREEMPT_RT");
  EXPECT_EQ(model_of("", "", "", "", "#1 SMP PREEMPT_RT Tue"), "PREEMPT_RT");
  std::string source;
  EXPECT_EQ(model_of("", "none voluntary (full) lazy\n", "preempt=none", "none", dyn, &source), "PREEMPT_DYNAMIC (full)");
  EXPECT_NE(source.find("current mode"), std::string::npos);
  EXPECT_EQ(model_of("", "", "quiet preempt=voluntary", "none", dyn, &source), "PREEMPT_DYNAMIC (voluntary)");
  EXPECT_NE(source.find("/proc/cmdline"), std::string::npos);
  EXPECT_EQ(model_of("", "", "quiet", "none\n", dyn, &source), "PREEMPT_DYNAMIC (none)");
  EXPECT_NE(source.find("kernel log"), std::string::npos);
  EXPECT_EQ(model_of("", "", "", "", dyn), "PREEMPT_DYNAMIC (mode unknown)");
  EXPECT_EQ(model_of("", "", "", "", "#1 SMP PREEMPT Thu"), "PREEMPT");
  EXPECT_EQ(model_of("0", "", "", "", "#1 SMP Debian"), "none or voluntary (no PREEMPT in uname -v)");
}

TEST(SystemInfo, ReadsThisMachine) {
  const vh::SystemInfo info = vh::read_system_info();
  EXPECT_EQ(info.sysname, "Linux");
  EXPECT_FALSE(info.release.empty());
  EXPECT_FALSE(info.preemption_model.empty());
  EXPECT_FALSE(info.preemption_source.empty());
  EXPECT_EQ(static_cast<int>(vh::read_steal_ms().size()), info.online_cpus);
  EXPECT_GE(info.online_cpus, 1);
}
