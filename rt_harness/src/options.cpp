#include <veloce/harness/options.hpp>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <iomanip>
#include <sstream>
#include <vector>

#include <veloce/nlopt_solver.hpp>

#include <veloce/harness/atomic_file.hpp>
#include <veloce/harness/dump.hpp>

namespace veloce::harness {

const char* to_string(ControllerKind kind) noexcept {
  switch (kind) {
    case ControllerKind::kNone:
      return "none";
    case ControllerKind::kPd:
      return "pd";
    case ControllerKind::kExFast:
      return "exfast";
    case ControllerKind::kNlopt:
      return "nlopt";
    case ControllerKind::kClassical:
      return "classical";
    case ControllerKind::kPdFeedforward:
      return "pd_ff";
  }
  return "unknown";
}

const char* to_string(OverrunPolicy policy) noexcept {
  return policy == OverrunPolicy::kSkip ? "skip" : "catchup";
}

const char* to_string(FaultReaction reaction) noexcept {
  return reaction == FaultReaction::kContinue ? "continue" : "halt";
}

long HarnessOptions::total_cycles() const noexcept {
  if (cycles > 0) return cycles;
  if (!(duration_s > 0.0) || period_us <= 0) return 0;
  const double n = std::round(duration_s * 1e6 / period_us);
  return n > static_cast<double>(kMaxCycles) + 1 ? kMaxCycles + 1 : static_cast<long>(n);
}

long HarnessOptions::cycle_at(double t_s) const noexcept {
  if (!(t_s >= 0.0) || period_us <= 0) return -1;
  return static_cast<long>(std::floor(t_s * 1e6 / period_us + 1e-9));
}

std::string HarnessOptions::validation_error() const {
  std::ostringstream msg;
  const long n = total_cycles();
  if (period_us < 10 || period_us > 1'000'000) {
    msg << "--period-us must lie in [10, 1000000], got " << period_us;
  } else if (cycles < 0) {
    msg << "--cycles must be positive, got " << cycles;
  } else if (cycles == 0 && !(std::isfinite(duration_s) && duration_s > 0.0)) {
    msg << "--duration-s must be positive and finite, got " << duration_s;
  } else if (n < 1) {
    msg << "--duration-s " << duration_s << " is shorter than one period of " << period_us << " us";
  } else if (n > kMaxCycles) {
    // total_cycles() saturates at kMaxCycles + 1; the message gives the true count.
    const double wanted = cycles > 0 ? static_cast<double>(cycles) : std::round(duration_s * 1e6 / period_us);
    msg << "the run would take " << std::fixed << std::setprecision(0) << wanted << " cycles; at most " << kMaxCycles
        << " fit in locked memory";
  } else if (priority < 0 || priority > 99) {
    msg << "--priority must lie in [0, 99] (0: SCHED_OTHER), got " << priority;
  } else if (require_rt && priority == 0) {
    msg << "--require-rt needs a SCHED_FIFO priority in [1, 99], got --priority 0";
  } else if (cpu < -1 || cpu >= 1024) {
    msg << "--cpu must be a CPU number in [0, 1023], got " << cpu;
  } else if (cpu_dma_latency_us < -1 || cpu_dma_latency_us > 1'000'000) {
    msg << "--cpu-dma-latency must lie in [0, 1000000] us or be -1 (none), got " << cpu_dma_latency_us;
  } else if (ignore_first < 0 || ignore_first >= n) {
    msg << "--ignore-first must lie in [0, cycles) = [0, " << n << "), got " << ignore_first;
  } else if (halt_after_misses < 0) {
    msg << "--halt-after-misses must be >= 0 (0: never), got " << halt_after_misses;
  } else if (!(std::isfinite(payload_kg) && payload_kg >= 0.0 && payload_kg <= 100.0)) {
    msg << "--payload must lie in [0, 100] kg, got " << payload_kg;
  } else if (histogram_bins < 1 || histogram_bins > 1'000'000) {
    msg << "--histogram-us must lie in [1, 1000000], got " << histogram_bins;
  } else if (inject_joint < -1 || inject_joint > 3) {
    msg << "--inject-joint must lie in [0, 3], got " << inject_joint;
  } else if (!std::isfinite(spike_value)) {
    msg << "--spike-value must be finite, got " << spike_value;
  } else if (!(std::isfinite(overrun_us) && overrun_us > 0.0 && overrun_us <= 1e6)) {
    msg << "--overrun-us must lie in (0, 1000000], got " << overrun_us;
  } else if (inject_overrun_at_cycle >= n) {
    msg << "--inject-overrun-at-cycle " << inject_overrun_at_cycle << " is past the last cycle " << n - 1;
  } else if (inject_nan_at_s >= 0.0 && cycle_at(inject_nan_at_s) >= n) {
    msg << "--inject-nan-at-s " << inject_nan_at_s << " is past the end of the run";
  } else if (inject_spike_at_s >= 0.0 && cycle_at(inject_spike_at_s) >= n) {
    msg << "--inject-spike-at-s " << inject_spike_at_s << " is past the end of the run";
  } else if (controller == ControllerKind::kNone && time_scaling) {
    msg << "--time-scaling governs the reference a controller tracks on the plant: it needs a controller "
           "(--controller pd, exfast, nlopt, classical or pd_ff), the baseline has neither";
  } else if (controller == ControllerKind::kNone && (inject_nan_at_s >= 0.0 || inject_spike_at_s >= 0.0)) {
    msg << "--inject-nan-at-s and --inject-spike-at-s corrupt a measurement: they need a controller "
           "(--controller pd, exfast, nlopt, classical or pd_ff), the baseline reads none";
  } else if (!dump_path.empty()) {
    DumpFormat format;
    if (!dump_format_for(dump_path, format)) {
      msg << "--dump must name a .csv or .npy file, got " << dump_path;
    } else if (same_output_file(json_path, dump_path)) {
      // The second output would overwrite the first (the report replaced by the dump).
      msg << "--json and --dump name the same file (" << dump_path << "); give two paths";
    }
  }
  return msg.str();
}

namespace {

bool parse_long(const std::string& text, long& out) {
  if (text.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (errno != 0 || end == text.c_str() || *end != '\0') return false;
  out = v;
  return true;
}

bool parse_int(const std::string& text, int& out) {
  long v = 0;
  if (!parse_long(text, v) || v < -2'000'000'000L || v > 2'000'000'000L) return false;
  out = static_cast<int>(v);
  return true;
}

bool parse_double(const std::string& text, double& out) {
  if (text.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (errno == ERANGE || end == text.c_str() || *end != '\0' || !std::isfinite(v)) return false;
  out = v;
  return true;
}

struct Spec {
  const char* name;
  bool takes_value;
  std::string expected;  // what the value must be, for the message
  std::function<bool(const std::string&, HarnessOptions&)> apply;  // false: bad value
};

std::vector<Spec> specs() {
  auto as_long = [](long HarnessOptions::*field) {
    return [field](const std::string& v, HarnessOptions& o) { return parse_long(v, o.*field); };
  };
  auto as_int = [](int HarnessOptions::*field) {
    return [field](const std::string& v, HarnessOptions& o) { return parse_int(v, o.*field); };
  };
  // -1 is the internal "none" of these fields, never a value to type: a negative is refused.
  auto as_non_negative_int = [](int HarnessOptions::*field) {
    return [field](const std::string& v, HarnessOptions& o) { return parse_int(v, o.*field) && o.*field >= 0; };
  };
  auto as_double = [](double HarnessOptions::*field) {
    return [field](const std::string& v, HarnessOptions& o) { return parse_double(v, o.*field); };
  };
  auto flag = [](bool HarnessOptions::*field) {
    return [field](const std::string&, HarnessOptions& o) { return (o.*field = true); };
  };
  return {
      {"controller", true, "one of " + controller_kind_list() + ", as KIND or KIND:name=value,...",
       [](const std::string& v, HarnessOptions& o) {
         const std::size_t colon = v.find(':');
         const ControllerKindInfo* info = find_controller_kind(v.substr(0, colon));
         if (info == nullptr) return false;
         o.controller = info->kind;
         o.controller_kind = info->name;
         o.controller_given = true;
         o.controller_settings = colon == std::string::npos ? "" : v.substr(colon + 1);
         return true;
       }},
      {"config", true, "a TOML file",
       [](const std::string& v, HarnessOptions& o) { return !(o.config_path = v).empty(); }},
      {"algorithm", true, "an NLopt algorithm name",
       [](const std::string& v, HarnessOptions& o) {
         const std::vector<std::string>& names = nlopt_algorithm_names();
         if (std::find(names.begin(), names.end(), v) == names.end()) return false;
         o.algorithm = v;
         o.algorithm_given = true;
         return true;
       }},
      // Their ranges are the settings' own (checked where the controller is built).
      {"horizon", true, "a whole number",
       [](const std::string& v, HarnessOptions& o) {
         o.horizon_given = true;
         return parse_int(v, o.horizon);
       }},
      {"time-budget-us", true, "a number of microseconds",
       [](const std::string& v, HarnessOptions& o) {
         o.time_budget_given = true;
         return parse_double(v, o.time_budget_us);
       }},
      {"duration-s", true, "a number of seconds", as_double(&HarnessOptions::duration_s)},
      {"cycles", true, "a whole number", as_long(&HarnessOptions::cycles)},
      {"period-us", true, "a whole number of microseconds", as_int(&HarnessOptions::period_us)},
      {"priority", true, "a whole number", as_int(&HarnessOptions::priority)},
      {"cpu", true, "a CPU number >= 0", as_non_negative_int(&HarnessOptions::cpu)},
      {"cpu-dma-latency", true, "a whole number of microseconds, or -1", as_int(&HarnessOptions::cpu_dma_latency_us)},
      {"policy-overrun", true, "skip or catchup",
       [](const std::string& v, HarnessOptions& o) {
         if (v == "skip") o.overrun_policy = OverrunPolicy::kSkip;
         else if (v == "catchup") o.overrun_policy = OverrunPolicy::kCatchUp;
         else return false;
         return true;
       }},
      {"ignore-first", true, "a whole number", as_long(&HarnessOptions::ignore_first)},
      {"halt-after-misses", true, "a whole number", as_long(&HarnessOptions::halt_after_misses)},
      {"on-fault", true, "continue or halt",
       [](const std::string& v, HarnessOptions& o) {
         if (v == "continue") o.on_fault = FaultReaction::kContinue;
         else if (v == "halt") o.on_fault = FaultReaction::kHalt;
         else return false;
         return true;
       }},
      {"require-rt", false, "", flag(&HarnessOptions::require_rt)},
      {"json", true, "a file name",
       [](const std::string& v, HarnessOptions& o) { return !(o.json_path = v).empty(); }},
      {"dump", true, "a file name ending in .csv or .npy",
       [](const std::string& v, HarnessOptions& o) { return !(o.dump_path = v).empty(); }},
      {"inject-nan-at-s", true, "a time >= 0 in seconds",
       [](const std::string& v, HarnessOptions& o) { return parse_double(v, o.inject_nan_at_s) && o.inject_nan_at_s >= 0; }},
      {"inject-spike-at-s", true, "a time >= 0 in seconds",
       [](const std::string& v, HarnessOptions& o) { return parse_double(v, o.inject_spike_at_s) && o.inject_spike_at_s >= 0; }},
      {"spike-value", true, "a number of radians", as_double(&HarnessOptions::spike_value)},
      {"inject-overrun-at-cycle", true, "a cycle number >= 0",
       [](const std::string& v, HarnessOptions& o) {
         return parse_long(v, o.inject_overrun_at_cycle) && o.inject_overrun_at_cycle >= 0;
       }},
      {"overrun-us", true, "a number of microseconds", as_double(&HarnessOptions::overrun_us)},
      {"inject-joint", true, "a joint number 0..3", as_non_negative_int(&HarnessOptions::inject_joint)},
      {"payload", true, "a mass in kg",
       [](const std::string& v, HarnessOptions& o) { return (o.payload_given = true) && parse_double(v, o.payload_kg); }},
      {"seed", true, "a whole number >= 0",
       [](const std::string& v, HarnessOptions& o) {
         long s = 0;
         if (!parse_long(v, s) || s < 0) return false;
         o.seed = static_cast<std::uint64_t>(s);
         return true;
       }},
      {"histogram-us", true, "a whole number of 1 us bins", as_int(&HarnessOptions::histogram_bins)},
      {"time-scaling", false, "", flag(&HarnessOptions::time_scaling)},
      {"quiet", false, "", flag(&HarnessOptions::quiet)},
      {"dry-run", false, "", flag(&HarnessOptions::dry_run)},
  };
}

}  // namespace

ParseResult parse_options(int argc, const char* const* argv) {
  ParseResult result;
  const std::vector<Spec> table = specs();
  bool duration_given = false, cycles_given = false, spike_value_given = false, overrun_us_given = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i] ? argv[i] : "";
    if (arg == "--help" || arg == "-h") {
      result.help = true;
      continue;
    }
    if (arg.rfind("--", 0) != 0 || arg.size() == 2) {
      result.error = "unexpected argument '" + arg + "' (options start with --; see --help)";
      return result;
    }
    const std::size_t eq = arg.find('=');
    const std::string name = arg.substr(2, eq == std::string::npos ? std::string::npos : eq - 2);
    const Spec* spec = nullptr;
    for (const Spec& s : table) {
      if (name == s.name) spec = &s;
    }
    if (spec == nullptr) {
      result.error = "unknown option --" + name + " (see --help)";
      return result;
    }
    std::string value;
    if (spec->takes_value) {
      if (eq != std::string::npos) {
        value = arg.substr(eq + 1);
      } else if (i + 1 < argc && argv[i + 1] != nullptr) {
        value = argv[++i];
      } else {
        result.error = "--" + name + " needs a value: " + spec->expected;
        return result;
      }
    } else if (eq != std::string::npos) {
      result.error = "--" + name + " takes no value";
      return result;
    }
    if (!spec->apply(value, result.options)) {
      result.error = "--" + name + ": expected " + spec->expected + ", got '" + value + "'";
      return result;
    }
    duration_given |= name == "duration-s";
    cycles_given |= name == "cycles";
    spike_value_given |= name == "spike-value";
    overrun_us_given |= name == "overrun-us";
  }
  if (result.help) return result;
  const HarnessOptions& o = result.options;
  if (duration_given && cycles_given) {
    result.error = "give --duration-s or --cycles, not both";
  } else if (cycles_given && o.cycles < 1) {
    result.error = "--cycles must be positive, got " + std::to_string(o.cycles);
  } else if (spike_value_given && o.inject_spike_at_s < 0.0) {
    result.error = "--spike-value needs --inject-spike-at-s";
  } else if (overrun_us_given && o.inject_overrun_at_cycle < 0) {
    result.error = "--overrun-us needs --inject-overrun-at-cycle";
  } else {
    result.error = o.validation_error();
  }
  return result;
}

namespace {

// "KIND: none (...), pd (...), ...", wrapped to the help's column.
std::string kind_help() {
  std::string text = "KIND:";
  for (const ControllerKindInfo& info : controller_kinds()) {
    text += std::string(" ") + info.name + " (" + info.description + "),";
  }
  text.back() = '.';
  std::string out, line;
  std::istringstream words(text);
  std::string word;
  const std::string indent(32, ' ');
  while (words >> word) {
    if (!line.empty() && line.size() + 1 + word.size() > 62) {
      out += indent + line + "\n";
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
  }
  if (!line.empty()) out += indent + line + "\n";
  return out;
}

}  // namespace

std::string usage() {
  return R"(usage: veloce-rt-harness [options]

Runs a controller against the VELOCE plant simulator in a periodic real-time loop
(SCHED_FIFO, mlockall, clock_nanosleep on CLOCK_MONOTONIC) and reports wake-up latency,
execution time (TET), jitter and deadline misses, like cyclictest and a TET monitor.

loop
  --controller KIND[:NAME=VALUE,...]
                                controller (default exfast), with settings in the spec language
                                of the Python CLI, e.g. exfast:horizon=5,delta_max=0.02 (flat
                                keywords or C++ paths such as solver.diagonal_scaling=false).
)" + kind_help() + R"(  --config FILE.toml            settings from a TOML file in the layout of veloce-rt's
                                experiment files ([controller] with kind and settings, [plant])
                                or of its tuned file ([KIND.settings], e.g. the package's
                                tuned.toml with --controller exfast); --controller's settings,
                                --horizon, --time-budget-us and --payload go on top
  --algorithm NAME              the setting algorithm (nlopt, classical), as KIND:algorithm=NAME
  --horizon N                   the setting horizon N_p (exfast, nlopt, classical; Table II: 1),
                                as KIND:horizon=N
  --time-budget-us U            the setting time_budget_us (exfast): the solver's budget per
                                step; the step then returns its best iterate with status
                                time_limit (default: 40 % of --period-us, unless the config or
                                the spec sets time_budget_us; 0: none). These three are
                                refused by a kind without the setting
  --duration-s T                run time [s] (default 1)
  --cycles N                    run N periods instead of --duration-s
  --period-us P                 control period [us] (default 100: 10 kHz)
  --priority P                  SCHED_FIFO priority 1..99 (default 80); 0: SCHED_OTHER
  --cpu N                       pin the loop to CPU N
  --cpu-dma-latency US          hold this PM QoS wake-up limit on /dev/cpu_dma_latency during
                                the run, as cyclictest does (default 0; -1: leave it alone)
  --policy-overrun skip|catchup after an overrun, drop the periods already past (skip,
                                default) or run the late cycles back to back (catchup)
  --ignore-first N              leave the first N cycles out of the statistics (default 0)
  --halt-after-misses M         stop after M consecutive deadline misses (default 0: never)
  --on-fault continue|halt      on a controller fault, keep running with its safe torque off
                                (default) or stop the loop
  --require-rt                  a refused SCHED_FIFO or mlockall is an error (exit 3)
                                instead of a warning and a run under SCHED_OTHER
  --payload KG                  extra plate mass the controller does not know (default 0)
  --time-scaling                the time-scaling governor: a reference that asks more torque
                                than the controller's torque_limit (with a margin) keeps its
                                path and slows down instead of tripping; the run lasts until
                                the path is covered, up to max_time_factor (default 4) times
                                the cycles. Its settings: the --config's [time_scaling] table
                                (which turns it on too)

fault injection
  --inject-nan-at-s T           one measured joint angle is NaN in the cycle at time T
  --inject-spike-at-s T         --spike-value V [rad] (default 0.5) is added to it instead
  --inject-overrun-at-cycle C   the controller step of cycle C busy-waits --overrun-us U
                                [us] (default 500)
  --inject-joint J              the joint that NaN or spike hits (default: from --seed)
  --seed S                      picks that joint (default 1)

output
  --json PATH                   write the JSON report to PATH
  --dump PATH                   write every cycle to PATH (.csv or .npy)
  --histogram-us H              latency histogram bins of 1 us (default 400, as cyclictest -h 400)
  --quiet                       no summary on stdout
  --dry-run                     build the controller and the plant from the options, print
                                their settings as JSON (the report's controller and plant
                                objects) and exit without running the loop
  --help                        this text

exit status: 0 done, 1 runtime error, 2 bad arguments, 3 real time refused under
--require-rt, 4 the loop was halted (--halt-after-misses, --on-fault halt), 5 the drives
tripped on the following error ([plant] following_error_limit; realistic: 3 deg).
)";
}

}  // namespace veloce::harness
