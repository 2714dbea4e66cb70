// The deflection compensation of structural_compliance.hpp: the stiffness, the shift of a
// reference sample, the settings' checks, and what it does in the closed loop on a robot whose
// arms are compliant (the realistic robot's 80 Hz mode, docs/model.md §6.4).
#include <cmath>
#include <memory>

#include <gtest/gtest.h>

#include <veloce/error.hpp>
#include <veloce/ex_fast_nmpc_pd.hpp>
#include <veloce/pd_feedforward.hpp>
#include <veloce/plant.hpp>
#include <veloce/simulation.hpp>
#include <veloce/structural_compliance.hpp>
#include <veloce/trajectory.hpp>

#include "step_allocations.hpp"

namespace veloce {
namespace {

constexpr double kModeHz = 80.0;

TEST(StructuralCompliance, StaticDeflectionIsGravityOverTheStiffness) {
  const Model model;
  const DeflectionCompensation comp(Params{}, kModeHz);
  ASSERT_TRUE(comp.enabled());
  EXPECT_DOUBLE_EQ(comp.stiffness(), joint_stiffness_for_mode(Params{}, kModeHz));
  ReferenceSample at_rest;
  at_rest.X = model.home_pose();
  Vec4 delta;
  ASSERT_TRUE(comp.deflection(at_rest, delta));
  Vec4 gravity;
  ASSERT_EQ(model.inverse_dynamics(at_rest.X, Vec4::Zero(), Vec4::Zero(), gravity), ModelStatus::kOk);
  ASSERT_GT(gravity.norm(), 0.1);  // the rotors carry no weight: the load's gravity is the robot's
  for (int j = 0; j < 4; ++j) EXPECT_NEAR(delta[j], gravity[j] / comp.stiffness(), 1e-12) << j;
}

TEST(StructuralCompliance, StiffnessScalesWithTheSquareOfTheFrequency) {
  EXPECT_NEAR(joint_stiffness_for_mode(Params{}, 160.0) / joint_stiffness_for_mode(Params{}, 80.0), 4.0, 1e-12);
  EXPECT_THROW(joint_stiffness_for_mode(Params{}, 0.0), InvalidArgument);
  EXPECT_THROW(joint_stiffness_for_mode(Params{}, std::nan("")), InvalidArgument);
}

TEST(StructuralCompliance, TheShiftedPoseIsTheMotorSidePoseToFirstOrder) {
  const Model model;
  const PointToPointTrajectory traj = pick_and_place(model, 0.2);
  const DeflectionCompensation comp(Params{}, kModeHz);
  for (double t : {0.05, 0.1, 0.13, 0.31}) {
    const ReferenceSample arm = traj.sample(t);
    const ReferenceSample motor = comp.shifted(traj, t, arm);
    Vec4 delta;
    ASSERT_TRUE(comp.deflection(arm, delta));
    ASSERT_GT(delta.cwiseAbs().maxCoeff(), 1e-5) << t;  // a deflection worth compensating
    EXPECT_LT((motor.q - arm.q - delta).norm(), 1e-15);
    // The pose the encoders read when the motors sit at q + δ: J_m⁻¹ δ to first order in δ.
    Vec4 q_of_shifted_pose;
    ASSERT_EQ(model.inverse_kinematics(motor.X, q_of_shifted_pose), ModelStatus::kOk);
    EXPECT_LT((q_of_shifted_pose - motor.q).norm(), 1e-3 * delta.norm()) << t;
    // δ̇ by the central difference against a finer one.
    const double e = 1e-6;
    Vec4 before, after;
    ASSERT_TRUE(comp.deflection(traj.sample(t - e), before));
    ASSERT_TRUE(comp.deflection(traj.sample(t + e), after));
    const Vec4 rate = (after - before) / (2 * e);
    EXPECT_LT((motor.qd - arm.qd - rate).norm(), 1e-3 * rate.norm() + 1e-9) << t;
    EXPECT_EQ(motor.Xdd, arm.Xdd);  // the arm's acceleration: what the feedforward reads
  }
}

TEST(StructuralCompliance, OffLeavesTheSampleAsItIs) {
  const Model model;
  const PointToPointTrajectory traj = pick_and_place(model, 0.2);
  const DeflectionCompensation off;
  EXPECT_FALSE(off.enabled());
  const ReferenceSample s = traj.sample(0.1);
  const ReferenceSample same = off.shifted(traj, 0.1, s);
  EXPECT_EQ(same.X, s.X);
  EXPECT_EQ(same.q, s.q);
  EXPECT_EQ(same.qd, s.qd);
}

TEST(StructuralCompliance, SettingsRejectAFrequencyOutOfRangeNamingIt) {
  for (double bad : {-1.0, 0.5, 2e4, std::nan(""), HUGE_VAL}) {
    EXPECT_NE(structural_mode_error(bad).find("structural_mode_hz"), std::string::npos) << bad;
    ExFastNmpcPdSettings ex;
    ex.structural_mode_hz = bad;
    EXPECT_NE(ex.validation_error().find("structural_mode_hz"), std::string::npos) << bad;
    EXPECT_THROW(ExFastNmpcPd(Model{}, ex), InvalidArgument) << bad;
    PdFeedforwardSettings ff;
    ff.structural_mode_hz = bad;
    EXPECT_NE(ff.validation_error().find("structural_mode_hz"), std::string::npos) << bad;
    EXPECT_THROW(PdFeedforwardController(Model{}, ff), InvalidArgument) << bad;
  }
  for (double good : {0.0, 1.0, 80.0, 1e4}) EXPECT_EQ(structural_mode_error(good), "") << good;
}

// A fast pick-and-place (0.2 s moves, 2.9 g) on the default robot with the realistic robot's
// arm mode: the true (arm-side) translation error of a run. exact_sensors: exact position and
// velocity instead of the encoders (one count, 3.1e-4 rad, is more than the arms' deflection).
double true_error_mm(Controller& controller, bool exact_sensors) {
  PlantOptions options;
  options.structural_mode_hz = kModeHz;
  options.structural_damping = 0.02;
  if (exact_sensors) {
    options.encoder_counts_per_rev = 0;
    options.velocity = VelocityMeasurement::kExact;
    options.velocity_filter_hz = 0.0;
  }
  Plant plant(Params{}, options);
  const PointToPointTrajectory traj = pick_and_place(Model{}, 0.2);
  SimulationOptions run;
  run.duration = 1.8;
  const SimulationLog log = simulate(controller, traj, plant, run);
  EXPECT_TRUE(log.error.empty()) << log.error;
  return log.metrics.true_rmse_tra_mm;
}

// On exact sensors the compensation is the exact motor-side trajectory of the two-inertia
// robot: PD + FF's arm error drops tenfold (measured 0.083 -> 0.0083 mm). On the encoders it
// does not help PD + FF (measured 0.049 -> 0.071 mm: the shift is below one count, and the PD
// acts on counts), which docs/controllers.md reports; the tuning decides per kind.
TEST(StructuralCompliance, OnExactSensorsCompensationRemovesMostOfTheArmErrorOfPdFeedforward) {
  PdFeedforwardSettings s;
  s.pd.kp = 1700.0;  // the tuned PD + FF's gains (python/veloce_rt/tuned.toml), rounded
  s.pd.kd = 6.2;
  PdFeedforwardController rigid(Model{}, s);
  s.structural_mode_hz = kModeHz;
  PdFeedforwardController compensated(Model{}, s);
  const double e_rigid = true_error_mm(rigid, true), e_comp = true_error_mm(compensated, true);
  EXPECT_LT(e_comp, 0.2 * e_rigid) << e_rigid << " -> " << e_comp;
}

// The observer's estimate resolves the pose below one count: on the encoders the Ex-Fast
// NMPC-PD keeps the gain.
TEST(StructuralCompliance, OnTheEncodersCompensationHalvesTheArmErrorOfExFast) {
  ExFastNmpcPdSettings s;
  ExFastNmpcPd rigid(Model{}, s);
  s.structural_mode_hz = kModeHz;
  ExFastNmpcPd compensated(Model{}, s);
  const double e_rigid = true_error_mm(rigid, false), e_comp = true_error_mm(compensated, false);
  EXPECT_LT(e_comp, 0.5 * e_rigid) << e_rigid << " -> " << e_comp;
}

TEST(StructuralCompliance, CompensatedStepsDoNotAllocate) {
  const PointToPointTrajectory traj = pick_and_place(Model{}, 0.2);
  ExFastNmpcPdSettings ex;
  ex.structural_mode_hz = kModeHz;
  ex.cost.horizon = 5;
  PdFeedforwardSettings ff;
  ff.structural_mode_hz = kModeHz;
  std::unique_ptr<Controller> controllers[] = {std::make_unique<ExFastNmpcPd>(Model{}, ex),
                                               std::make_unique<PdFeedforwardController>(Model{}, ff)};
  for (auto& c : controllers) {
    Plant plant;
    plant.reset(traj.sample(0.0).X);
    const testing::StepAllocations run = testing::count_step_allocations(*c, traj, plant, 500);
    ASSERT_TRUE(run.plant_ok) << c->name();
    EXPECT_EQ(run.allocations, 0) << c->name();
  }
}

}  // namespace
}  // namespace veloce
