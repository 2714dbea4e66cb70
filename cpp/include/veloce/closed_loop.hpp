#pragma once
//! The closed loop, written once. One control period, in the order every user of the library
//! runs it — simulate(), the real-time harness (veloce-rt-harness), the benchmarks:
//!
//!   1. release  `t = hooks.release(k)`: wait for period k if the caller keeps time (the
//!               harness sleeps until the release; simulate() does not) and name its time t;
//!               with a time-scaling governor (time_scaling.hpp), `governor->advance(t)`: from
//!               here on the controller, the trip and the hooks see the governed reference
//!   2. measure  the drives' reading of the plant (zeros without a plant: the harness baseline)
//!   3. inject   `hooks.measured(p)`: what the controller is given may differ from what the
//!               drives read (the harness's fault injection); the step follows at once
//!   4. control  `controller.step(p.seen, reference, t, p.torque)`, then `hooks.stepped(p)`
//!               (a hook may time the step or replace a non-finite torque)
//!   5. trip     the drives' following-error trip: |q_d(t) − q| on the drives' own reading past
//!               PlantOptions::following_error_limit on any joint trips them; `hooks.tripped`
//!               sees the period, no torque is applied, and the loop ends
//!   6. fault    the first step the controller reports as kFault is latched into the result;
//!               its torque (the controller's safe torque) is applied and the loop goes on
//!   7. apply    `hooks.applying(p)` (the plant still at the period's start), `plant.step`,
//!               `hooks.applied(p)`; false from it ends the loop (a plant failure, a halt)
//!
//! The loop is a template over the hooks type, so the real-time path stays noexcept and
//! allocation-free: no std::function, no virtual call besides the controller's. It neither
//! resets the controller nor the plant (the caller does, once, outside the loop) and keeps no
//! state of its own beyond the result. ClosedLoopHooks gives every hook but release() a
//! do-nothing default; a caller's hooks type derives from it and defines what differs.

#include <cstdint>
#include <limits>

#include <veloce/controller.hpp>
#include <veloce/plant.hpp>
#include <veloce/reference.hpp>
#include <veloce/time_scaling.hpp>
#include <veloce/types.hpp>

namespace veloce {

//! The drives' following-error trip, as the loop saw it: when, on which joint, by how much.
struct FollowingErrorTrip {
  long period = -1;  //!< the period k of the tripping sample (set by the loop); −1: none
  double time = std::numeric_limits<double>::quiet_NaN();   //!< its t [s]
  int joint = -1;    //!< 0..3, the joint with the largest |q_d − q|; −1: no trip
  double following_error = std::numeric_limits<double>::quiet_NaN();  //!< that |q_d − q| [rad]
  double limit = std::numeric_limits<double>::quiet_NaN();  //!< PlantOptions::following_error_limit [rad]

  bool tripped() const noexcept { return joint >= 0; }
};

//! The trip test on its own: with `options.trips()` on, the joint whose |q_d − q| is largest,
//! when that exceeds `options.following_error_limit`; otherwise a FollowingErrorTrip with no
//! trip. A NaN reading does not trip by itself (it compares false): the controller's fault
//! check is the reaction to a bad measurement. `period` and `time` are the caller's.
FollowingErrorTrip following_error_trip(const PlantOptions& options, const Vec4& q_desired,
                                        const Vec4& q_measured) noexcept;

//! Everything the loop knows about one period, handed to the hooks in its stages.
struct ClosedLoopPeriod {
  long k = 0;        //!< the period's index
  double t = 0.0;    //!< its time [s], from hooks.release(k)
  Measurement measured;  //!< the drives' reading at the period's start (the trip's input)
  Measurement seen;      //!< what the controller was given: `measured` unless a hook injected a fault
  StepInfo info;         //!< the controller's step
  //! The controller's torque; from hooks.stepped() on, the torque the plant is given.
  Vec4 torque = Vec4::Zero();
  //! The reference at t (ReferenceSample{} when not sampled: without a trip limit, unless
  //! the hooks ask for it with kSamplesReference).
  ReferenceSample reference;
  TimeScalingStep scaling;  //!< the governor's step (the nominal one without a governor)
  PlantStepInfo plant;   //!< the plant's step (in hooks.applied(); zeros without a plant)
};

//! How the loop ended.
struct ClosedLoopEnd {
  long periods = 0;          //!< periods whose torque was applied (the tripping one is not)
  bool stopped = false;      //!< hooks.applied() returned false (after the last counted period)
  FollowingErrorTrip trip;   //!< the drives tripped; `periods` ends before it
  long fault_period = -1;    //!< the first period the controller reported kFault; −1: none
  double fault_time = std::numeric_limits<double>::quiet_NaN();  //!< its t [s]
  Measurement fault_measurement;  //!< what the controller was given in that period
};

//! The hooks' defaults: nothing happens, the loop goes on. Derive and redefine what differs;
//! every hook must be noexcept where the loop must be (the harness), and allocate nothing there.
struct ClosedLoopHooks {
  //! Sample the reference every period even without a trip limit (simulate's log needs it).
  static constexpr bool kSamplesReference = false;
  // double release(long k): required, no default (the loop has no clock of its own).
  void measured(ClosedLoopPeriod&) noexcept {}
  void stepped(ClosedLoopPeriod&) noexcept {}
  void tripped(const ClosedLoopPeriod&, const FollowingErrorTrip&) noexcept {}
  void applying(const ClosedLoopPeriod&) noexcept {}
  bool applied(const ClosedLoopPeriod&) noexcept { return true; }
};

//! Runs `periods` control periods of `controller` on `plant` (nullptr: no plant, zero
//! measurements, no trip) tracking `reference`, with the hooks as above. With a `governor`
//! (its path is `reference`; nullptr: none) every stage sees the governed reference instead.
//! Returns how it ended.
template <class Hooks>
ClosedLoopEnd run_closed_loop(Controller& controller, Plant* plant, const Reference& path, long periods, Hooks& hooks,
                              TimeScaling* governor = nullptr) {
  const Reference& reference = governor != nullptr ? static_cast<const Reference&>(*governor) : path;
  ClosedLoopEnd end;
  const bool trips = plant != nullptr && plant->options().trips();
  const bool sample_reference = trips || Hooks::kSamplesReference;
  ClosedLoopPeriod p;
  for (long k = 0; k < periods; ++k) {
    p.k = k;
    p.t = hooks.release(k);
    if (governor != nullptr) p.scaling = governor->advance(p.t);
    if (plant != nullptr) {
      p.measured.q = plant->measured_position();
      p.measured.qd = plant->measured_velocity();
    }
    p.seen = p.measured;
    hooks.measured(p);
    p.info = controller.step(p.seen, reference, p.t, p.torque);
    hooks.stepped(p);
    if (sample_reference) p.reference = reference.sample(p.t);
    if (trips) {
      // The drives compare their own encoder with the setpoint: an injected fault in what
      // the controller sees is not theirs to trip on.
      FollowingErrorTrip trip = following_error_trip(plant->options(), p.reference.q, p.measured.q);
      if (trip.tripped()) {
        trip.period = k;
        trip.time = p.t;
        end.trip = trip;
        p.torque.setZero();  // the drives are off: nothing reaches the joints from here on
        hooks.tripped(p, trip);
        break;
      }
    }
    if (p.info.status == ControllerStatus::kFault && end.fault_period < 0) {
      // Recorded, not stopped: the safe torque is the controller's documented reaction.
      end.fault_period = k;
      end.fault_time = p.t;
      end.fault_measurement = p.seen;
    }
    hooks.applying(p);
    if (plant != nullptr) p.plant = plant->step(p.torque);
    end.periods = k + 1;
    if (!hooks.applied(p)) {
      end.stopped = true;
      break;
    }
  }
  return end;
}

}  // namespace veloce
