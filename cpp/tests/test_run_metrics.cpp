// RunMetricsAccumulator: each metric on hand-made samples, and simulate()'s metrics against
// the same figures computed from its full log.
#include <cmath>

#include <gtest/gtest.h>

#include <veloce/error.hpp>
#include <veloce/pd_controller.hpp>
#include <veloce/run_metrics.hpp>
#include <veloce/simulation.hpp>
#include <veloce/trajectory.hpp>

#include "alloc_counter.hpp"

namespace veloce {
namespace {

RunSample zero_sample() {
  RunSample s;
  for (Vec4* v : {&s.X_d, &s.X_measured, &s.X_true, &s.q_d, &s.q_measured, &s.q_true, &s.qd_true, &s.tau,
                  &s.tau_applied}) {
    v->setZero();
  }
  return s;
}

TEST(RunMetrics, EachFigureOnHandMadeSamples) {
  RunMetricsSettings settings;
  settings.saturation_torque = 8.0;
  settings.motor_constant = 2.0;
  RunMetricsAccumulator acc(0.5, settings);
  RunSample a = zero_sample();
  a.X_d = Vec4(3e-3, 4e-3, 0.0, 0.0);  // measured error 5 mm
  a.X_true = Vec4(0.0, 0.0, 0.0, -0.1);  // true error 5 mm, 0.1 rad
  a.q_d = Vec4(0.0, 0.0, 0.0, 0.0);
  a.q_true = Vec4(0.3, 0.0, 0.4, 0.0);   // true joint error norm 0.5 rad
  a.tau = Vec4(1.0, -8.0, 0.0, 0.0);     // at the limit
  a.tau_applied = Vec4(2.0, 0.0, 0.0, 0.0);
  a.qd_true = Vec4(-3.0, 1.0, 0.0, 0.0);
  RunSample b = zero_sample();
  b.X_d = a.X_d;
  b.X_measured = a.X_d;  // no measured error
  b.X_true = a.X_d;
  b.tau = Vec4(3.0, -8.0, 0.0, -2.0);  // Δτ = (2, 0, 0, -2)
  acc.add(a);
  acc.add(b);
  const RunMetrics m = acc.result();
  EXPECT_EQ(m.steps, 2);
  EXPECT_DOUBLE_EQ(m.duration_s, 1.0);
  EXPECT_NEAR(m.rmse_tra_mm, std::sqrt(25.0 / 2), 1e-12);
  EXPECT_NEAR(m.true_rmse_tra_mm, std::sqrt(25.0 / 2), 1e-12);
  EXPECT_NEAR(m.max_err_tra_mm, 5.0, 1e-12);
  EXPECT_NEAR(m.true_rmse_rot_deg, 0.1 * 180 / M_PI / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(m.rmse_rot_deg, 0.0, 1e-15);
  EXPECT_NEAR(m.max_err_rot_deg, 0.1 * 180 / M_PI, 1e-12);
  EXPECT_NEAR(m.true_rmse_q_deg, 0.5 * 180 / M_PI / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(m.max_err_q_deg, 0.5 * 180 / M_PI, 1e-12);
  EXPECT_NEAR(m.chatter_rms_nm, std::sqrt(8.0 / 4.0), 1e-12);  // one difference, 4 joints
  EXPECT_NEAR(m.torque_tv_nm_per_s, 4.0 / 1.0, 1e-12);
  EXPECT_NEAR(m.saturation_share, 1.0, 0.0);
  EXPECT_NEAR(m.max_abs_torque_nm, 8.0, 0.0);
  EXPECT_NEAR(m.energy_mech_j, 2.0 * 3.0 * 0.5, 1e-12);  // |τ q̇| T
  EXPECT_NEAR(m.energy_elec_j, 4.0 / 4.0 * 0.5, 1e-12);  // τ²/k_m² T
  b.tau[1] = -7.9;
  RunMetricsAccumulator c(0.5, settings);
  c.add(b);
  EXPECT_EQ(c.result().saturation_share, 0.0);
  EXPECT_EQ(RunMetricsAccumulator(1e-4).result().steps, 0);
}

TEST(RunMetrics, RejectsBadSettings) {
  RunMetricsSettings s;
  s.motor_constant = 0.0;
  EXPECT_NE(s.validation_error().find("motor_constant"), std::string::npos);
  EXPECT_THROW(RunMetricsAccumulator(1e-4, s), InvalidArgument);
  s = RunMetricsSettings{};
  s.saturation_torque = -1.0;
  EXPECT_THROW(RunMetricsAccumulator(1e-4, s), InvalidArgument);
  EXPECT_THROW(RunMetricsAccumulator(0.0), InvalidArgument);
}

TEST(RunMetrics, AddDoesNotAllocate) {
  RunMetricsAccumulator acc(1e-4);
  RunSample s = zero_sample();
  testing::AllocationCounter counter;
  for (int k = 0; k < 100; ++k) {
    s.tau[0] = k;
    acc.add(s);
  }
  const RunMetrics m = acc.result();
  EXPECT_EQ(counter.count(), 0);
  EXPECT_EQ(m.steps, 100);
}

TEST(RunMetrics, SimulateAgreesWithItsFullLog) {
  const Model model;
  const PointToPointTrajectory traj = paper_scenario(model);
  PdController pd;
  for (bool ideal_sensors : {false, true}) {
    PlantOptions po;
    if (ideal_sensors) {  // exact q̇: the log's velocity is the true one, so energy can be checked
      po.encoder_counts_per_rev = 0;
      po.velocity = VelocityMeasurement::kExact;
      po.velocity_filter_hz = 0.0;
    }
    Plant plant(Params{}, po);
    SimulationOptions o;
    o.duration = 1.2;
    const SimulationLog log = simulate(pd, traj, plant, o);
    const RunMetrics& m = log.metrics;
    ASSERT_EQ(m.steps, log.steps);
    // The log keeps the tracking errors as float (6e-8 of each error): the RMSE of its rows agrees
    // with the double accumulation of the loop to float's relative resolution.
    const double kFloatError = 2e-7;
    const TrackingMetrics meas = tracking_metrics(log, false), tru = tracking_metrics(log, true);
    EXPECT_NEAR(m.rmse_tra_mm, meas.rmse_tra_mm, kFloatError * meas.rmse_tra_mm);
    EXPECT_NEAR(m.rmse_rot_deg, meas.rmse_rot_deg, kFloatError * meas.rmse_rot_deg);
    EXPECT_NEAR(m.rmse_q_deg, meas.rmse_q_deg, kFloatError * meas.rmse_q_deg);
    EXPECT_NEAR(m.true_rmse_tra_mm, tru.rmse_tra_mm, kFloatError * tru.rmse_tra_mm);
    EXPECT_NEAR(m.true_rmse_rot_deg, tru.rmse_rot_deg, kFloatError * tru.rmse_rot_deg);
    EXPECT_NEAR(m.true_rmse_q_deg, tru.rmse_q_deg, kFloatError * tru.rmse_q_deg);
    double sq = 0, tv = 0, mech = 0, elec = 0, max_tra = 0;
    int sat = 0;
    for (int k = 0; k < log.steps; ++k) {
      if (k > 0) {
        const Eigen::RowVector4d d = (log.tau.row(k) - log.tau.row(k - 1)).cast<double>();
        sq += d.squaredNorm();
        tv += d.cwiseAbs().sum();
      }
      const Eigen::RowVector4d tau = log.tau.row(k).cast<double>(), applied = log.tau_applied.row(k).cast<double>();
      if (tau.cwiseAbs().maxCoeff() >= 8.0 * (1 - 1e-9)) ++sat;
      mech += applied.cwiseProduct(log.qd.row(k).cast<double>()).cwiseAbs().sum() * log.period;
      elec += applied.squaredNorm() / 16.0 * log.period;
      max_tra = std::max(max_tra, log.X_true_error.row(k).cast<double>().head<3>().norm());
    }
    // The log keeps q̇ and the torques as float (LogMatrixF): the torque figures agree with it to
    // float's relative resolution (6e-8 per value), as the error figures above do.
    const double kFloatLog = 1e-6;
    const double chatter = std::sqrt(sq / (4.0 * (log.steps - 1)));
    EXPECT_NEAR(m.chatter_rms_nm, chatter, kFloatLog * chatter);
    const double tv_rate = tv / (log.steps * log.period);
    EXPECT_NEAR(m.torque_tv_nm_per_s, tv_rate, kFloatLog * tv_rate);
    EXPECT_NEAR(m.saturation_share, static_cast<double>(sat) / log.steps, 1e-12);
    EXPECT_NEAR(m.max_err_tra_mm, 1e3 * max_tra, kFloatError * 1e3 * max_tra);
    EXPECT_NEAR(m.energy_elec_j, elec, kFloatLog * elec);
    if (ideal_sensors) {
      EXPECT_NEAR(m.energy_mech_j, mech, kFloatLog * mech);
    }
    EXPECT_GT(m.chatter_rms_nm, 0.0);
    EXPECT_GT(m.energy_mech_j, 0.0);
  }
}

}  // namespace
}  // namespace veloce
