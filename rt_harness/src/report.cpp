#include <veloce/harness/report.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>

#include <veloce/controller.hpp>

#include <veloce/harness/json_writer.hpp>
#include <veloce/harness/settings_io.hpp>

namespace veloce::harness {

namespace {

void summary(JsonWriter& w, const char* name, const Summary& s) {
  w.key(name);
  write_fields(w, s);  // Summary's field list
}

// Every field of a result record's list but `skip` (already written), into the open object.
template <class R>
void write_result_fields(JsonWriter& w, const R& r, const char* skip) {
  detail::JsonFieldWriter fields{w};
  visit_fields(r, [&](const char* name, const auto& member, const FieldDoc& doc) {
    if (std::strcmp(name, skip) != 0) fields(name, member, doc);
  });
}

void optional_string(JsonWriter& w, const char* name, const std::string& s) {
  w.key(name);
  if (s.empty()) {
    w.null();
  } else {
    w.value(s);
  }
}

double cycle_time_s(const Report& r, long cycle) { return static_cast<double>(cycle) * r.options.period_us / 1e6; }

// The controller object: name, kind, every setting, every parameter of its model, and the
// solver's time budget with its source (null for a controller without the setting).
void write_controller(JsonWriter& w, const Report& r) {
  w.key("controller").begin_object().field("name", r.controller_name).field("kind", r.controller_kind);
  w.key("settings").raw(r.controller_settings_json);
  w.key("model").raw(r.controller_model_json);
  w.key("time_budget");
  if (r.time_budget.applies) {
    w.begin_object().field("us", r.time_budget.us).field("source", r.time_budget.source);
    w.field("default_fraction_of_period", kDefaultTimeBudgetFraction).end_object();
  } else {
    w.null();
  }
  w.end_object();
}

// "40 us (default: 40 % of the period)", "none (--time-budget-us)", ...: the summary's words.
std::string describe_budget(const TimeBudget& b) {
  std::ostringstream s;
  if (b.us > 0.0) {
    s << b.us << " us";
  } else {
    s << "none";
  }
  s << " (" << b.source;
  if (b.source == "default") s << ": " << 100.0 * kDefaultTimeBudgetFraction << " % of the period";
  s << ")";
  return s.str();
}

// The time-scaling governor's settings (null when off) and what set its torque limit.
void write_time_scaling_settings(JsonWriter& w, const TimeScalingReport& ts) {
  w.key("settings");
  if (ts.enabled) {
    write_fields(w, ts.settings);
  } else {
    w.null();
  }
  optional_string(w, "torque_limit_source", ts.torque_limit_source);
}

// The time_scaling object: {"enabled": false} without the governor; with it, its settings, what
// it covered and lost, how it slowed down, and advance()'s wall time beside the controller's TET.
void write_time_scaling(JsonWriter& w, const Report& r) {
  const TimeScalingReport& tr = r.time_scaling;
  const TimeScalingMetrics& m = r.loop.time_scaling;
  w.key("time_scaling").begin_object().field("enabled", tr.enabled);
  if (!tr.enabled) {
    w.end_object();
    return;
  }
  write_time_scaling_settings(w, tr);
  w.field("path_cycles", tr.path_cycles).field("max_cycles", tr.max_cycles);
  // The governor's figures by TimeScalingMetrics' field list, as SimResult.time_scaling has them
  // (time_lost_s null when the run did not cover the path; the planned and time-optimal
  // durations are over the covered path, reference_duration_s is the whole reference's).
  write_result_fields(w, m, "enabled");
  w.field("reference_duration_s", tr.reference_duration_s);
  w.field("feasible", tr.feasible);
  w.field("hold_at_s", tr.hold_at_s);  // null (inf) when feasible
  w.key("step_us")  // compute_p50_us, compute_p99_us and compute_max_us again, under their first names
      .begin_object()
      .field("median", m.compute_p50_us)
      .field("p99", m.compute_p99_us)
      .field("max", m.compute_max_us)
      .end_object();
  w.end_object();
}

}  // namespace

void write_settings_json(const Report& r, std::ostream& out) {
  JsonWriter w(out, 2);
  w.begin_object();
  write_controller(w, r);
  w.key("plant").raw(r.plant_json);
  w.key("time_scaling").begin_object().field("enabled", r.time_scaling.enabled);
  write_time_scaling_settings(w, r.time_scaling);
  w.end_object();
  w.end_object();
  out << "\n";
}

std::string Report::reaction() const {
  std::ostringstream s;
  const LoopStatistics& st = stats;
  if (st.fault_cycles > 0) {
    s << "the controller latched kFault at cycle " << st.first_fault_cycle << " (t = " << cycle_time_s(*this, st.first_fault_cycle)
      << " s) and sent its safe torque off (max |torque| " << st.max_abs_torque_faulted << " N m, "
      << (st.nonfinite_torques == 0 ? "all finite" : "NOT all finite") << ") for " << st.fault_cycles << " cycles; ";
    if (loop.halt_reason == HaltReason::kControllerFault) {
      s << "the harness halted the loop after that cycle (--on-fault halt). ";
    } else {
      s << "the harness kept the loop running with that torque (--on-fault continue). ";
    }
  } else {
    s << "no controller fault. ";
  }
  if (st.plant_failures > 0) {
    s << "The plant left the model's domain in " << st.plant_failures << " cycles and held its last good state. ";
  }
  if (st.torque_replaced > 0) {
    s << "The harness replaced " << st.torque_replaced << " non-finite torques by zero. ";
  }
  if (st.overruns > 0) {
    s << st.overruns << " overruns: ";
    if (options.overrun_policy == OverrunPolicy::kSkip) {
      s << "the skip policy dropped " << st.skipped_periods << " periods. ";
    } else {
      s << "the catch-up policy ran the late cycles back to back. ";
    }
  }
  if (loop.halt_reason == HaltReason::kFollowingErrorTrip) {
    s << "The drives tripped on the following error at cycle " << loop.halt_cycle << " (t = " << loop.trip.time
      << " s): joint " << loop.trip.joint + 1 << " |q_d - q| = " << loop.trip.following_error
      << " rad > following_error_limit " << loop.trip.limit << " rad; that cycle's torque was not sent and the loop stopped. ";
  }
  if (time_scaling.enabled && !loop.time_scaling.completed && loop.halt_reason == HaltReason::kNone) {
    s << "Time scaling: the path was not covered in max_time_factor = " << time_scaling.settings.max_time_factor
      << " times its " << time_scaling.path_cycles << " cycles";
    if (!time_scaling.feasible) {
      s << " (the torque limit with the margin cannot hold it from path time " << time_scaling.hold_at_s
        << " s on: gravity alone exceeds it, so the governor held the reference before it)";
    }
    s << ". ";
  }
  if (loop.halt_reason == HaltReason::kDeadlineMisses) {
    s << "The harness halted the loop at cycle " << loop.halt_cycle << " after " << options.halt_after_misses
      << " consecutive deadline misses. ";
  }
  std::string text = s.str();
  if (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

void write_json(const Report& r, std::ostream& out) {
  const LoopStatistics& st = r.stats;
  const HarnessOptions& o = r.options;
  JsonWriter w(out, 2);
  w.begin_object();
  w.field("schema", kReportSchema).field("version", r.version).field("command_line", r.command_line);

  const SystemInfo& sys = r.system;
  w.key("system").begin_object();
  w.key("kernel")
      .begin_object()
      .field("sysname", sys.sysname)
      .field("release", sys.release)
      .field("version", sys.version)
      .field("machine", sys.machine)
      .end_object();
  w.field("hostname", sys.nodename)
      .field("preemption_model", sys.preemption_model)
      .field("preemption_source", sys.preemption_source)
      .field("realtime_kernel", sys.realtime_kernel)
      .field("cpu_model", sys.cpu_model)
      .field("online_cpus", sys.online_cpus)
      .field("hypervisor", sys.hypervisor)
      .field("clocksource", sys.clocksource)
      .field("sched_rt_runtime_us", sys.rt_runtime_us)
      .field("sched_rt_period_us", sys.rt_period_us)
      .end_object();

  const RealtimeState& rt = r.realtime;
  w.key("realtime").begin_object();
  w.field("realtime", rt.realtime()).field("policy", rt.policy).field("priority", rt.priority);
  w.field("priority_requested", rt.priority_requested).field("sched_fifo", rt.fifo);
  optional_string(w, "sched_fifo_error", rt.fifo_error);
  w.key("mlockall").begin_object().field("requested", rt.mlockall_requested).field("ok", rt.mlockall_ok);
  optional_string(w, "error", rt.mlockall_error);
  w.end_object();
  w.key("cpu_requested");
  if (rt.cpu_requested >= 0) {
    w.value(rt.cpu_requested);
  } else {
    w.null();
  }
  w.key("affinity").begin_array(true);
  for (int cpu : rt.affinity) w.value(cpu);
  w.end_array();
  w.key("cpu_dma_latency_us");
  if (rt.cpu_dma_latency_us >= 0) {
    w.value(rt.cpu_dma_latency_us);
  } else {
    w.null();
  }
  optional_string(w, "cpu_dma_latency_error", rt.cpu_dma_latency_error);
  w.field("timer_slack_ns", rt.timer_slack_ns);
  w.key("warnings").begin_array();
  for (const std::string& warning : rt.warnings) w.value(warning);
  w.end_array().end_object();

  w.key("config")
      .begin_object()
      .field("controller", o.controller_kind)
      .field("controller_settings", o.controller_settings)
      .field("config", o.config_path)
      .field("period_us", o.period_us)
      .field("priority", o.priority)
      .field("cpu", o.cpu)
      .field("cycles", o.total_cycles())
      .field("duration_s", static_cast<double>(o.total_cycles()) * o.period_us / 1e6)
      .field("overrun_policy", to_string(o.overrun_policy))
      .field("ignore_first", o.ignore_first)
      .field("halt_after_misses", o.halt_after_misses)
      .field("on_fault", to_string(o.on_fault))
      .field("require_rt", o.require_rt)
      .field("payload_kg", o.payload_kg)
      .field("time_scaling", r.time_scaling.enabled)
      .field("seed", o.seed)
      .field("histogram_bins", o.histogram_bins)
      .field("cpu_dma_latency_us", o.cpu_dma_latency_us);
  optional_string(w, "json", o.json_path);
  optional_string(w, "dump", o.dump_path);
  w.end_object();

  write_controller(w, r);
  w.key("plant").raw(r.plant_json);
  w.field("reference", r.reference);
  write_time_scaling(w, r);

  w.key("cycles")
      .begin_object()
      .field("requested", o.total_cycles())
      .field("executed", st.executed)
      .field("ignored", st.ignored)
      .field("counted", st.counted)
      .field("halted", r.loop.halt_reason != HaltReason::kNone)
      .field("halt_reason", to_string(r.loop.halt_reason));
  w.key("halt_cycle");
  if (r.loop.halt_cycle >= 0) {
    w.value(r.loop.halt_cycle);
  } else {
    w.null();
  }
  w.field("wall_s", static_cast<double>(r.loop.wall_ns) * 1e-9).end_object();

  // The drives' following-error trip (the plant's following_error_limit): null fields without one.
  const FollowingErrorTrip& trip = r.loop.trip;
  w.key("trip").begin_object().field("tripped", trip.tripped());
  w.key("limit_rad");
  if (std::isfinite(r.loop.trip_limit)) {
    w.value(r.loop.trip_limit);
  } else {
    w.null();
  }
  if (trip.tripped()) {
    w.field("cycle", trip.period).field("time_s", trip.time).field("joint", trip.joint);
    w.field("following_error_rad", trip.following_error);
  } else {
    w.key("cycle").null().key("time_s").null().key("joint").null().key("following_error_rad").null();
  }
  w.end_object();

  summary(w, "latency_us", st.latency_us);
  summary(w, "tet_us", st.tet_us);
  summary(w, "plant_us", st.plant_us);
  summary(w, "response_us", st.response_us);
  summary(w, "jitter_us", st.jitter_us);
  w.field("jitter_max_abs_us", st.jitter_max_abs_us);

  w.key("deadline")
      .begin_object()
      .field("deadline_us", st.period_us)
      .field("misses", st.deadline_misses)
      .field("miss_rate", st.miss_rate)
      .field("longest_miss_run", st.longest_miss_run)
      .field("overruns", st.overruns)
      .field("overrun_rate", st.overrun_rate)
      .field("skipped_periods", st.skipped_periods)
      .field("missed_period_rate", st.missed_period_rate)
      .end_object();
  w.key("cpu")
      .begin_object()
      .field("utilisation_mean", st.utilisation_mean)
      .field("utilisation_max", st.utilisation_max)
      .field("loop_load_mean", st.loop_load_mean)
      .field("loop_load_max", st.loop_load_max)
      .end_object();

  w.key("controller_stats").begin_object();
  summary(w, "iterations", st.iterations);
  w.key("status_counts").begin_object();
  for (const auto& n : enum_names(ControllerStatus{})) w.field(n.name, st.status_counts[static_cast<std::size_t>(n.value)]);
  w.end_object().end_object();

  w.key("tracking")
      .begin_object()
      .field("q_error_max_rad", st.q_error_max)
      .field("q_error_rms_rad", st.q_error_rms)
      .field("max_abs_torque_nm", st.max_abs_torque)
      .end_object();

  const FaultPlan& f = r.faults;
  w.key("faults").begin_object();
  w.key("injections").begin_array();
  if (f.nan_cycle >= 0) {
    w.begin_object().field("kind", "nan").field("cycle", f.nan_cycle).field("time_s", cycle_time_s(r, f.nan_cycle));
    w.field("joint", f.joint).end_object();
  }
  if (f.spike_cycle >= 0) {
    w.begin_object().field("kind", "spike").field("cycle", f.spike_cycle).field("time_s", cycle_time_s(r, f.spike_cycle));
    w.field("joint", f.joint).field("value_rad", f.spike_value).end_object();
  }
  if (f.overrun_cycle >= 0) {
    w.begin_object().field("kind", "overrun").field("cycle", f.overrun_cycle);
    w.field("time_s", cycle_time_s(r, f.overrun_cycle)).field("overrun_us", static_cast<double>(f.overrun_ns) * 1e-3);
    w.end_object();
  }
  w.end_array();
  w.field("injected_cycles", st.injected_cycles).field("fault_cycles", st.fault_cycles);
  w.key("first_fault_cycle");
  if (st.first_fault_cycle >= 0) {
    w.value(st.first_fault_cycle);
  } else {
    w.null();
  }
  w.field("controller_faulted_at_end", r.loop.controller_faulted)
      .field("torques_finite", st.nonfinite_torques == 0)
      .field("nonfinite_torques", st.nonfinite_torques)
      .field("torques_replaced", st.torque_replaced)
      .field("max_abs_torque_while_faulted_nm", st.max_abs_torque_faulted)
      .field("plant_failures", st.plant_failures)
      .field("reaction", r.reaction())
      .end_object();

  const ResourceUsage& u = r.loop.usage;
  w.key("rusage")
      .begin_object()
      .field("scope", "the loop thread, first release to last cycle")
      .field("minor_faults", u.minor_faults)
      .field("major_faults", u.major_faults)
      .field("voluntary_context_switches", u.voluntary_switches)
      .field("involuntary_context_switches", u.involuntary_switches)
      .end_object();

  double steal_total = 0;
  w.key("host_steal_ms").begin_object().field("scope", "/proc/stat steal time during the loop, per CPU");
  w.key("per_cpu").begin_array(true);
  for (double ms : r.steal_ms) {
    w.value(ms);
    steal_total += ms;
  }
  w.end_array().field("total", steal_total).end_object();

  const LatencyHistogram& h = st.histogram;
  w.key("histogram").begin_object().field("quantity", "latency").field("bin_us", 1).field("bins", h.bins());
  w.key("counts").begin_array(true);
  for (long c : h.counts()) w.value(c);
  w.end_array();
  w.field("overflow", h.overflow()).field("max_overflow_us", h.max_overflow_us()).field("total", h.total());
  w.end_object();

  w.end_object();
  out << '\n';
}

namespace {

void row(std::ostream& out, const char* name, const Summary& s) {
  char line[160];
  std::snprintf(line, sizeof line, "  %-10s %9.2f %9.2f %9.2f %9.2f %9.2f %9.2f %9.2f\n", name, s.min, s.mean, s.p50,
                s.p99, s.p99_9, s.p99_99, s.max);
  out << line;
}

}  // namespace

void write_summary(const Report& r, std::ostream& out) {
  const LoopStatistics& st = r.stats;
  const RealtimeState& rt = r.realtime;
  const SystemInfo& sys = r.system;
  out << "veloce-rt-harness " << r.version << ": controller " << r.controller_name << ", " << st.executed << " of "
      << (r.time_scaling.enabled ? "up to " + std::to_string(r.time_scaling.max_cycles) : std::to_string(r.options.total_cycles()))
      << " cycles of " << r.options.period_us << " us (" << static_cast<double>(r.loop.wall_ns) * 1e-9 << " s wall)\n";
  out << "  scheduling " << rt.policy << " priority " << rt.priority << (rt.fifo || rt.priority_requested == 0 ? "" : " (SCHED_FIFO REFUSED)")
      << ", memory " << (rt.mlockall_ok ? "locked" : "NOT locked") << ", CPU "
      << (rt.cpu_requested >= 0 ? std::to_string(rt.cpu_requested) : std::string("any")) << "\n";
  out << "  kernel " << sys.release << " " << sys.preemption_model << ", " << sys.cpu_model << ", " << sys.online_cpus
      << " CPUs" << (sys.hypervisor ? " (virtual machine)" : "") << "\n";
  out << "  counted " << st.counted << " cycles (first " << st.ignored << " ignored)\n";
  out << "  [us]             min      mean       p50       p99     p99.9    p99.99       max\n";
  row(out, "latency", st.latency_us);
  row(out, "TET", st.tet_us);
  row(out, "plant", st.plant_us);
  row(out, "response", st.response_us);
  row(out, "jitter", st.jitter_us);
  char line[240];
  std::snprintf(line, sizeof line,
                "  deadline misses %ld (rate %.3g), longest run %ld; overruns %ld; skipped periods %ld\n",
                st.deadline_misses, st.miss_rate, st.longest_miss_run, st.overruns, st.skipped_periods);
  out << line;
  std::snprintf(line, sizeof line, "  CPU: TET/period %.1f %% mean, %.1f %% max; (TET + plant)/period %.1f %% mean\n",
                100 * st.utilisation_mean, 100 * st.utilisation_max, 100 * st.loop_load_mean);
  out << line;
  if (r.time_budget.applies) out << "  solver time budget: " << describe_budget(r.time_budget) << "\n";
  if (r.time_scaling.enabled) {
    const TimeScalingMetrics& m = r.loop.time_scaling;
    std::ostringstream ts;
    ts << "  time scaling: " << r.time_scaling.path_cycles << " cycles of path "
       << (m.completed ? "covered" : "NOT covered") << " in " << st.executed << " cycles";
    if (m.completed) ts << " (" << m.time_lost_s << " s lost)";
    ts << "; of the " << m.nominal_duration_s << " s of path covered (the reference lasts "
       << r.time_scaling.reference_duration_s << " s): planned " << m.planned_duration_s << " s, time-optimal "
       << m.time_optimal_duration_s << " s";
    ts << "; min path speed " << m.min_path_speed << ", slowed " << 100.0 * m.slowed_share << " %, saturated "
       << 100.0 * m.saturated_share << " %, holding " << m.holding_steps << " cycles; step median " << m.compute_p50_us
       << " us, p99 " << m.compute_p99_us << " us, max " << m.compute_max_us << " us\n";
    out << ts.str();
  }
  out << "  controller: iterations mean " << st.iterations.mean << ", max " << st.iterations.max << "; status";
  for (const auto& n : enum_names(ControllerStatus{})) {
    const long count = st.status_counts[static_cast<std::size_t>(n.value)];
    if (count > 0) out << ' ' << n.name << ' ' << count;
  }
  out << "\n";
  if (r.loop.plant_stepped) {
    std::snprintf(line, sizeof line, "  tracking: max |q_d - q| %.3g rad, RMS %.3g rad, max |torque| %.3g N m\n",
                  st.q_error_max, st.q_error_rms, st.max_abs_torque);
    out << line;
  }
  const ResourceUsage& u = r.loop.usage;
  out << "  during the loop: " << u.minor_faults << " minor / " << u.major_faults << " major page faults, "
      << u.voluntary_switches << " voluntary / " << u.involuntary_switches << " involuntary context switches\n";
  if (!r.steal_ms.empty()) {
    out << "  hypervisor steal time during the loop [ms]:";
    for (double ms : r.steal_ms) out << ' ' << ms;
    out << "\n";
  }
  out << "  latency histogram: " << st.histogram.bins() << " bins of 1 us, overflow " << st.histogram.overflow();
  if (st.histogram.overflow() > 0) out << " (max " << st.histogram.max_overflow_us() << " us)";
  out << "\n  reaction: " << r.reaction() << "\n";
  for (const std::string& warning : rt.warnings) out << "  WARNING: " << warning << "\n";
}

}  // namespace veloce::harness
