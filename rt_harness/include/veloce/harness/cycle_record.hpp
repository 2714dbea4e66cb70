#pragma once
//! One control period as the loop saw it. Records are fixed-size and preallocated for the
//! whole run, so recording a cycle is a handful of stores and never touches the heap.

#include <cstdint>
#include <limits>

namespace veloce::harness {

//! Bits of CycleRecord::flags.
enum CycleFlag : std::uint8_t {
  kDeadlineMiss = 1u << 0,    //!< response > period: the torque was late for the next sample
  kOverrun = 1u << 1,         //!< the cycle's work ended after the next release
  kInjectedNan = 1u << 2,     //!< a NaN replaced one measured angle in this cycle
  kInjectedSpike = 1u << 3,   //!< a spike was added to one measured angle in this cycle
  kInjectedOverrun = 1u << 4, //!< the controller step was stretched by a busy wait
  kTorqueReplaced = 1u << 5,  //!< the controller returned a non-finite torque; the loop sent zero
  kPlantFailure = 1u << 6,    //!< the plant left the model's domain and held its last good state
  kFollowingErrorTrip = 1u << 7,  //!< the drives tripped on the following error: zero torque sent, the loop halted
};

//! One cycle. Times in ns relative to the cycle's release (its scheduled start), except
//! release_ns, which is relative to the first release. int32 holds ±2.1 s; longer values
//! saturate. Single precision is plenty for torques and angles (encoder step 3e-4 rad).
struct CycleRecord {
  std::int64_t release_ns = 0;   //!< scheduled start since the first release
  std::int32_t latency_ns = 0;   //!< wake-up latency: woke − release
  std::int32_t tet_ns = 0;       //!< task execution time: the controller step alone
  std::int32_t plant_ns = 0;     //!< the plant step (simulation cost, absent on a real robot)
  std::int32_t response_ns = 0;  //!< torque ready − release (latency + measurement read + TET)
  std::int32_t end_ns = 0;       //!< cycle's work done − release (response + plant + record)
  std::int32_t skipped = 0;      //!< periods dropped after this cycle (skip policy)
  float torque[4] = {0, 0, 0, 0};  //!< torque sent to the plant [N m]
  float q[4] = {0, 0, 0, 0};     //!< joint angles the controller was given (after injection) [rad]
  std::int16_t iterations = 0;   //!< optimizer iterations of the step
  std::uint8_t status = 0;       //!< veloce::ControllerStatus of the step
  std::uint8_t flags = 0;        //!< CycleFlag bits
};
static_assert(sizeof(CycleRecord) == 72, "72 B (4 of padding): 60 s at 10 kHz is 43 MB");

//! Saturating conversion into an int32 record field.
constexpr std::int32_t saturate_int32(std::int64_t v) noexcept {
  constexpr std::int64_t hi = std::numeric_limits<std::int32_t>::max();
  constexpr std::int64_t lo = std::numeric_limits<std::int32_t>::min();
  return static_cast<std::int32_t>(v > hi ? hi : (v < lo ? lo : v));
}

//! A nanosecond interval as a record field (±2.1 s, saturating).
constexpr std::int32_t to_record_ns(std::int64_t ns) noexcept { return saturate_int32(ns); }

}  // namespace veloce::harness
