#include <veloce/harness/loop.hpp>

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

}  // namespace

LoopResult run_loop(const LoopConfig& config, const LoopParts& parts, CycleRecord* records) noexcept {
  LoopResult result;
  if (parts.controller == nullptr || parts.reference == nullptr || records == nullptr || config.cycles < 1 ||
      config.period_ns <= 0) {
    return result;
  }
  Controller& controller = *parts.controller;
  const Reference& reference = *parts.reference;
  Plant* const plant = parts.plant;
  const FaultPlan& faults = config.faults;
  const std::int64_t period = config.period_ns;
  const double period_s = static_cast<double>(period) * 1e-9;
  result.plant_stepped = plant != nullptr;

  Vec4 torque = Vec4::Zero();
  long consecutive_misses = 0;
  // The vDSO's clock data pages are special mappings that mlockall does not populate: read
  // the clock once so their first-touch fault falls before the loop, not in cycle 0.
  monotonic_ns();
  const ResourceUsage usage_before = usage_now();
  // The first release lies a little ahead so that cycle 0 sleeps like every other cycle.
  const std::int64_t first_release = monotonic_ns() + config.start_delay_ns;
  std::int64_t release = first_release;
  std::int64_t done = first_release;

  for (long k = 0; k < config.cycles; ++k) {
    sleep_until(release);
    const std::int64_t woke = monotonic_ns();

    // 1. Read the drives (the baseline has none: zeros).
    Measurement measurement;
    if (plant != nullptr) {
      measurement.q = plant->measured_position();
      measurement.qd = plant->measured_velocity();
    }
    std::uint8_t flags = 0;
    if (k == faults.nan_cycle) {
      measurement.q[faults.joint] = std::numeric_limits<double>::quiet_NaN();
      flags |= kInjectedNan;
    }
    if (k == faults.spike_cycle) {
      measurement.q[faults.joint] += faults.spike_value;
      flags |= kInjectedSpike;
    }
    // The plant's own clock: it advances one period per executed cycle, also after skips.
    const double t = plant != nullptr ? plant->time() : static_cast<double>(k) * period_s;

    // 2. The controller step, timed alone: this is the TET.
    const std::int64_t step_begin = monotonic_ns();
    const StepInfo info = controller.step(measurement, reference, t, torque);
    if (k == faults.overrun_cycle) {
      busy_wait_until(step_begin + faults.overrun_ns);
      flags |= kInjectedOverrun;
    }
    const std::int64_t step_end = monotonic_ns();

    // 3. Apply the torque: the plant step, timed apart (it is simulation, not control). A
    // non-finite torque never reaches the plant; the controllers promise finite ones, and
    // the report counts any breach.
    if (!torque.allFinite()) {
      torque.setZero();
      flags |= kTorqueReplaced;
    }
    if (plant != nullptr && plant->step(torque).status != ModelStatus::kOk) flags |= kPlantFailure;
    const std::int64_t plant_end = monotonic_ns();

    // 4. Record.
    CycleRecord& r = records[k];
    r.release_ns = release - first_release;
    r.latency_ns = to_record_ns(woke - release);
    r.tet_ns = to_record_ns(step_end - step_begin);
    r.plant_ns = to_record_ns(plant_end - step_end);
    r.response_ns = to_record_ns(step_end - release);
    for (int j = 0; j < 4; ++j) {
      r.torque[j] = static_cast<float>(torque[j]);
      r.q[j] = static_cast<float>(measurement.q[j]);
    }
    r.iterations = to_record_iterations(info.iterations);
    r.status = static_cast<std::uint8_t>(info.status);

    // 5. Deadline and next release.
    std::int64_t next = release + period;
    const bool miss = step_end > next;
    if (miss) flags |= kDeadlineMiss;
    done = monotonic_ns();
    std::int32_t skipped = 0;
    if (done > next) {
      flags |= kOverrun;
      if (config.overrun_policy == OverrunPolicy::kSkip) {
        // The first release on the grid that is not yet past.
        const std::int64_t periods = (done - release + period - 1) / period;
        skipped = saturate_int32(periods - 1);
        next = release + periods * period;
      }
    }
    r.end_ns = to_record_ns(done - release);
    r.skipped = skipped;
    r.flags = flags;
    result.executed = k + 1;

    if (k >= config.ignore_first) {
      consecutive_misses = miss ? consecutive_misses + 1 : 0;
      if (config.halt_after_misses > 0 && consecutive_misses >= config.halt_after_misses) {
        result.halt_reason = HaltReason::kDeadlineMisses;
        result.halt_cycle = k;
        break;
      }
    }
    if (info.status == ControllerStatus::kFault && config.on_fault == FaultReaction::kHalt) {
      result.halt_reason = HaltReason::kControllerFault;
      result.halt_cycle = k;
      break;
    }
    release = next;
  }

  result.wall_ns = done - first_release;
  result.usage = usage_now() - usage_before;
  result.controller_faulted = controller.faulted();
  return result;
}

}  // namespace veloce::harness
