#pragma once
//! The report of a run: the JSON document (schema in docs/harness.md) and the human summary.

#include <limits>
#include <ostream>
#include <string>
#include <vector>

#include <veloce/time_scaling.hpp>

#include <veloce/harness/fault_injection.hpp>
#include <veloce/harness/loop.hpp>
#include <veloce/harness/options.hpp>
#include <veloce/harness/realtime.hpp>
#include <veloce/harness/statistics.hpp>
#include <veloce/harness/system_info.hpp>
#include <veloce/harness/time_budget.hpp>

namespace veloce::harness {

constexpr const char* kReportSchema = "veloce-rt-harness/1";  //!< "schema" of the JSON report

//! The time-scaling governor of a run, as built (its figures are LoopResult::time_scaling).
struct TimeScalingReport {
  bool enabled = false;          //!< --time-scaling or the config's [time_scaling]
  TimeScalingSettings settings;  //!< as used
  std::string torque_limit_source;  //!< "controller", "--config FILE" or "default" (RunSetup)
  long path_cycles = 0;          //!< the cycles of path time the run covers (--cycles / --duration-s)
  long max_cycles = 0;           //!< the cap: max_time_factor times path_cycles
  //! The whole reference's own duration [s]: the harness's scenario lasts at least 13 s, and
  //! TimeScaling's planned and time-optimal durations are over all of it
  double reference_duration_s = 0.0;
  bool feasible = true;          //!< TimeScaling::feasible()
  double hold_at_s = std::numeric_limits<double>::infinity();  //!< TimeScaling::hold_at()
};

//! Everything a run produced.
struct Report {
  std::string version;            //!< veloce-rt's version (VELOCE_VERSION_STRING)
  std::string command_line;       //!< argv joined by spaces
  HarnessOptions options;
  SystemInfo system;
  RealtimeState realtime;
  std::string controller_name;
  std::string controller_kind;                  //!< as --controller named it (pd_observer, ...)
  std::string controller_settings_json = "{}";  //!< a JSON object
  std::string controller_model_json = "null";   //!< the model's parameters (Params), or null (pd, none)
  std::string plant_json = "null";              //!< {model, options, true_params}, or null (baseline)
  TimeBudget time_budget;                       //!< the solver's budget and its source (time_budget.hpp)
  TimeScalingReport time_scaling;               //!< the governor as built; its figures in loop.time_scaling
  std::string reference;                        //!< what the controller tracks
  FaultPlan faults;
  LoopResult loop;
  LoopStatistics stats;
  std::vector<double> steal_ms;  //!< hypervisor steal time per CPU during the loop [ms]

  //! The harness's reaction to faults and overruns, one sentence each, for the report.
  std::string reaction() const;
};

//! The JSON document.
void write_json(const Report& report, std::ostream& out);

//! {"controller": {name, kind, settings, model}, "plant": ..., "time_scaling": ...}: the
//! settings objects of the report, printed by --dry-run.
void write_settings_json(const Report& report, std::ostream& out);

//! A cyclictest-like human summary.
void write_summary(const Report& report, std::ostream& out);

}  // namespace veloce::harness
