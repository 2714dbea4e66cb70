// The command line: defaults, both value forms, every rejection with its message.

#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <veloce/harness/errors.hpp>
#include <veloce/harness/fault_injection.hpp>
#include <veloce/harness/harness.hpp>
#include <veloce/harness/options.hpp>

namespace vh = veloce::harness;

namespace {

vh::ParseResult parse(std::vector<std::string> args) {
  args.insert(args.begin(), "veloce-rt-harness");
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  return vh::parse_options(static_cast<int>(argv.size()), argv.data());
}

}  // namespace

TEST(Options, DefaultsAreTheTenKilohertzExFastRun) {
  const vh::ParseResult r = parse({});
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_FALSE(r.help);
  EXPECT_EQ(r.options.controller, vh::ControllerKind::kExFast);
  EXPECT_EQ(r.options.period_us, 100);
  EXPECT_EQ(r.options.priority, 80);
  EXPECT_EQ(r.options.cpu, -1);
  EXPECT_EQ(r.options.overrun_policy, vh::OverrunPolicy::kSkip);
  EXPECT_EQ(r.options.total_cycles(), 10000);
  EXPECT_EQ(r.options.histogram_bins, 400);
}

TEST(Options, EveryOptionParsesInBothForms) {
  const vh::ParseResult r =
      parse({"--controller", "pd", "--duration-s=2.5", "--period-us", "200", "--priority=50", "--cpu", "1",
             "--policy-overrun", "catchup", "--ignore-first", "10", "--halt-after-misses=3", "--require-rt",
             "--json", "r.json", "--dump=d.npy", "--inject-nan-at-s", "1.0", "--inject-spike-at-s=0.5",
             "--spike-value", "-0.25", "--inject-overrun-at-cycle", "7", "--overrun-us", "300", "--inject-joint", "2",
             "--payload", "0.4", "--seed", "9", "--histogram-us", "100", "--on-fault", "halt", "--quiet",
             "--cpu-dma-latency", "-1"});
  ASSERT_TRUE(r.ok()) << r.error;
  const vh::HarnessOptions& o = r.options;
  EXPECT_EQ(o.controller, vh::ControllerKind::kPd);
  EXPECT_DOUBLE_EQ(o.duration_s, 2.5);
  EXPECT_EQ(o.period_us, 200);
  EXPECT_EQ(o.total_cycles(), 12500);
  EXPECT_EQ(o.priority, 50);
  EXPECT_EQ(o.cpu, 1);
  EXPECT_EQ(o.overrun_policy, vh::OverrunPolicy::kCatchUp);
  EXPECT_EQ(o.ignore_first, 10);
  EXPECT_EQ(o.halt_after_misses, 3);
  EXPECT_TRUE(o.require_rt);
  EXPECT_EQ(o.json_path, "r.json");
  EXPECT_EQ(o.dump_path, "d.npy");
  EXPECT_EQ(o.cycle_at(o.inject_nan_at_s), 5000);
  EXPECT_EQ(o.cycle_at(o.inject_spike_at_s), 2500);
  EXPECT_DOUBLE_EQ(o.spike_value, -0.25);
  EXPECT_EQ(o.inject_overrun_at_cycle, 7);
  EXPECT_DOUBLE_EQ(o.overrun_us, 300.0);
  EXPECT_EQ(o.inject_joint, 2);
  EXPECT_DOUBLE_EQ(o.payload_kg, 0.4);
  EXPECT_EQ(o.seed, 9u);
  EXPECT_EQ(o.histogram_bins, 100);
  EXPECT_EQ(o.on_fault, vh::FaultReaction::kHalt);
  EXPECT_TRUE(o.quiet);
  EXPECT_EQ(o.cpu_dma_latency_us, -1);
}

TEST(Options, TheNloptControllersTakeAnAlgorithm) {
  const vh::ParseResult r = parse({"--controller", "classical", "--algorithm", "LD_LBFGS"});
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.options.controller, vh::ControllerKind::kClassical);
  EXPECT_EQ(r.options.algorithm, "LD_LBFGS");
  EXPECT_EQ(parse({"--controller", "nlopt"}).options.algorithm, "LD_SLSQP");
  const vh::ParseResult bad = parse({"--controller", "nlopt", "--algorithm", "LD_FOO"});
  EXPECT_FALSE(bad.ok());
  EXPECT_NE(bad.error.find("algorithm"), std::string::npos) << bad.error;
}

TEST(Options, PdFeedforwardIsAController) {
  const vh::ParseResult r = parse({"--controller", "pd_ff"});
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.options.controller, vh::ControllerKind::kPdFeedforward);
  EXPECT_STREQ(vh::to_string(r.options.controller), "pd_ff");
}

TEST(Options, CyclesReplaceTheDuration) {
  const vh::ParseResult r = parse({"--cycles", "1234", "--controller", "none", "--priority", "0"});
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.options.total_cycles(), 1234);
  EXPECT_EQ(r.options.controller, vh::ControllerKind::kNone);
}

TEST(Options, HelpIsNotAnError) {
  const vh::ParseResult r = parse({"--help"});
  EXPECT_TRUE(r.ok());
  EXPECT_TRUE(r.help);
  EXPECT_NE(vh::usage().find("--controller"), std::string::npos);
  EXPECT_NE(vh::usage().find("--inject-overrun-at-cycle"), std::string::npos);
}

struct BadCase {
  std::vector<std::string> args;
  std::string message;  // a substring the error must contain
};

class BadArguments : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadArguments, AreRejectedWithAMessageNamingTheProblem) {
  const vh::ParseResult r = parse(GetParam().args);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error.find(GetParam().message), std::string::npos) << "error: " << r.error;
}

INSTANTIATE_TEST_SUITE_P(
    Options, BadArguments,
    ::testing::Values(BadCase{{"--bogus"}, "unknown option --bogus"}, BadCase{{"stray"}, "unexpected argument 'stray'"},
                      BadCase{{"--"}, "unexpected argument"}, BadCase{{"--period-us"}, "--period-us needs a value"},
                      BadCase{{"--period-us", "abc"}, "--period-us: expected"},
                      BadCase{{"--period-us", "0"}, "--period-us must lie in"},
                      BadCase{{"--period-us", "12.5"}, "--period-us: expected"},
                      BadCase{{"--duration-s", "-1"}, "--duration-s must be positive"},
                      BadCase{{"--duration-s", "nan"}, "--duration-s: expected"},
                      BadCase{{"--duration-s", "1e-9"}, "shorter than one period"},
                      BadCase{{"--duration-s", "1e9"}, "fit in locked memory"},
                      BadCase{{"--controller", "mpc"}, "one of none, pd, pd_ff, exfast"},
                      BadCase{{"--priority", "100"}, "--priority must lie in [0, 99]"},
                      BadCase{{"--priority", "-1"}, "--priority must lie in [0, 99]"},
                      BadCase{{"--cycles", "0"}, "--cycles must be positive"},
                      BadCase{{"--cycles", "1e3"}, "--cycles: expected"},
                      BadCase{{"--duration-s", "1", "--cycles", "5"}, "not both"},
                      BadCase{{"--policy-overrun", "drop"}, "skip or catchup"},
                      BadCase{{"--on-fault", "ignore"}, "continue or halt"},
                      BadCase{{"--ignore-first", "10000"}, "--ignore-first must lie in"},
                      BadCase{{"--halt-after-misses", "-2"}, "--halt-after-misses must be >= 0"},
                      BadCase{{"--dump", "x.txt"}, ".csv or .npy"}, BadCase{{"--json="}, "--json: expected"},
                      BadCase{{"--require-rt", "--priority", "0"}, "--require-rt needs a SCHED_FIFO priority"},
                      BadCase{{"--inject-nan-at-s", "5"}, "past the end of the run"},
                      BadCase{{"--inject-nan-at-s", "-1"}, "--inject-nan-at-s: expected"},
                      BadCase{{"--controller", "none", "--inject-nan-at-s", "0.1"}, "need a controller"},
                      BadCase{{"--spike-value", "1"}, "needs --inject-spike-at-s"},
                      BadCase{{"--overrun-us", "5"}, "needs --inject-overrun-at-cycle"},
                      BadCase{{"--inject-overrun-at-cycle", "10000"}, "past the last cycle"},
                      BadCase{{"--inject-overrun-at-cycle", "3", "--overrun-us", "0"}, "--overrun-us must lie in"},
                      BadCase{{"--inject-joint", "4"}, "--inject-joint must lie in [0, 3]"},
                      BadCase{{"--quiet=1"}, "--quiet takes no value"}, BadCase{{"--cpu", "-5"}, "--cpu: expected a CPU number >= 0, got '-5'"},
                      BadCase{{"--cpu", "4096"}, "--cpu must be"}, BadCase{{"--seed", "-1"}, "--seed: expected"},
                      BadCase{{"--payload", "-1"}, "--payload must lie in"},
                      BadCase{{"--histogram-us", "0"}, "--histogram-us must lie in"},
                      BadCase{{"--cpu-dma-latency", "-7"}, "--cpu-dma-latency must lie in"}));

TEST(HarnessMain, BadArgumentsExitTwoWithAMessageAndRunNothing) {
  const char* argv[] = {"veloce-rt-harness", "--period-us", "-3"};
  std::ostringstream out, err;
  EXPECT_EQ(vh::harness_main(3, argv, out, err), static_cast<int>(vh::ExitCode::kBadArguments));
  EXPECT_NE(err.str().find("error: --period-us must lie in"), std::string::npos) << err.str();
  EXPECT_TRUE(out.str().empty());
}

TEST(HarnessMain, HelpExitsZero) {
  const char* argv[] = {"veloce-rt-harness", "--help"};
  std::ostringstream out, err;
  EXPECT_EQ(vh::harness_main(2, argv, out, err), 0);
  EXPECT_NE(out.str().find("usage: veloce-rt-harness"), std::string::npos);
}

TEST(HarnessMain, AnUnwritableReportIsAnErrorBeforeTheRun) {
  const char* argv[] = {"veloce-rt-harness", "--priority", "0", "--cycles", "10", "--json", "/nonexistent-dir/r.json"};
  std::ostringstream out, err;
  EXPECT_EQ(vh::harness_main(7, argv, out, err), static_cast<int>(vh::ExitCode::kRuntimeError));
  EXPECT_NE(err.str().find("cannot write"), std::string::npos) << err.str();
}

TEST(FaultInjection, TheSeedPicksAJointDeterministically) {
  bool seen[4] = {false, false, false, false};
  for (std::uint64_t seed = 0; seed < 64; ++seed) {
    const int joint = vh::joint_from_seed(seed);
    ASSERT_GE(joint, 0);
    ASSERT_LE(joint, 3);
    EXPECT_EQ(joint, vh::joint_from_seed(seed));
    seen[joint] = true;
  }
  EXPECT_TRUE(seen[0] && seen[1] && seen[2] && seen[3]);
}
