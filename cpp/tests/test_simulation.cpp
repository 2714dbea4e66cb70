// The closed-loop simulation and the metrics of eq. (14)–(16).
#include <cmath>

#include <gtest/gtest.h>

#include <veloce/error.hpp>
#include <veloce/pd_controller.hpp>
#include <veloce/simulation.hpp>
#include <veloce/trajectory.hpp>

#include "eigen_testing.hpp"

namespace veloce {
namespace {

TEST(Simulation, RunsTheRequestedDurationAndLogsConsistently) {
  const Model model;
  const PointToPointTrajectory traj = paper_scenario(model);
  PdController pd;
  Plant plant;
  SimulationOptions o;
  o.duration = 0.25;
  const SimulationLog log = simulate(pd, traj, plant, o);
  EXPECT_EQ(log.steps, 2500);
  EXPECT_TRUE(log.error.empty());
  EXPECT_NEAR(log.time(log.steps - 1), 0.2499, 1e-12);
  EXPECT_EIGEN_NEAR(log.X_true.row(0).transpose(), traj.sample(0.0).X, 1e-15);
  for (int k = 0; k < log.steps; k += 97) {
    EXPECT_EIGEN_NEAR(log.X_d.row(k).transpose(), traj.sample(log.time(k)).X, 0.0);
    EXPECT_LE(log.tau_applied.row(k).cwiseAbs().maxCoeff(), 8.0);
  }
}

TEST(Simulation, MetricsAreEq14To16) {
  SimulationLog log;
  log.steps = 2;
  log.X = LogMatrix::Zero(2, 4);
  log.q = LogMatrix::Zero(2, 4);
  log.X_d = LogMatrix::Zero(2, 4);
  log.q_d = LogMatrix::Zero(2, 4);
  log.tau_applied = LogMatrixF::Zero(2, 4);
  log.X << 3e-3, 0, 4e-3, 0.01, 0, 0, 0, -0.01;  // errors: 5 mm then 0; α ±0.01 rad
  log.q << 0.02, 0, 0, 0, 0, 0, 0, 0.02;
  log.X_true = log.X;
  log.q_true = log.q;
  const TrackingMetrics m = tracking_metrics(log);
  EXPECT_NEAR(m.rmse_tra_mm, std::sqrt((25.0 + 0.0) / 2.0), 1e-12);
  EXPECT_NEAR(m.rmse_rot_deg, 0.01 * 180 / M_PI, 1e-12);
  EXPECT_NEAR(m.rmse_q_deg, 0.02 * 180 / M_PI, 1e-12);
}

// A controller that drives the robot out of its workspace.
class Runaway final : public Controller {
 public:
  StepInfo step(const Measurement&, const Reference&, double, Vec4& torque) noexcept override {
    torque = Vec4::Constant(-100.0);
    return {};
  }
  void reset() noexcept override {}
  const char* name() const noexcept override { return "runaway"; }
  bool faulted() const noexcept override { return false; }
};

TEST(Simulation, APlantFailureEndsTheRunWithAReason) {
  const PointToPointTrajectory traj = paper_scenario(Model{});
  Runaway c;
  Plant plant(Params{}, PlantOptions::ideal());
  const SimulationLog log = simulate(c, traj, plant);
  EXPECT_LT(log.steps, 130000);
  EXPECT_NE(log.error.find("plant stopped"), std::string::npos);
  EXPECT_TRUE(log.X_true.topRows(log.steps).allFinite());
}

TEST(Simulation, RejectsBadDurations) {
  const PointToPointTrajectory traj = paper_scenario(Model{});
  PdController pd;
  Plant plant;
  SimulationOptions o;
  o.duration = NAN;
  EXPECT_NO_THROW(simulate(pd, traj, plant, SimulationOptions{0.01, true}));
  o.duration = 1e9;
  EXPECT_THROW(simulate(pd, traj, plant, o), InvalidArgument);
  SimulationLog empty;
  EXPECT_THROW(tracking_metrics(empty), InvalidArgument);
}

}  // namespace
}  // namespace veloce
