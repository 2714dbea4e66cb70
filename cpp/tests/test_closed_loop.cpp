// run_closed_loop (closed_loop.hpp), the one closed loop of simulate(), the harness and the
// benchmarks: the order of its stages, the trip and what it withholds, the fault latch, a
// hook that ends the loop, the loop without a plant, and no allocation in any of it.

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include <veloce/closed_loop.hpp>
#include <veloce/model.hpp>
#include <veloce/pd_controller.hpp>
#include <veloce/plant.hpp>
#include <veloce/trajectory.hpp>

#include "alloc_counter.hpp"

namespace {

using namespace veloce;

// Counts each hook and checks that they come in the documented order within every period.
struct Counting : ClosedLoopHooks {
  double period = 1e-4;
  long releases = 0, measured_calls = 0, stepped_calls = 0, tripped_calls = 0, applying_calls = 0, applied_calls = 0;
  long stop_after = -1;   // applied() returns false in this period
  long nan_period = -1;   // measured() gives the controller a NaN in this period
  bool in_order = true;
  Vec4 tripped_torque = Vec4::Constant(1.0);
  double max_seen_error = 0.0;  // the largest |q_d - q| of an applied period (the drives' reading)

  double release(long k) noexcept {
    in_order &= releases == k;
    ++releases;
    return static_cast<double>(k) * period;
  }
  void measured(ClosedLoopPeriod& p) noexcept {
    in_order &= measured_calls++ == p.k;
    if (p.k == nan_period) p.seen.q[1] = std::numeric_limits<double>::quiet_NaN();
  }
  void stepped(ClosedLoopPeriod& p) noexcept { in_order &= stepped_calls++ == p.k; }
  void tripped(const ClosedLoopPeriod& p, const FollowingErrorTrip&) noexcept {
    ++tripped_calls;
    tripped_torque = p.torque;
  }
  void applying(const ClosedLoopPeriod& p) noexcept {
    in_order &= applying_calls++ == p.k;
    max_seen_error = std::max(max_seen_error, (p.reference.q - p.measured.q).cwiseAbs().maxCoeff());
  }
  bool applied(const ClosedLoopPeriod& p) noexcept {
    in_order &= applied_calls++ == p.k;
    return p.k != stop_after;
  }
};

struct Rig {
  Model model;
  PointToPointTrajectory reference = paper_scenario(model);
  PlantOptions options;
  Plant plant;
  PdController controller;

  explicit Rig(double limit, double drive_torque = 8.0) : options(make(limit, drive_torque)), plant(Params{}, options) {
    plant.reset(reference.sample(0.0).X, Vec4::Zero());
  }
  static PlantOptions make(double limit, double drive_torque) {
    PlantOptions o;
    o.following_error_limit = limit;
    o.torque_limit = drive_torque;
    return o;
  }
};

}  // namespace

TEST(ClosedLoop, RunsEveryPeriodInOrderWithoutAllocating) {
  Rig rig(std::numeric_limits<double>::infinity());
  Counting hooks;
  ClosedLoopEnd end;
  long allocations = -1;
  {
    veloce::testing::AllocationCounter counter;
    end = run_closed_loop(rig.controller, &rig.plant, rig.reference, 2000, hooks);
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_TRUE(hooks.in_order);
  EXPECT_EQ(end.periods, 2000);
  EXPECT_FALSE(end.stopped);
  EXPECT_FALSE(end.trip.tripped());
  EXPECT_EQ(end.fault_period, -1);
  EXPECT_EQ(hooks.applied_calls, 2000);
  EXPECT_EQ(hooks.tripped_calls, 0);
  EXPECT_NEAR(rig.plant.time(), 0.2, 1e-9);  // stepped once a period
}

TEST(ClosedLoop, TheTripWithholdsTheTorqueAndEndsTheLoop) {
  Rig rig(0.02, 0.3);  // drives too weak to hold the plate: the error grows past 0.02 rad
  Counting hooks;
  ClosedLoopEnd end;
  long allocations = -1;
  {
    veloce::testing::AllocationCounter counter;
    end = run_closed_loop(rig.controller, &rig.plant, rig.reference, 10000, hooks);
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0);
  ASSERT_TRUE(end.trip.tripped());
  EXPECT_GT(end.trip.period, 0);
  EXPECT_EQ(end.periods, end.trip.period);  // the tripping period is not applied
  EXPECT_DOUBLE_EQ(end.trip.time, static_cast<double>(end.trip.period) * hooks.period);
  EXPECT_GT(end.trip.following_error, 0.02);
  EXPECT_DOUBLE_EQ(end.trip.limit, 0.02);
  EXPECT_GE(end.trip.joint, 0);
  EXPECT_LE(end.trip.joint, 3);
  EXPECT_EQ(hooks.tripped_calls, 1);
  EXPECT_EQ(hooks.tripped_torque, Vec4::Zero());
  EXPECT_EQ(hooks.stepped_calls, end.trip.period + 1);  // the controller did step in it
  EXPECT_EQ(hooks.applying_calls, end.trip.period);
  EXPECT_LE(hooks.max_seen_error, 0.02);  // every applied period was within the limit
  EXPECT_NEAR(rig.plant.time(), static_cast<double>(end.trip.period) * hooks.period, 1e-9);
}

TEST(ClosedLoop, TheTripWatchesTheDrivesReadingNotWhatTheControllerWasGiven) {
  Rig rig(0.02);  // a strong PD follows well within the limit
  Counting hooks;
  hooks.nan_period = 100;  // the controller is given a NaN: it faults, the drives do not trip
  // 5 ms of the safe torque off after the fault: too short for the plate to sag 0.02 rad.
  const ClosedLoopEnd end = run_closed_loop(rig.controller, &rig.plant, rig.reference, 150, hooks);
  EXPECT_FALSE(end.trip.tripped());
  EXPECT_EQ(end.periods, 150);
  EXPECT_EQ(end.fault_period, 100);  // latched once, at the first fault; the loop went on
  EXPECT_DOUBLE_EQ(end.fault_time, 100 * hooks.period);
  EXPECT_TRUE(std::isnan(end.fault_measurement.q[1]));
}

TEST(ClosedLoop, AHookEndsTheLoopAfterItsPeriod) {
  Rig rig(std::numeric_limits<double>::infinity());
  Counting hooks;
  hooks.stop_after = 41;
  const ClosedLoopEnd end = run_closed_loop(rig.controller, &rig.plant, rig.reference, 300, hooks);
  EXPECT_TRUE(end.stopped);
  EXPECT_EQ(end.periods, 42);
  EXPECT_EQ(hooks.releases, 42);
}

TEST(ClosedLoop, WithoutAPlantTheControllerSeesZerosAndNothingTrips) {
  Rig rig(0.02);
  struct Zeros : ClosedLoopHooks {
    bool zeros = true;
    double release(long) noexcept { return 0.0; }
    void measured(ClosedLoopPeriod& p) noexcept { zeros &= p.seen.q.isZero() && p.seen.qd.isZero(); }
  } hooks;
  const ClosedLoopEnd end = run_closed_loop(rig.controller, nullptr, rig.reference, 50, hooks);
  EXPECT_TRUE(hooks.zeros);
  EXPECT_EQ(end.periods, 50);
  EXPECT_FALSE(end.trip.tripped());
}

TEST(FollowingErrorTripCheck, IsOffWithoutALimitAndIgnoresNaN) {
  PlantOptions o;
  const Vec4 q_d(0.1, 0.2, 0.3, 0.4);
  Vec4 q = q_d;
  q[2] += 0.5;
  EXPECT_FALSE(following_error_trip(o, q_d, q).tripped());  // PlantOptions{}: no limit
  o.following_error_limit = 0.1;
  const FollowingErrorTrip trip = following_error_trip(o, q_d, q);
  ASSERT_TRUE(trip.tripped());
  EXPECT_EQ(trip.joint, 2);
  EXPECT_NEAR(trip.following_error, 0.5, 1e-15);
  EXPECT_EQ(trip.limit, 0.1);
  EXPECT_EQ(trip.period, -1);  // the loop's to set
  q[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(following_error_trip(o, q_d, q).tripped());
  q = q_d;
  q[0] += 0.05;  // within the limit
  EXPECT_FALSE(following_error_trip(o, q_d, q).tripped());
}
