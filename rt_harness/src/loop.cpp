#include <veloce/harness/loop.hpp>

#include <veloce/closed_loop.hpp>

#include <sys/resource.h>
#include <time.h>

#include <cerrno>
#include <limits>

namespace veloce::harness {

const char* to_string(HaltReason reason) noexcept {
  switch (reason) {
    case HaltReason::kNone:
      return "none";
    case HaltReason::kDeadlineMisses:
      return "consecutive_deadline_misses";
    case HaltReason::kControllerFault:
      return "controller_fault";
    case HaltReason::kFollowingErrorTrip:
      return "following_error_trip";
  }
  return "unknown";
}

namespace {

// Absolute sleep: a relative one would add every cycle's own duration and drift.
void sleep_until(std::int64_t t_ns) noexcept {
  timespec ts;
  ts.tv_sec = static_cast<time_t>(t_ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(t_ns % 1'000'000'000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

// The injected overrun spins instead of sleeping: it must look like computation to the
// scheduler and to the TET measurement.
void busy_wait_until(std::int64_t t_ns) noexcept {
  while (monotonic_ns() < t_ns) {
  }
}

ResourceUsage usage_now() noexcept {
  rusage ru{};
  getrusage(RUSAGE_THREAD, &ru);
  return {ru.ru_minflt, ru.ru_majflt, ru.ru_nvcsw, ru.ru_nivcsw};
}

ResourceUsage operator-(const ResourceUsage& a, const ResourceUsage& b) noexcept {
  return {a.minor_faults - b.minor_faults, a.major_faults - b.major_faults,
          a.voluntary_switches - b.voluntary_switches, a.involuntary_switches - b.involuntary_switches};
}

std::int16_t to_record_iterations(int n) noexcept {
  return static_cast<std::int16_t>(n > std::numeric_limits<std::int16_t>::max() ? std::numeric_limits<std::int16_t>::max()
                                                                                 : (n < 0 ? 0 : n));
}

// The harness's part of the closed loop (closed_loop.hpp): the clock (an absolute sleep to
// each release, the timestamps of the TET and the plant step), the fault injection, the
// CycleRecord, the deadline and the halts. Everything here is plain stores into preallocated
// memory: noexcept and allocation-free, as run_loop() promises.
class HarnessHooks : public ClosedLoopHooks {
 public:
  HarnessHooks(const LoopConfig& config, const LoopParts& parts, CycleRecord* records, LoopResult& result) noexcept
      : config_(config),
        plant_(parts.plant),
        governor_(parts.governor),
        path_times_(parts.path_times),
        records_(records),
        result_(result),
        period_s_(static_cast<double>(config.period_ns) * 1e-9),
        path_cycles_(config.path_cycles > 0 ? config.path_cycles : config.cycles) {}
  const TimeScalingAccumulator& scaling() const noexcept { return scaling_; }
  bool path_done() const noexcept { return path_done_; }

  // The first release lies a little ahead so that cycle 0 sleeps like every other cycle.
  void start() noexcept {
    first_release_ = monotonic_ns() + config_.start_delay_ns;
    release_ = first_release_;
    done_ = first_release_;
  }
  std::int64_t first_release() const noexcept { return first_release_; }
  std::int64_t done() const noexcept { return done_; }

  double release(long k) noexcept {
    sleep_until(release_);
    woke_ = monotonic_ns();
    flags_ = 0;
    // The plant's own clock: it advances one period per executed cycle, also after skips.
    return plant_ != nullptr ? plant_->time() : static_cast<double>(k) * period_s_;
  }

  // 1. The faults injected into what the controller reads (the drives' own reading, which
  // the trip watches, is left alone). Then the step's timing begins: this is the TET.
  void measured(ClosedLoopPeriod& p) noexcept {
    const FaultPlan& faults = config_.faults;
    if (p.k == faults.nan_cycle) {
      p.seen.q[faults.joint] = std::numeric_limits<double>::quiet_NaN();
      flags_ |= kInjectedNan;
    }
    if (p.k == faults.spike_cycle) {
      p.seen.q[faults.joint] += faults.spike_value;
      flags_ |= kInjectedSpike;
    }
    step_begin_ = monotonic_ns();
  }

  // 2. The end of the TET (an injected overrun stretches it). A non-finite torque never
  // reaches the plant; the controllers promise finite ones, and the report counts any breach.
  void stepped(ClosedLoopPeriod& p) noexcept {
    if (p.k == config_.faults.overrun_cycle) {
      busy_wait_until(step_begin_ + config_.faults.overrun_ns);
      flags_ |= kInjectedOverrun;
    }
    step_end_ = monotonic_ns();
    if (!p.torque.allFinite()) {
      p.torque.setZero();
      flags_ |= kTorqueReplaced;
    }
  }

  // The drives tripped: the cycle is recorded with the zero torque it sent, and the loop halts.
  void tripped(const ClosedLoopPeriod& p, const FollowingErrorTrip& trip) noexcept {
    flags_ |= kFollowingErrorTrip;
    plant_begin_ = plant_end_ = monotonic_ns();  // no plant step: the drives are off
    finish(p, step_end_ > release_ + config_.period_ns);
    result_.halt_reason = HaltReason::kFollowingErrorTrip;
    result_.halt_cycle = p.k;
    result_.trip = trip;
  }

  // 3. The plant step, timed apart (it is simulation, not control).
  void applying(const ClosedLoopPeriod&) noexcept { plant_begin_ = monotonic_ns(); }

  // 4. Record, then the deadline, the next release and the halts.
  bool applied(const ClosedLoopPeriod& p) noexcept {
    if (plant_ != nullptr && p.plant.status != ModelStatus::kOk) flags_ |= kPlantFailure;
    plant_end_ = monotonic_ns();
    const std::int64_t next = release_ + config_.period_ns;
    const bool miss = step_end_ > next;
    finish(p, miss);
    const long k = p.k;
    if (k >= config_.ignore_first) {
      consecutive_misses_ = miss ? consecutive_misses_ + 1 : 0;
      if (config_.halt_after_misses > 0 && consecutive_misses_ >= config_.halt_after_misses) {
        result_.halt_reason = HaltReason::kDeadlineMisses;
        result_.halt_cycle = k;
        return false;
      }
    }
    if (p.info.status == ControllerStatus::kFault && config_.on_fault == FaultReaction::kHalt) {
      result_.halt_reason = HaltReason::kControllerFault;
      result_.halt_cycle = k;
      return false;
    }
    if (governor_ != nullptr) {
      // Done once the next period would start past the path's end (in whole periods, as
      // simulate() ends: an unslowed run executes exactly path_cycles cycles). Not a halt.
      path_done_ = governor_->path_time_at(p.t + period_s_) / period_s_ >= static_cast<double>(path_cycles_) - 1e-6;
      if (path_done_) return false;
    }
    release_ = next_;
    return true;
  }

 private:
  // The cycle's record and the next release (skip policy: past overrun periods dropped).
  void finish(const ClosedLoopPeriod& p, bool miss) noexcept {
    if (governor_ != nullptr) {
      scaling_.add(p.scaling);
      if (path_times_ != nullptr) path_times_[p.k] = p.scaling.s;
    }
    CycleRecord& r = records_[p.k];
    r.release_ns = release_ - first_release_;
    r.latency_ns = to_record_ns(woke_ - release_);
    r.tet_ns = to_record_ns(step_end_ - step_begin_);
    r.plant_ns = to_record_ns(plant_end_ - plant_begin_);
    r.response_ns = to_record_ns(step_end_ - release_);
    for (int j = 0; j < 4; ++j) {
      r.torque[j] = static_cast<float>(p.torque[j]);
      r.q[j] = static_cast<float>(p.seen.q[j]);
    }
    r.iterations = to_record_iterations(p.info.iterations);
    r.status = static_cast<std::uint8_t>(p.info.status);
    next_ = release_ + config_.period_ns;
    if (miss) flags_ |= kDeadlineMiss;
    done_ = monotonic_ns();
    std::int32_t skipped = 0;
    if (done_ > next_) {
      flags_ |= kOverrun;
      if (config_.overrun_policy == OverrunPolicy::kSkip) {
        // The first release on the grid that is not yet past.
        const std::int64_t periods = (done_ - release_ + config_.period_ns - 1) / config_.period_ns;
        skipped = saturate_int32(periods - 1);
        next_ = release_ + periods * config_.period_ns;
      }
    }
    r.end_ns = to_record_ns(done_ - release_);
    r.skipped = skipped;
    r.flags = flags_;
    result_.executed = p.k + 1;
  }

  const LoopConfig& config_;
  const Plant* plant_;
  const TimeScaling* governor_;
  double* path_times_;
  CycleRecord* records_;
  LoopResult& result_;
  double period_s_;
  long path_cycles_;
  bool path_done_ = false;
  TimeScalingAccumulator scaling_;  // the governor's steps (a fixed histogram: no allocation)
  std::int64_t first_release_ = 0, release_ = 0, next_ = 0, done_ = 0;
  std::int64_t woke_ = 0, step_begin_ = 0, step_end_ = 0, plant_begin_ = 0, plant_end_ = 0;
  long consecutive_misses_ = 0;
  std::uint8_t flags_ = 0;
};

}  // namespace

LoopResult run_loop(const LoopConfig& config, const LoopParts& parts, CycleRecord* records) noexcept {
  LoopResult result;
  if (parts.controller == nullptr || parts.reference == nullptr || records == nullptr || config.cycles < 1 ||
      config.period_ns <= 0) {
    return result;
  }
  result.plant_stepped = parts.plant != nullptr;
  if (parts.plant != nullptr && parts.plant->options().trips()) result.trip_limit = parts.plant->options().following_error_limit;
  HarnessHooks hooks(config, parts, records, result);
  // The vDSO's clock data pages are special mappings that mlockall does not populate: read
  // the clock once so their first-touch fault falls before the loop, not in cycle 0.
  monotonic_ns();
  const ResourceUsage usage_before = usage_now();
  hooks.start();
  run_closed_loop(*parts.controller, parts.plant, *parts.reference, config.cycles, hooks, parts.governor);
  result.wall_ns = hooks.done() - hooks.first_release();
  result.usage = usage_now() - usage_before;
  result.controller_faulted = parts.controller->faulted();
  if (parts.governor != nullptr) {
    // As simulate() reports them (SimulationLog::time_scaling).
    const TimeScaling& g = *parts.governor;
    const long path_cycles = config.path_cycles > 0 ? config.path_cycles : config.cycles;
    const double period_s = static_cast<double>(config.period_ns) * 1e-9;
    TimeScalingMetrics& ts = result.time_scaling = hooks.scaling().result();
    ts.completed = hooks.path_done();
    ts.nominal_duration_s = static_cast<double>(path_cycles) * period_s;
    ts.time_lost_s = ts.completed ? static_cast<double>(result.executed - path_cycles) * period_s
                                  : std::numeric_limits<double>::quiet_NaN();
    ts.planned_duration_s = g.planned_time(ts.nominal_duration_s);  // of the path the run covers
    ts.time_optimal_duration_s = g.time_optimal_time(ts.nominal_duration_s);
  }
  return result;
}

}  // namespace veloce::harness
