#pragma once
//! The periodic loop: clock_nanosleep to an absolute release time on CLOCK_MONOTONIC, read the
//! plant's measurements, step the controller (timed: TET), check the drives' following-error
//! trip, step the plant (timed apart), and store a CycleRecord. The period's logic is the
//! library's one closed loop (veloce/closed_loop.hpp, the same as simulate()'s); this file adds
//! the clock, the fault injection, the record and the halts as its hooks. run_loop()
//! allocates, locks and prints nothing; a test proves the first.

#include <cstdint>
#include <limits>

#include <veloce/clock.hpp>
#include <veloce/closed_loop.hpp>
#include <veloce/controller.hpp>
#include <veloce/plant.hpp>
#include <veloce/reference.hpp>
#include <veloce/time_scaling.hpp>

#include <veloce/harness/cycle_record.hpp>
#include <veloce/harness/fault_injection.hpp>
#include <veloce/harness/options.hpp>

namespace veloce::harness {

//! How the loop runs. Everything here is plain data, copied before the first cycle.
struct LoopConfig {
  std::int64_t period_ns = 100'000;   //!< T_e [ns]
  long cycles = 0;                    //!< periods to execute (records must hold this many)
  OverrunPolicy overrun_policy = OverrunPolicy::kSkip;
  long ignore_first = 0;              //!< cycles before this one neither count misses nor halt
  long halt_after_misses = 0;         //!< consecutive deadline misses that stop the loop; 0: never
  FaultReaction on_fault = FaultReaction::kContinue;
  FaultPlan faults;
  std::int64_t start_delay_ns = 1'000'000;  //!< first release this long after run_loop() begins
  //! With a governor (LoopParts::governor): the periods of path time the run covers; the loop
  //! ends after the cycle whose next period would start past them (cycles is then the cap:
  //! max_time_factor times as many). 0: cycles.
  long path_cycles = 0;
};

//! Why the loop stopped before its last cycle.
enum class HaltReason {
  kNone = 0,           //!< it ran every cycle
  kDeadlineMisses,     //!< halt_after_misses consecutive deadline misses
  kControllerFault,    //!< the controller reported kFault and on_fault is kHalt
  //! The plant's following_error_limit ([plant] realistic sets 3°) was exceeded: the drives
  //! tripped, that cycle's torque was not sent (recorded as zero, CycleFlag kFollowingErrorTrip)
  //! and the loop stopped, as simulate() stops (LoopResult::trip says when, where, how far).
  kFollowingErrorTrip,
};

const char* to_string(HaltReason reason) noexcept;

//! Resource usage of the calling thread (getrusage(RUSAGE_THREAD)), as a difference.
struct ResourceUsage {
  long minor_faults = 0;       //!< page faults served without I/O
  long major_faults = 0;       //!< page faults that needed I/O
  long voluntary_switches = 0;    //!< the thread blocked (here: each clock_nanosleep)
  long involuntary_switches = 0;  //!< the thread was preempted
};

//! What the loop itself knows at its end; the statistics come from the records.
struct LoopResult {
  long executed = 0;               //!< records filled
  HaltReason halt_reason = HaltReason::kNone;
  long halt_cycle = -1;            //!< the cycle after which the loop stopped; -1: not halted
  std::int64_t wall_ns = 0;        //!< first release to the end of the last cycle
  ResourceUsage usage;             //!< during the loop (first release to last cycle)
  bool controller_faulted = false; //!< controller.faulted() after the last cycle
  bool plant_stepped = false;      //!< false in the baseline (no plant)
  FollowingErrorTrip trip;         //!< the drives' trip (halt_reason kFollowingErrorTrip); none: joint −1
  //! The plant's following_error_limit [rad] when the loop checks it (PlantOptions::trips());
  //! NaN: no check (no limit, or no plant).
  double trip_limit = std::numeric_limits<double>::quiet_NaN();
  //! The governor's figures (enabled false without one): its steps summed by
  //! TimeScalingAccumulator, completed (the path's end reached), the durations and the time lost
  //! (executed cycles minus path_cycles, times the period; NaN when not completed).
  TimeScalingMetrics time_scaling;
};

//! The loop's collaborators; the plant is absent in the baseline.
struct LoopParts {
  Controller* controller = nullptr;   //!< required
  Plant* plant = nullptr;             //!< nullptr: no plant, zero measurements
  const Reference* reference = nullptr;  //!< required; sampled at the plant's time
  //! The time-scaling governor around `reference` (built, and reset with the controller, by
  //! the caller); nullptr: none. The controller, the trip and the records then see the
  //! governed reference; the governor's advance() runs right after the release, before the
  //! measurement, and is not part of the TET.
  TimeScaling* governor = nullptr;
  //! With a governor: the path time s of each cycle [s], config.cycles of them (the governed
  //! reference of cycle k is reference->sample(path_times[k])); nullptr: not kept.
  double* path_times = nullptr;
};

//! Runs config.cycles periods into records[0 .. cycles). Returns at once (executed = 0) when a
//! part is missing or cycles < 1. noexcept and allocation-free: everything is preallocated.
LoopResult run_loop(const LoopConfig& config, const LoopParts& parts, CycleRecord* records) noexcept;

using veloce::monotonic_ns;  // the loop schedules on veloce's one clock (clock.hpp)

}  // namespace veloce::harness
