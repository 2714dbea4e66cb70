#include <veloce/harness/harness.hpp>

#include <cmath>
#include <fstream>
#include <iomanip>
#include <memory>
#include <optional>
#include <sstream>

#include <veloce/error.hpp>
#include <veloce/model.hpp>
#include <veloce/plant.hpp>
#include <veloce/time_scaling.hpp>

#include <veloce/harness/atomic_file.hpp>
#include <veloce/harness/controllers.hpp>
#include <veloce/harness/dump.hpp>
#include <veloce/harness/errors.hpp>
#include <veloce/harness/json_writer.hpp>
#include <veloce/harness/loop.hpp>
#include <veloce/harness/scenario.hpp>
#include <veloce/harness/statistics.hpp>
#include <veloce/harness/system_info.hpp>

#ifndef VELOCE_VERSION_STRING
#define VELOCE_VERSION_STRING "unknown"
#endif

namespace veloce::harness {

namespace {

FaultPlan fault_plan(const HarnessOptions& o) {
  FaultPlan f;
  f.joint = o.inject_joint >= 0 ? o.inject_joint : joint_from_seed(o.seed);
  if (o.inject_nan_at_s >= 0.0) f.nan_cycle = o.cycle_at(o.inject_nan_at_s);
  if (o.inject_spike_at_s >= 0.0) {
    f.spike_cycle = o.cycle_at(o.inject_spike_at_s);
    f.spike_value = o.spike_value;
  }
  if (o.inject_overrun_at_cycle >= 0) {
    f.overrun_cycle = o.inject_overrun_at_cycle;
    f.overrun_ns = static_cast<std::int64_t>(std::llround(o.overrun_us * 1e3));
  }
  return f;
}

void refuse_if_required(const HarnessOptions& o, RealtimeState& state, const SystemCalls& calls) {
  if (!o.require_rt || !state.refused()) return;
  leave_realtime(state, calls);
  std::string why;
  for (const std::string& warning : state.warnings) why += "\n  " + warning;
  throw HarnessError(ExitCode::kRealtimeRefused, "--require-rt: real-time setup refused:" + why);
}

}  // namespace

HarnessRun run_harness(const HarnessOptions& options, std::ostream& warnings, const SystemCalls& calls,
                       const std::string& command_line) {
  const std::string invalid = options.validation_error();
  if (!invalid.empty()) throw HarnessError(ExitCode::kBadArguments, invalid);

  HarnessRun run;
  Report& report = run.report;
  report.version = VELOCE_VERSION_STRING;
  report.command_line = command_line;
  report.options = options;
  report.system = read_system_info();
  report.faults = fault_plan(options);

  // Everything the loop touches is built and allocated here, before the memory is locked.
  const long cycles = options.total_cycles();
  const double period_s = options.period_us / 1e6;
  const Model model;  // the controller's model: nominal, without the payload
  RunSetup built;
  try {
    built = make_run_setup(options);
  } catch (const InvalidArgument& e) {
    throw HarnessError(ExitCode::kBadArguments, e.what());
  }
  ControllerSetup& setup = built.controller;
  const PointToPointTrajectory reference = harness_scenario(model, static_cast<double>(cycles) * period_s);
  Plant& plant = *built.plant;  // built and validated once, by make_run_setup
  // The time-scaling governor around the reference (its braking curve computed here, outside
  // the loop), on the controller's nominal model as simulate() builds it. The run covers
  // `cycles` periods of path time and may take up to max_time_factor times as many cycles.
  std::optional<TimeScaling> governor;
  long max_cycles = cycles;
  if (built.time_scaling) {
    const TimeScalingSettings& ts = *built.time_scaling;
    const double cap = std::round(static_cast<double>(cycles) * ts.max_time_factor);
    if (cap > static_cast<double>(kMaxCycles)) {
      std::ostringstream msg;
      msg << "--time-scaling: the run may take max_time_factor " << ts.max_time_factor << " times its " << cycles
          << " cycles, " << std::fixed << std::setprecision(0) << cap << "; at most " << kMaxCycles
          << " fit in locked memory (shorten --duration-s or lower [time_scaling] max_time_factor)";
      throw HarnessError(ExitCode::kBadArguments, msg.str());
    }
    max_cycles = static_cast<long>(cap);
    try {
      governor.emplace(reference, plant.nominal_model(), period_s, ts);
    } catch (const InvalidArgument& e) {
      throw HarnessError(ExitCode::kBadArguments, std::string("--time-scaling: ") + e.what());
    }
    TimeScalingReport& tr = report.time_scaling;
    tr.enabled = true;
    tr.settings = ts;
    tr.torque_limit_source = built.time_scaling_torque_limit_source;
    tr.path_cycles = cycles;
    tr.max_cycles = max_cycles;
    tr.reference_duration_s = reference.duration();
    tr.feasible = governor->feasible();
    tr.hold_at_s = governor->hold_at();
  }
  plant.reset(reference.sample(0.0).X, Vec4::Zero());
  setup.controller->reset();
  if (governor) governor->reset();  // with the controller: the path starts over at s = 0
  report.controller_name = setup.controller->name();
  report.controller_kind = built.kind_name;
  report.options.controller = built.kind;  // a --config's [controller] kind when --controller was not given
  report.options.controller_kind = built.kind_name;
  report.controller_settings_json = setup.settings_json;
  report.time_budget = setup.time_budget;
  if (!setup.model_json.empty()) report.controller_model_json = setup.model_json;
  if (setup.uses_plant) {
    report.plant_json = built.plant_json;
    std::ostringstream ref;
    ref << "the paper's scenario (docs/model.md section 7), its loop W1 -> W6 -> W1 repeated: "
        << reference.waypoints().size() - 1 << " moves of 0.5 s plus 0.5 s dwell, " << reference.duration() << " s";
    if (governor) {
      ref << ", time-scaled (the governor keeps the nominal torque within " << 100.0 * (1.0 - governor->settings().margin)
          << " % of " << governor->settings().torque_limit << " N m)";
    }
    report.reference = ref.str();
  } else {
    report.reference = "none (baseline)";
  }

  run.records.assign(static_cast<std::size_t>(max_cycles), CycleRecord{});
  std::vector<double> path_times(governor ? static_cast<std::size_t>(max_cycles) : 0U, 0.0);

  LoopConfig config;
  config.period_ns = static_cast<std::int64_t>(options.period_us) * 1000;
  config.cycles = max_cycles;
  config.path_cycles = cycles;
  config.overrun_policy = options.overrun_policy;
  config.ignore_first = options.ignore_first;
  config.halt_after_misses = options.halt_after_misses;
  config.on_fault = options.on_fault;
  config.faults = report.faults;
  LoopParts parts;
  parts.controller = setup.controller.get();
  parts.plant = setup.uses_plant ? &plant : nullptr;
  parts.reference = &reference;
  parts.governor = governor ? &*governor : nullptr;
  parts.path_times = governor ? path_times.data() : nullptr;

  RealtimeRequest request;
  request.priority = options.priority;
  request.cpu = options.cpu;
  request.cpu_dma_latency_us = options.cpu_dma_latency_us;
  RealtimeState state = prepare_realtime(request, calls);
  refuse_if_required(options, state, calls);
  prefault(run.records.data(), run.records.size() * sizeof(CycleRecord));
  if (!path_times.empty()) prefault(path_times.data(), path_times.size() * sizeof(double));
  enter_realtime(request, state, calls);
  refuse_if_required(options, state, calls);
  for (const std::string& warning : state.warnings) warnings << "veloce-rt-harness: warning: " << warning << "\n";
  warnings.flush();

  const std::vector<double> steal_before = read_steal_ms();
  report.loop = run_loop(config, parts, run.records.data());
  const std::vector<double> steal_after = read_steal_ms();

  leave_realtime(state, calls);
  report.realtime = state;
  if (steal_before.size() == steal_after.size()) {
    for (std::size_t i = 0; i < steal_after.size(); ++i) report.steal_ms.push_back(steal_after[i] - steal_before[i]);
  }
  run.records.resize(static_cast<std::size_t>(report.loop.executed));
  report.stats = compute_statistics(run.records.data(), report.loop.executed, options.ignore_first, config.period_ns,
                                    options.histogram_bins, setup.uses_plant ? &reference : nullptr,
                                    governor ? path_times.data() : nullptr);
  return run;
}

namespace {

ExitCode exit_code(HaltReason reason) {
  switch (reason) {
    case HaltReason::kNone:
      return ExitCode::kOk;
    case HaltReason::kFollowingErrorTrip:
      return ExitCode::kTripped;
    case HaltReason::kDeadlineMisses:
    case HaltReason::kControllerFault:
      break;
  }
  return ExitCode::kHalted;
}

std::string join_command_line(int argc, const char* const* argv) {
  std::string s;
  for (int i = 0; i < argc; ++i) {
    if (i > 0) s += ' ';
    const std::string a = argv[i] ? argv[i] : "";
    s += a.find_first_of(" \t'\"") == std::string::npos && !a.empty() ? a : "'" + a + "'";
  }
  return s;
}

}  // namespace

int harness_main(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  const ParseResult parsed = parse_options(argc, argv);
  if (parsed.help) {
    out << usage();
    return static_cast<int>(ExitCode::kOk);
  }
  if (!parsed.ok()) {
    err << "veloce-rt-harness: error: " << parsed.error << "\n";
    return static_cast<int>(ExitCode::kBadArguments);
  }
  const HarnessOptions& o = parsed.options;
  if (o.dry_run) {
    // Build everything a run builds from its options, print the settings, run nothing.
    try {
      const RunSetup built = make_run_setup(o);
      Report report;
      report.controller_name = built.controller.controller->name();
      report.controller_kind = built.kind_name;
      report.controller_settings_json = built.controller.settings_json;
      report.time_budget = built.controller.time_budget;
      if (!built.controller.model_json.empty()) report.controller_model_json = built.controller.model_json;
      if (built.controller.uses_plant) report.plant_json = built.plant_json;
      if (built.time_scaling) {
        report.time_scaling.enabled = true;
        report.time_scaling.settings = *built.time_scaling;
        report.time_scaling.torque_limit_source = built.time_scaling_torque_limit_source;
      }
      write_settings_json(report, out);
      return static_cast<int>(ExitCode::kOk);
    } catch (const InvalidArgument& e) {
      err << "veloce-rt-harness: error: " << e.what() << "\n";
      return static_cast<int>(ExitCode::kBadArguments);
    } catch (const std::exception& e) {
      err << "veloce-rt-harness: error: " << e.what() << "\n";
      return static_cast<int>(ExitCode::kRuntimeError);
    }
  }
  try {
    // Open the outputs first (temporary files beside them): a run must not end in an
    // unwritable place. They are renamed into place only once complete, so a failed run
    // (--require-rt refused, a full disk) leaves no file and an earlier file untouched.
    std::unique_ptr<AtomicFile> json, dump;
    if (!o.json_path.empty()) json = std::make_unique<AtomicFile>(o.json_path, "--json");
    DumpFormat format = DumpFormat::kCsv;
    if (!o.dump_path.empty()) {
      dump_format_for(o.dump_path, format);
      dump = std::make_unique<AtomicFile>(o.dump_path, "--dump", std::ios::out | std::ios::binary);
    }
    const HarnessRun run = run_harness(o, err, SystemCalls::os(), join_command_line(argc, argv));
    if (json) {
      write_json(run.report, json->stream());
      json->commit();
    }
    if (dump) {
      const long n = static_cast<long>(run.records.size());
      if (format == DumpFormat::kNpy) {
        write_dump_npy(run.records.data(), n, dump->stream());
      } else {
        write_dump_csv(run.records.data(), n, dump->stream());
      }
      dump->commit();
    }
    if (!o.quiet) write_summary(run.report, out);
    return static_cast<int>(exit_code(run.report.loop.halt_reason));
  } catch (const HarnessError& e) {
    err << "veloce-rt-harness: error: " << e.what() << "\n";
    return static_cast<int>(e.code());
  } catch (const std::exception& e) {
    err << "veloce-rt-harness: error: " << e.what() << "\n";
    return static_cast<int>(ExitCode::kRuntimeError);
  }
}

}  // namespace veloce::harness
