#pragma once
//! The command line of veloce-rt-harness: every option, its default, and the parser that
//! rejects anything it does not understand with a message naming the option.

#include <cstdint>
#include <string>
#include <vector>

#include <veloce/settings/controller_kinds.hpp>

namespace veloce::harness {

//! Which controller the loop runs: the one registry of kinds (veloce/settings/controller_kinds.hpp),
//! which the Python CLI reads too.
using settings::ControllerKind;
using settings::ControllerKindInfo;
using settings::controller_kind_list;
using settings::controller_kinds;
using settings::find_controller_kind;

//! What the loop does when a cycle ends after the next release time.
enum class OverrunPolicy {
  kSkip,     //!< drop the periods already past and wait for the next release on the grid
  kCatchUp,  //!< keep every release: run the late cycles back to back until on time again
};

//! What the loop does when the controller reports kFault.
enum class FaultReaction {
  kContinue,  //!< keep running: the controller holds its safe torque off (zero) until reset
  kHalt,      //!< stop the loop after the faulted cycle (an emergency stop)
};

const char* to_string(ControllerKind kind) noexcept;

const char* to_string(OverrunPolicy policy) noexcept;
const char* to_string(FaultReaction reaction) noexcept;

constexpr long kMaxCycles = 36'000'000;  //!< 1 h at 10 kHz; 72 B per record: 2.6 GB locked

//! Every option of the harness. Times are in the unit their name carries.
struct HarnessOptions {
  ControllerKind controller = ControllerKind::kExFast;  //!< --controller KIND[:SETTINGS]: the class
  std::string controller_kind = "exfast";  //!< the kind as named (canonical): exfast, pd_observer, ...
  bool controller_given = false;  //!< --controller was given (else a --config's [controller] kind is taken)
  std::string controller_settings;  //!< --controller's SETTINGS, "name=value,..." (veloce/settings/spec.hpp)
  std::string config_path;    //!< --config: a TOML file ([controller], [plant], or a tuned file)
  std::string algorithm = "LD_SLSQP";  //!< --algorithm: NLopt algorithm of nlopt and classical
  bool algorithm_given = false;  //!< --algorithm was given (it then overrides the config's)
  int horizon = 1;            //!< --horizon: N_p of exfast and nlopt (Table II: 1)
  bool horizon_given = false;  //!< --horizon was given (it then overrides the config's)
  //! --time-budget-us: exfast solver budget per step [µs]; 0: none. Read only when given: without
  //! it the budget is the config's or spec's, else 40 % of the period (time_budget.hpp)
  double time_budget_us = 0.0;
  bool time_budget_given = false;  //!< --time-budget-us was given (an explicit 0 turns the budget off)
  double duration_s = 1.0;    //!< --duration-s; ignored when cycles > 0
  long cycles = 0;            //!< --cycles; 0: duration_s / period
  int period_us = 100;        //!< --period-us: T_e [µs]
  int priority = 80;          //!< --priority: SCHED_FIFO priority; 0 runs under SCHED_OTHER
  int cpu = -1;               //!< --cpu: pin the loop to this CPU; -1: no affinity
  OverrunPolicy overrun_policy = OverrunPolicy::kSkip;  //!< --policy-overrun
  long ignore_first = 0;      //!< --ignore-first: warm-up cycles left out of the statistics
  long halt_after_misses = 0; //!< --halt-after-misses: consecutive misses that stop the loop; 0: never
  FaultReaction on_fault = FaultReaction::kContinue;  //!< --on-fault
  bool require_rt = false;    //!< --require-rt: a refused SCHED_FIFO or mlockall is an error
  int cpu_dma_latency_us = 0; //!< --cpu-dma-latency: PM QoS limit held during the run [µs]; -1: none
  std::string json_path;      //!< --json: write the report here
  std::string dump_path;      //!< --dump: per-cycle records, .csv or .npy
  double inject_nan_at_s = -1.0;    //!< --inject-nan-at-s: NaN in one measured angle at this time; < 0: off
  double inject_spike_at_s = -1.0;  //!< --inject-spike-at-s: add spike_value to one measured angle; < 0: off
  double spike_value = 0.5;         //!< --spike-value [rad]
  long inject_overrun_at_cycle = -1;  //!< --inject-overrun-at-cycle: busy wait in that cycle; < 0: off
  double overrun_us = 500.0;        //!< --overrun-us: length of the injected busy wait [µs]
  int inject_joint = -1;      //!< --inject-joint: the joint the NaN/spike hits; -1: chosen by the seed
  double payload_kg = 0.0;    //!< --payload: extra plate mass the controller does not know [kg]
  bool payload_given = false;  //!< --payload was given (it then overrides the config's)
  //! --time-scaling: the time-scaling governor between the reference and the controller
  //! (veloce/time_scaling.hpp); a --config's [time_scaling] table turns it on too and sets its
  //! settings. The run then covers the reference's duration in path time and lasts longer by the
  //! time the governor loses, up to max_time_factor times the cycles (docs/harness.md)
  bool time_scaling = false;
  std::uint64_t seed = 1;     //!< --seed: picks the injected joint when --inject-joint is not given
  int histogram_bins = 400;   //!< --histogram-us: 1 µs latency bins, as cyclictest -h
  bool quiet = false;         //!< --quiet: no human summary on stdout
  bool dry_run = false;       //!< --dry-run: build the controller and plant, print their settings, run nothing

  //! Control periods the loop runs: cycles, or duration_s / period rounded.
  long total_cycles() const noexcept;
  //! The cycle a time [s] falls in (for the injections).
  long cycle_at(double t_s) const noexcept;
  //! Empty when the options are consistent, otherwise a message naming the option.
  std::string validation_error() const;
};

//! Outcome of parsing a command line.
struct ParseResult {
  HarnessOptions options;
  bool help = false;   //!< --help was given: print usage() and exit 0
  std::string error;   //!< non-empty: the command line is bad (message names the option)
  bool ok() const noexcept { return error.empty(); }
};

//! Parses argv[1..argc-1]: "--name value" or "--name=value"; flags take no value.
ParseResult parse_options(int argc, const char* const* argv);

//! The --help text.
std::string usage();

}  // namespace veloce::harness
