// The drive model of drive_model.hpp: it delays and lags a command as the plant's drive does, its
// settings are checked, and in the loop the observer that predicts with it tracks the realistic
// robot's true state better than the one that predicts with the command just computed.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include <veloce/drive_model.hpp>
#include <veloce/error.hpp>
#include <veloce/ex_fast_nmpc_pd.hpp>
#include <veloce/plant.hpp>
#include <veloce/trajectory.hpp>

#include "step_allocations.hpp"

namespace veloce {
namespace {

constexpr double kPeriod = 1e-4;

TEST(DriveModel, DelaysByWholePeriods) {
  for (int delay : {0, 1, 2, 4}) {
    DriveModel drive(delay, 0.0, kPeriod);
    for (int k = 0; k < 10; ++k) {
      const Vec4 delivered = drive.advance(Vec4::Constant(k + 1.0));
      const double expected = k >= delay ? k + 1.0 - delay : 0.0;  // at rest before the first command
      EXPECT_EQ(delivered, Vec4::Constant(expected)) << "delay " << delay << " period " << k;
    }
  }
}

TEST(DriveModel, TheLagsMeanIsTheIntegralOfItsExactResponse) {
  const double bandwidth = 1000.0, w = 2.0 * M_PI * bandwidth;
  DriveModel drive(0, bandwidth, kPeriod);
  // A step of 2 N m from rest: c(t) = 2 (1 − e^{−ωt}); the mean over period k is its integral / T.
  for (int k = 0; k < 5; ++k) {
    const double t0 = k * kPeriod, t1 = t0 + kPeriod;
    const double integral = 2.0 * (kPeriod + (std::exp(-w * t1) - std::exp(-w * t0)) / w);
    EXPECT_NEAR(drive.advance(Vec4::Constant(2.0))[0], integral / kPeriod, 1e-12) << k;
  }
  // Held long enough, it delivers the command.
  for (int k = 0; k < 200; ++k) drive.advance(Vec4::Constant(2.0));
  EXPECT_NEAR(drive.advance(Vec4::Constant(2.0))[3], 2.0, 1e-12);
  drive.reset();
  EXPECT_LT(drive.advance(Vec4::Constant(2.0))[1], 1.0);  // from rest again
}

TEST(DriveModel, SettingsRejectABadDelayOrBandwidthNamingIt) {
  for (int bad : {-1, kMaxDriveDelayPeriods + 1}) {
    ExFastNmpcPdSettings s;
    s.observer.drive_delay_periods = bad;
    EXPECT_NE(s.validation_error().find("drive_delay_periods"), std::string::npos) << bad;
    EXPECT_THROW(ExFastNmpcPd(Model{}, s), InvalidArgument) << bad;
  }
  for (double bad : {-1.0, std::nan(""), HUGE_VAL}) {
    ExFastNmpcPdSettings s;
    s.observer.drive_torque_bandwidth_hz = bad;
    EXPECT_NE(s.validation_error().find("drive_torque_bandwidth_hz"), std::string::npos) << bad;
  }
  ExFastNmpcPdSettings defaults;  // the realistic robot's datasheet values
  EXPECT_EQ(defaults.observer.drive_delay_periods, 1);
  EXPECT_EQ(defaults.observer.drive_torque_bandwidth_hz, PlantOptions::realistic().torque_bandwidth_hz);
  EXPECT_TRUE(PlantOptions::realistic().one_period_delay);
  EXPECT_FALSE(defaults.observer.drive_model);
}

// The realistic robot (seed 3) with rigid arms and exact lengths, so that the observer's target,
// the forward kinematics of the motors, is the true pose: the RMS of the observer's one-period
// prediction against the true translation velocity [m/s] and position [m].
struct Tracking {
  double velocity_rms;
  double pose_rms;
};

// quiet: also exact encoders and no cogging, ripple or Stribeck friction, the noise that the
// drive model does not address and that otherwise dominates the prediction error.
Tracking observer_tracking(bool drive_model, bool quiet) {
  PlantOptions options = PlantOptions::realistic(3);
  options.structural_mode_hz = 0.0;
  options.length_tolerance = 0.0;
  if (quiet) {
    options.encoder_counts_per_rev = 0;
    options.cogging_torque = 0.0;
    options.torque_ripple = 0.0;
    options.stribeck_friction.setZero();
  }
  Plant plant(Params{}, options);
  ExFastNmpcPdSettings s;
  s.observer.drive_model = drive_model;
  ExFastNmpcPd controller(Model{}, s);
  const PointToPointTrajectory traj = pick_and_place(Model{}, 0.25);
  plant.reset(traj.sample(0.0).X);
  double velocity2 = 0.0, pose2 = 0.0;
  const int steps = 12000;  // 1.2 s: two and a half moves at 1.9 g
  for (int k = 0; k < steps; ++k) {
    const Measurement m{plant.measured_position(), plant.measured_velocity()};
    Vec4 torque;
    EXPECT_NE(controller.step(m, traj, k * kPeriod, torque).status, ControllerStatus::kFault);
    EXPECT_EQ(plant.step(torque).status, ModelStatus::kOk);
    // After the step the observer holds its prediction of the state the plant has now reached.
    velocity2 += (controller.observer().velocity() - plant.pose_velocity()).head<3>().squaredNorm();
    pose2 += (controller.observer().pose() - plant.pose()).head<3>().squaredNorm();
  }
  return {std::sqrt(velocity2 / steps), std::sqrt(pose2 / steps)};
}

TEST(DriveModel, TheObserverWithItTracksTheRealisticRobotBetter) {
  // Measured with the fast gradient box QP: 1.57e-4 -> 1.06e-4 m/s and 2.0e-7 -> 1.4e-7 m.
  const Tracking rigid = observer_tracking(false, true), drive = observer_tracking(true, true);
  EXPECT_LT(drive.velocity_rms, 0.8 * rigid.velocity_rms) << rigid.velocity_rms << " -> " << drive.velocity_rms;
  EXPECT_LT(drive.pose_rms, 0.8 * rigid.pose_rms) << rigid.pose_rms << " -> " << drive.pose_rms;
  // With the encoders' counts and the motors' ripple the two are within the noise of this
  // comparison (measured: −1 % with the fast gradient box QP, +4 % with its active-set phase, on
  // the velocity): docs/controllers.md, "The drive model". Within 10 %: it breaks nothing.
  const Tracking rigid_full = observer_tracking(false, false), drive_full = observer_tracking(true, false);
  EXPECT_LT(drive_full.velocity_rms, 1.1 * rigid_full.velocity_rms);
  EXPECT_LT(drive_full.pose_rms, 1.1 * rigid_full.pose_rms);
}

TEST(DriveModel, StepsWithItAndTheEncoderStartDoNotAllocate) {
  const PointToPointTrajectory traj = pick_and_place(Model{}, 0.2);
  for (bool encoders : {false, true}) {
    ExFastNmpcPdSettings s;
    s.observer.drive_model = true;
    s.observer.start_from_encoders = encoders;
    s.observer.compensate_delay = true;
    ExFastNmpcPd controller(Model{}, s);
    Plant plant(Params{}, PlantOptions::realistic(1));
    plant.reset(traj.sample(0.0).X);
    const testing::StepAllocations run = testing::count_step_allocations(controller, traj, plant, 500);
    ASSERT_TRUE(run.torques_finite && run.plant_ok) << encoders;
    EXPECT_EQ(run.allocations, 0) << encoders;
  }
}

}  // namespace
}  // namespace veloce
