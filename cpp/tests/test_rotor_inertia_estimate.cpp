// The rotor-inertia estimate of rotor_inertia_estimate.hpp: it recovers an inertia error from the
// offset it causes, stays bounded and finite on bad input, is checked as a setting, and in the
// closed loop it learns a robot's heavier rotors and lowers the error at speed.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include <veloce/error.hpp>
#include <veloce/ex_fast_nmpc_pd.hpp>
#include <veloce/plant.hpp>
#include <veloce/rotor_inertia_estimate.hpp>
#include <veloce/simulation.hpp>
#include <veloce/trajectory.hpp>

#include "step_allocations.hpp"

namespace veloce {
namespace {

constexpr double kPeriod = 1e-4;
constexpr double kInertia = 0.041;

// A reference joint velocity that accelerates and brakes in turn (q̈ of 60-200 rad/s²).
Vec4 reference_velocity(int k) {
  const double t = k * kPeriod;
  return Vec4(std::sin(20 * t), 0.5 * std::sin(31 * t + 1), std::cos(17 * t), 0.8 * std::sin(25 * t + 2));
}

Mat4 some_input_gain() {
  Mat4 B;
  B << 2.0, 0.3, 0.1, 0.0, 0.2, 1.5, 0.0, 0.1, 0.0, 0.4, 1.8, 0.2, 5.0, -4.0, 3.0, 40.0;  // α's row in rad
  return B;
}

TEST(RotorInertiaEstimate, RecoversTheInertiaErrorFromTheOffsetItCauses) {
  const double theta_true = 0.08;
  RotorInertiaEstimate estimate(3.0, kPeriod, kInertia);
  ASSERT_TRUE(estimate.enabled());
  const Mat4 B = some_input_gain();
  // The offset the observer would see: what the rotors miss beyond the estimate's own offset.
  Vec4 last_qd = reference_velocity(0);
  for (int k = 0; k < 20000; ++k) {  // 2 s
    const Vec4 qd = reference_velocity(k);
    const Vec4 u = -kInertia * (qd - last_qd) / kPeriod;
    const Vec4 missed = (theta_true - estimate.inertia_error()) * (B * u);
    estimate.update(B, missed, reference_velocity(k + 1));
    last_qd = qd;
  }
  EXPECT_NEAR(estimate.inertia_error(), theta_true, 0.005);
  // The offset of the last update: θ B u with u from the last two reference velocities given.
  const Vec4 u = -kInertia * (reference_velocity(20000) - reference_velocity(19999)) / kPeriod;
  EXPECT_LT((estimate.acceleration_offset() - estimate.inertia_error() * (B * u)).norm(), 1e-9 * (B * u).norm() + 1e-12);
}

TEST(RotorInertiaEstimate, OffDoesNothingAndResetForgets) {
  RotorInertiaEstimate off(0.0, kPeriod, kInertia);
  EXPECT_FALSE(off.enabled());
  for (int k = 0; k < 10; ++k) off.update(some_input_gain(), Vec4::Constant(5.0), reference_velocity(k));
  EXPECT_EQ(off.inertia_error(), 0.0);
  EXPECT_EQ(off.acceleration_offset(), Vec4::Zero());

  RotorInertiaEstimate on(10.0, kPeriod, kInertia);
  for (int k = 0; k < 100; ++k) on.update(some_input_gain(), Vec4::Constant(5.0), reference_velocity(k));
  ASSERT_NE(on.inertia_error(), 0.0);
  on.reset();
  EXPECT_EQ(on.inertia_error(), 0.0);
  EXPECT_EQ(on.acceleration_offset(), Vec4::Zero());
}

TEST(RotorInertiaEstimate, StaysBoundedAndFiniteOnBadInput) {
  RotorInertiaEstimate estimate(10.0, kPeriod, kInertia);
  const Mat4 B = some_input_gain();
  for (int k = 0; k < 5000; ++k) estimate.update(B, Vec4::Constant(-1e6) * ((k % 7) - 3), reference_velocity(k));
  EXPECT_LE(std::abs(estimate.inertia_error()), RotorInertiaEstimate::kMaxError);
  const double before = estimate.inertia_error();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  estimate.update(B, Vec4::Constant(nan), reference_velocity(5000));
  EXPECT_EQ(estimate.inertia_error(), before);
  EXPECT_TRUE(estimate.acceleration_offset().allFinite());
  estimate.update(Mat4::Zero(), Vec4::Ones(), reference_velocity(5001));  // singular B
  EXPECT_TRUE(std::isfinite(estimate.inertia_error()));
  EXPECT_TRUE(estimate.acceleration_offset().allFinite());
}

TEST(RotorInertiaEstimate, SettingsRejectABadRateNamingIt) {
  for (double bad : {-1.0, std::nan(""), HUGE_VAL, 1e3}) {  // 1e3 Hz: above the observer's bandwidth
    ExFastNmpcPdSettings s;
    s.observer.inertia_adaptation_hz = bad;
    EXPECT_NE(s.validation_error().find("inertia_adaptation_hz"), std::string::npos) << bad;
    EXPECT_THROW(ExFastNmpcPd(Model{}, s), InvalidArgument) << bad;
  }
  ExFastNmpcPdSettings without_offset;
  without_offset.observer.inertia_adaptation_hz = 1.0;
  without_offset.observer.estimate_disturbance = false;
  EXPECT_NE(without_offset.validation_error().find("inertia_adaptation_hz"), std::string::npos);
  for (double good : {0.0, 0.3, 10.0}) {
    ExFastNmpcPdSettings s;
    s.observer.inertia_adaptation_hz = good;
    EXPECT_EQ(s.validation_error(), "") << good;
  }
}

// 0.2 s pick-and-place moves (2.9 g) on a robot whose rotors are 10 % heavier than the model's,
// with the encoders: the estimate converges near the error, and the true translation error drops.
struct LoopOutcome {
  double true_rmse_tra_mm;
  double inertia_error;
};

LoopOutcome run_heavy_rotors(double rate_hz) {
  Params truth;
  truth.actuator_inertia *= 1.10;
  Plant plant(truth, PlantOptions{});
  ExFastNmpcPdSettings s;
  s.observer.inertia_adaptation_hz = rate_hz;
  ExFastNmpcPd controller(Model{}, s);
  const PointToPointTrajectory traj = pick_and_place(Model{}, 0.2);
  SimulationOptions run;
  run.duration = 1.8;
  const SimulationLog log = simulate(controller, traj, plant, run);
  EXPECT_TRUE(log.error.empty()) << log.error;
  return {log.metrics.true_rmse_tra_mm, controller.inertia_estimate().inertia_error()};
}

TEST(RotorInertiaEstimate, InTheLoopItLearnsHeavierRotorsAndLowersTheError) {
  const LoopOutcome fixed = run_heavy_rotors(0.0), adapted = run_heavy_rotors(3.0);
  EXPECT_EQ(fixed.inertia_error, 0.0);
  EXPECT_NEAR(adapted.inertia_error, 0.10, 0.04);
  EXPECT_LT(adapted.true_rmse_tra_mm, 0.9 * fixed.true_rmse_tra_mm) << fixed.true_rmse_tra_mm << " -> " << adapted.true_rmse_tra_mm;
}

TEST(RotorInertiaEstimate, StepsWithTheEstimateDoNotAllocate) {
  const PointToPointTrajectory traj = pick_and_place(Model{}, 0.2);
  for (int horizon : {1, 5}) {
    ExFastNmpcPdSettings s;
    s.observer.inertia_adaptation_hz = 3.0;
    s.cost.horizon = horizon;
    ExFastNmpcPd controller(Model{}, s);
    Plant plant;
    plant.reset(traj.sample(0.0).X);
    const testing::StepAllocations run = testing::count_step_allocations(controller, traj, plant, 500);
    ASSERT_TRUE(run.plant_ok) << horizon;
    EXPECT_EQ(run.allocations, 0) << horizon;
  }
}

}  // namespace
}  // namespace veloce
