// The closed-loop simulation and the metrics of eq. (14)–(16).
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <veloce/classical_nmpc.hpp>
#include <veloce/error.hpp>
#include <veloce/ex_fast_nmpc_pd.hpp>
#include <veloce/pd_controller.hpp>
#include <veloce/pd_feedforward.hpp>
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
  EXPECT_EIGEN_NEAR(log.X_true().row(0).transpose(), traj.sample(0.0).X, 1e-15);
  for (int k = 0; k < log.steps; k += 97) {
    EXPECT_EIGEN_NEAR(log.X_d.row(k).transpose(), traj.sample(log.time(k)).X, 0.0);
    EXPECT_LE(log.tau_applied.row(k).cwiseAbs().maxCoeff(), 8.0);
  }
}

TEST(Simulation, MetricsAreEq14To16) {
  SimulationLog log;
  log.steps = 2;
  log.X_error = LogMatrixF::Zero(2, 4);
  log.q_error = LogMatrixF::Zero(2, 4);
  log.X_d = LogMatrix::Zero(2, 4);
  log.q_d = LogMatrix::Zero(2, 4);
  log.tau_applied = LogMatrixF::Zero(2, 4);
  log.X_error << 3e-3f, 0, 4e-3f, 0.01f, 0, 0, 0, -0.01f;  // errors: 5 mm then 0; α ±0.01 rad
  log.q_error << 0.02f, 0, 0, 0, 0, 0, 0, 0.02f;
  log.X_true_error = log.X_error;
  log.q_true_error = log.q_error;
  const TrackingMetrics m = tracking_metrics(log);
  // The errors are float: exact to 6e-8 of themselves.
  EXPECT_NEAR(m.rmse_tra_mm, std::sqrt((25.0 + 0.0) / 2.0), 1e-6);
  EXPECT_NEAR(m.rmse_rot_deg, 0.01 * 180 / M_PI, 1e-7);
  EXPECT_NEAR(m.rmse_q_deg, 0.02 * 180 / M_PI, 1e-7);
  // Over the first rows only (the solver comparison's window of a longer run), with no copy.
  const TrackingMetrics first = tracking_metrics(log, false, 1);
  EXPECT_NEAR(first.rmse_tra_mm, 5.0, 1e-6);
  EXPECT_NEAR(first.rmse_q_deg, 0.02 * 180 / M_PI, 1e-7);
  EXPECT_EQ(tracking_metrics(log, false, 5).rmse_tra_mm, m.rmse_tra_mm);  // capped at the logged rows
}

// PD that keeps, in double, the encoder readings it was given (what the log stores as q_d − q).
class RecordingPd final : public Controller {
 public:
  explicit RecordingPd(int capacity) { q_seen.reserve(capacity); }
  StepInfo step(const Measurement& m, const Reference& r, double t, Vec4& torque) noexcept override {
    if (q_seen.size() < q_seen.capacity()) q_seen.push_back(m.q);
    return pd.step(m, r, t, torque);
  }
  void reset() noexcept override {
    q_seen.clear();
    pd.reset();
  }
  const char* name() const noexcept override { return "recording pd"; }
  bool faulted() const noexcept override { return pd.faulted(); }
  PdController pd;
  std::vector<Vec4> q_seen;
};

// The log keeps X_d, q_d in double and the measured values as float errors against them:
// X() = X_d − X_error is within float's 2^-24 of the error (plus double rounding of X_d) of
// the double values the loop used, which here are recomputed independently.
TEST(SimulationLog, ReconstructsTheMeasuredPoseAndJointsToFloatPrecisionOfTheError) {
  const Model model;
  const PointToPointTrajectory traj = paper_scenario(model);
  Plant plant;  // encoders, filtered velocity: the measured values differ from the true ones
  SimulationOptions o;
  o.duration = 0.5;
  RecordingPd c(5000);
  const SimulationLog log = simulate(c, traj, plant, o);
  ASSERT_EQ(log.steps, 5000);
  ASSERT_EQ(static_cast<int>(c.q_seen.size()), log.steps);
  const LogMatrix q = log.q(), X = log.X(), X_true = log.X_true(), q_true = log.q_true();
  ASSERT_EQ(X.rows(), log.steps);
  constexpr double kFloat = 0x1p-24, kDouble = 0x1p-52;
  Vec4 X_fk = traj.sample(0.0).X;  // the loop's forward kinematics, warm-started in the same sequence
  double worst_q = 0.0, worst_X = 0.0, largest_error = 0.0;
  for (int k = 0; k < log.steps; ++k) {
    const Vec4 q_exact = c.q_seen[k];
    Vec4 next;
    if (plant.nominal_model().forward_kinematics(q_exact, X_fk, next).status == ModelStatus::kOk) X_fk = next;
    for (int j = 0; j < 4; ++j) {
      const double eq = log.q_d(k, j) - q_exact[j], eX = log.X_d(k, j) - X_fk[j];
      const double bound_q = kFloat * std::abs(eq) + 2 * kDouble * std::abs(log.q_d(k, j));
      const double bound_X = kFloat * std::abs(eX) + 2 * kDouble * std::abs(log.X_d(k, j));
      EXPECT_LE(std::abs(q(k, j) - q_exact[j]), bound_q) << "row " << k << " joint " << j;
      EXPECT_LE(std::abs(X(k, j) - X_fk[j]), bound_X) << "row " << k << " coordinate " << j;
      worst_q = std::max(worst_q, std::abs(q(k, j) - q_exact[j]));
      worst_X = std::max(worst_X, std::abs(X(k, j) - X_fk[j]));
      largest_error = std::max(largest_error, std::abs(eX));
    }
  }
  EXPECT_GT(largest_error, 1e-5);  // a real tracking error was stored, not zeros
  EXPECT_LT(worst_q, 1e-9);  // [rad]: 3e-11 measured, far below one encoder count (1.5e-6 rad)
  EXPECT_LT(worst_X, 1e-9);  // [m, rad]: 7e-12 measured
  EXPECT_GT((X_true - X).cwiseAbs().maxCoeff(), 0.0);  // the true pose is its own column
  EXPECT_TRUE(q_true.allFinite());
  // The desired values are stored as the reference gave them, in double.
  for (int k = 0; k < log.steps; k += 499) {
    EXPECT_EIGEN_NEAR(log.X_d.row(k).transpose(), traj.sample(log.time(k)).X, 0.0);
    EXPECT_EIGEN_NEAR(log.q_d.row(k).transpose(), traj.sample(log.time(k)).q, 0.0);
  }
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
  EXPECT_TRUE(log.X_true().allFinite());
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

// T_e is one setting: a controller built for another period than the plant's is refused before
// the first step, with both periods in the message; a controller without a period runs at any.
TEST(Simulation, RefusesAControllerBuiltForAnotherPeriod) {
  const Model model;
  const PointToPointTrajectory traj = paper_scenario(model);
  const SimulationOptions brief{0.01, true};
  ExFastNmpcPdSettings s;
  s.period = 2e-4;
  ExFastNmpcPd exfast(model, s);
  EXPECT_EQ(exfast.period(), 2e-4);
  Plant plant;  // T_e = 1e-4
  try {
    simulate(exfast, traj, plant, brief);
    ADD_FAILURE() << "a period mismatch ran";
  } catch (const InvalidArgument& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("controller: ", 0), 0u) << what;
    EXPECT_NE(what.find("T_e = 2e-04 s"), std::string::npos) << what;
    EXPECT_NE(what.find("plant's period 1e-04 s"), std::string::npos) << what;
  }
  ClassicalNmpcSettings cs;
  cs.period = 2e-4;
  ClassicalNmpc classical(model, cs);
  EXPECT_EQ(classical.period(), 2e-4);
  EXPECT_THROW(simulate(classical, traj, plant, brief), InvalidArgument);

  // The same controllers on a plant of their period run.
  PlantOptions slow;
  slow.period = 2e-4;
  Plant slow_plant(Params{}, slow);
  const SimulationLog log = simulate(exfast, traj, slow_plant, brief);
  EXPECT_EQ(log.steps, 50);
  EXPECT_TRUE(log.error.empty()) << log.error;
  ExFastNmpcPd default_exfast(model);
  EXPECT_EQ(default_exfast.period(), plant.options().period);
  EXPECT_NO_THROW(simulate(default_exfast, traj, plant, brief));

  // PD and PD + feedforward have no period of their own (0).
  PdController pd;
  PdFeedforwardController pd_ff(model);
  EXPECT_EQ(pd.period(), 0.0);
  EXPECT_EQ(pd_ff.period(), 0.0);
  EXPECT_NO_THROW(simulate(pd, traj, slow_plant, brief));
  EXPECT_NO_THROW(simulate(pd_ff, traj, slow_plant, brief));
}

// A controller in kFault outputs zero torque (latched), so the run goes on uncontrolled: the log
// says so (reliability, round two), with the first fault's time and a reason, and a run without
// a fault says nothing and is unchanged.
TEST(Simulation, AFaultedControllerIsRecordedWithItsFirstTimeAndAReason) {
  const PointToPointTrajectory traj = paper_scenario(Model{});
  PdSettings s;
  s.max_joint_velocity = 0.001;  // every real motion reads as an implausible velocity
  PdController faulting(s);
  Plant plant;
  const SimulationLog log = simulate(faulting, traj, plant, SimulationOptions{0.5, true});
  ASSERT_TRUE(log.faulted);
  EXPECT_TRUE(log.error.empty()) << "a fault does not stop the run: " << log.error;
  EXPECT_EQ(log.simulated_steps, 5000);
  const int faults = log.metrics.status_counts[static_cast<std::size_t>(ControllerStatus::kFault)];
  EXPECT_GT(faults, 4000);
  int first = -1;
  for (int k = 0; k < log.steps && first < 0; ++k) {
    if (log.status[k] == static_cast<std::int8_t>(ControllerStatus::kFault)) first = k;
  }
  ASSERT_GE(first, 0);
  EXPECT_EQ(log.fault_time, log.time(first));
  EXPECT_NE(log.fault_reason.find("controller fault at t = "), std::string::npos) << log.fault_reason;
  EXPECT_NE(log.fault_reason.find("(step " + std::to_string(first) + ")"), std::string::npos) << log.fault_reason;
  EXPECT_NE(log.fault_reason.find(std::to_string(faults) + " of 5000 steps"), std::string::npos) << log.fault_reason;
  // The reason names the limit the reading exceeded, with both values (Controller::plausibility_limits).
  EXPECT_NE(log.fault_reason.find("exceeds the controller's max_joint_velocity = 0.001 rad/s"), std::string::npos)
      << log.fault_reason;
  EXPECT_EQ(faulting.plausibility_limits().max_joint_velocity, 0.001);
  EXPECT_EQ(faulting.plausibility_limits().max_joint_angle, s.max_joint_angle);

  PdSettings tiny_angle;
  tiny_angle.max_joint_angle = 1e-300;  // below the home pose's joint angles: a fault at step 0
  PdController angle_faulting(tiny_angle);
  Plant plant2;
  const SimulationLog by_angle = simulate(angle_faulting, traj, plant2, SimulationOptions{0.01, true});
  ASSERT_TRUE(by_angle.faulted);
  EXPECT_NE(by_angle.fault_reason.find("(step 0): the measured joint angle max |q| = "), std::string::npos) << by_angle.fault_reason;
  EXPECT_NE(by_angle.fault_reason.find("exceeds the controller's max_joint_angle = 1e-300 rad"), std::string::npos)
      << by_angle.fault_reason;

  PdController pd;
  Plant fresh;
  const SimulationLog ok = simulate(pd, traj, fresh, SimulationOptions{0.5, true});
  EXPECT_FALSE(ok.faulted);
  EXPECT_TRUE(std::isnan(ok.fault_time));
  EXPECT_TRUE(ok.fault_reason.empty());
}

}  // namespace
}  // namespace veloce
