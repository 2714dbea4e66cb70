// RunMetricsAccumulator: each metric on hand-made samples, and simulate()'s metrics against
// the same figures computed from its full log; LogHistogram's percentiles against exact ones.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include <veloce/error.hpp>
#include <veloce/ex_fast_nmpc_pd.hpp>
#include <veloce/log_histogram.hpp>
#include <veloce/nearest_rank.hpp>
#include <veloce/pd_controller.hpp>
#include <veloce/plant.hpp>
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

TEST(RunMetrics, TheFloorSplitsTheTrueErrorAtTheReachablePose) {
  RunMetricsAccumulator acc(1e-4);
  RunSample a = zero_sample();
  a.X_d = Vec4(3e-3, 0.0, 0.0, 0.0);
  a.X_reachable = Vec4(0.0, 4e-3, 0.0, 0.0);  // floor 5 mm
  a.X_true = Vec4(0.0, 4e-3, 0.0, 0.02);     // 0.02 rad above the floor, none in translation
  RunSample b = zero_sample();                // no X_reachable: counts for no floor figure
  b.X_true = Vec4(1.0, 1.0, 1.0, 1.0);
  acc.add(a);
  acc.add(b);
  const RunMetrics m = acc.result();
  EXPECT_NEAR(m.floor_rmse_tra_mm, 5.0, 1e-12);
  EXPECT_NEAR(m.floor_rmse_rot_deg, 0.0, 1e-15);
  EXPECT_NEAR(m.above_floor_rmse_tra_mm, 0.0, 1e-15);
  EXPECT_NEAR(m.above_floor_rmse_rot_deg, 0.02 * 180 / M_PI, 1e-12);
  RunMetricsAccumulator none(1e-4);
  none.add(b);
  EXPECT_TRUE(std::isnan(none.result().floor_rmse_tra_mm));  // no sample knew X_reachable
}

TEST(RunMetrics, TheFloorOfTheNominalRobotIsZeroAndOfTheRealisticRobotItsLengthError) {
  const Model model;
  const PointToPointTrajectory traj = pick_and_place(model, 0.3);
  SimulationOptions run;
  run.duration = 0.5;
  PdController nominal_pd;
  Plant nominal;
  const SimulationLog a = simulate(nominal_pd, traj, nominal, run);
  EXPECT_LT(a.metrics.floor_rmse_tra_mm, 1e-9);  // FK(IK(X_d)) = X_d to the FK's tolerance
  EXPECT_NEAR(a.metrics.above_floor_rmse_tra_mm, a.metrics.true_rmse_tra_mm, 1e-6);
  PdController realistic_pd;
  Plant realistic(Params{}, PlantOptions::realistic(1));
  const SimulationLog b = simulate(realistic_pd, traj, realistic, run);
  EXPECT_GT(b.metrics.floor_rmse_tra_mm, 0.01);  // lengths off by up to 0.05 mm
  EXPECT_LT(b.metrics.floor_rmse_tra_mm, 0.2);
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

// The harness's nearest rank (rt_harness statistics.hpp): the ⌈p/100 · n⌉-th smallest, at least the first.
double nearest_rank(const std::vector<double>& sorted, double p) {
  const double rank = std::ceil(p / 100.0 * static_cast<double>(sorted.size()) - 1e-9);
  const std::size_t i = rank < 1.0 ? 0 : std::min(sorted.size() - 1, static_cast<std::size_t>(rank) - 1);
  return sorted[i];
}

const double kPercentiles[] = {0.0, 0.01, 1.0, 10.0, 25.0, 50.0, 75.0, 90.0, 99.0, 99.9, 99.99, 100.0};

TEST(NearestRank, CeilOfTheShareAtLeastOneAtMostN) {
  EXPECT_EQ(veloce::nearest_rank(99.0, 1000), 990);  // an exact multiple of 100/n keeps its rank
  EXPECT_EQ(veloce::nearest_rank(99.9, 1000), 999);
  EXPECT_EQ(veloce::nearest_rank(50.0, 5), 3);        // ceil(2.5)
  EXPECT_EQ(veloce::nearest_rank(0.0, 7), 1);
  EXPECT_EQ(veloce::nearest_rank(100.0, 7), 7);
  EXPECT_EQ(veloce::nearest_rank(-5.0, 7), 1);        // p clamped to [0, 100]
  EXPECT_EQ(veloce::nearest_rank(150.0, 7), 7);
  EXPECT_EQ(veloce::nearest_rank(99.0, 1), 1);
}

TEST(LogHistogram, PercentilesWithinTheStatedResolution) {
  // Log-uniform samples over eight decades, and a narrow cluster (many samples per bin, the
  // case of a controller's steady computation time), with one outlier.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> exponent(-2.0, 6.0);
  std::normal_distribution<double> cluster(12.0, 0.3);
  for (int shape = 0; shape < 2; ++shape) {
    LogHistogram h;
    std::vector<double> values;
    for (int i = 0; i < 200000; ++i) values.push_back(shape == 0 ? std::pow(10.0, exponent(rng)) : cluster(rng));
    if (shape == 1) values.push_back(900.0);
    for (double v : values) h.add(v);
    std::sort(values.begin(), values.end());
    ASSERT_EQ(h.count(), static_cast<std::int64_t>(values.size()));
    EXPECT_EQ(h.min(), values.front());
    EXPECT_EQ(h.max(), values.back());
    EXPECT_EQ(h.percentile(0.0), values.front());  // ranks 1 and n are the exact extremes
    EXPECT_EQ(h.percentile(100.0), values.back());
    for (double p : kPercentiles) {
      const double exact = nearest_rank(values, p);
      EXPECT_LE(std::abs(h.percentile(p) / exact - 1.0), LogHistogram::kRelativeResolution) << "p" << p;
    }
  }
}

TEST(LogHistogram, ResolutionIsHalfABin) {
  // The stated bound is √ρ − 1 of the bin ratio ρ, and it is reached: a sample at a bin's lower
  // edge reads as the bin's centre.
  const double rho = std::pow(10.0, 1.0 / LogHistogram::kBinsPerDecade);
  EXPECT_LT(std::sqrt(rho) - 1.0, LogHistogram::kRelativeResolution);
  EXPECT_GT(std::sqrt(rho) - 1.0, 0.99 * LogHistogram::kRelativeResolution);
  LogHistogram h;
  // Just above the lower edge of bin 1000 (at the edge itself, rounding may pick either bin).
  const double edge = (1.0 + 1e-12) * LogHistogram::kLowest * std::pow(10.0, 1000.0 / LogHistogram::kBinsPerDecade);
  for (double v : {1e-6, edge, edge, edge, 1e9}) h.add(v);
  EXPECT_NEAR(h.percentile(50.0) / edge - 1.0, std::sqrt(rho) - 1.0, 1e-9);
}

TEST(LogHistogram, OutOfRangeAndEmpty) {
  LogHistogram empty;
  EXPECT_TRUE(std::isnan(empty.percentile(50.0)));
  EXPECT_TRUE(std::isnan(empty.max()));
  LogHistogram h;
  for (int i = 0; i < 6; ++i) h.add(0.0);  // below kLowest: the smallest sample
  for (int i = 0; i < 4; ++i) h.add(2e8);  // above kHighest: the largest
  h.add(3e8);
  EXPECT_EQ(h.percentile(50.0), 0.0);
  EXPECT_EQ(h.percentile(60.0), 3e8);
  EXPECT_EQ(h.percentile(99.0), 3e8);
}

TEST(RunMetrics, StepStatisticsCoverEveryStep) {
  // An Ex-Fast NMPC-PD with N_p = 10 capped at two linearizations, its box QPs solved by the
  // fast gradient method alone (within the tolerance, not exactly as the default's active-set
  // phase does, with which no step reaches this cap): 159 of the 15 000 steps end at the cap,
  // the others ok, so the counts have two non-zero entries. At log_every = 1 the accumulated
  // figures equal the full log's; at log_every = 10 (a tenth of the rows) the deterministic
  // ones are the same as at 1.
  const Model model;
  const PointToPointTrajectory traj = paper_scenario(model);
  ExFastNmpcPdSettings settings;
  settings.cost.horizon = 10;
  settings.solver.max_linearizations = 2;
  settings.solver.active_set_solves = 0;
  RunMetrics thinned_metrics;
  SimulationLog full;
  for (int every : {1, 10}) {
    ExFastNmpcPd controller(model, settings);
    Plant plant;
    SimulationOptions o;
    o.duration = 1.5;
    o.log_every = every;
    SimulationLog log = simulate(controller, traj, plant, o);
    ASSERT_TRUE(log.error.empty()) << log.error;
    EXPECT_EQ(log.compute_histogram.count(), log.simulated_steps);
    if (every == 1) {
      full = std::move(log);
    } else {
      thinned_metrics = log.metrics;
      EXPECT_EQ(log.steps, (log.simulated_steps - 1) / 10 + 1);
    }
  }
  const RunMetrics& m = full.metrics;
  ASSERT_EQ(m.steps, full.steps);
  std::array<int, kControllerStatusCount> counts{};
  long long iterations = 0;
  int max_iterations = 0;
  double compute_sum = 0;
  std::vector<double> compute;
  for (int k = 0; k < full.steps; ++k) {
    ++counts[static_cast<std::size_t>(full.status[k])];
    iterations += full.iterations[k];
    max_iterations = std::max(max_iterations, full.iterations[k]);
    compute_sum += full.compute_us[k];
    compute.push_back(full.compute_us[k]);
  }
  EXPECT_EQ(m.status_counts, counts);
  EXPECT_GT(counts[static_cast<int>(ControllerStatus::kMaxIterations)], 0);
  EXPECT_GT(counts[static_cast<int>(ControllerStatus::kOk)], 0);
  EXPECT_EQ(m.mean_iterations, static_cast<double>(iterations) / full.steps);
  EXPECT_EQ(m.max_iterations, max_iterations);
  // The log keeps compute_us as float: the max is the same value rounded, the mean agrees to
  // float's resolution, the percentiles to the histogram's.
  EXPECT_EQ(static_cast<float>(m.compute_max_us), full.compute_us.maxCoeff());
  EXPECT_NEAR(m.compute_mean_us, compute_sum / full.steps, 1e-6 * m.compute_mean_us);
  std::sort(compute.begin(), compute.end());
  const double kResolution = LogHistogram::kRelativeResolution + 1e-6;  // + the log's float rounding
  EXPECT_LE(std::abs(m.compute_p50_us / nearest_rank(compute, 50.0) - 1.0), kResolution);
  EXPECT_LE(std::abs(m.compute_p99_us / nearest_rank(compute, 99.0) - 1.0), kResolution);
  EXPECT_LE(std::abs(m.compute_p99_9_us / nearest_rank(compute, 99.9) - 1.0), kResolution);
  EXPECT_LE(m.compute_p50_us, m.compute_p99_us);
  EXPECT_LE(m.compute_p99_us, m.compute_max_us);
  // Thinned: the same counts and iterations (every step was counted, not every logged row).
  EXPECT_EQ(thinned_metrics.status_counts, m.status_counts);
  EXPECT_EQ(thinned_metrics.mean_iterations, m.mean_iterations);
  EXPECT_EQ(thinned_metrics.max_iterations, m.max_iterations);
  EXPECT_EQ(thinned_metrics.steps, m.steps);
  int counted = 0;
  for (int n : thinned_metrics.status_counts) counted += n;
  EXPECT_EQ(counted, full.steps);  // 15 000 steps, from a log of 1 500 rows
}

TEST(RunMetrics, NoStepsGiveNanComputeFigures) {
  const RunMetrics m = RunMetricsAccumulator(1e-4).result();
  EXPECT_TRUE(std::isnan(m.compute_mean_us));
  EXPECT_TRUE(std::isnan(m.compute_max_us));
  EXPECT_TRUE(std::isnan(m.compute_p99_us));
  EXPECT_EQ(m.mean_iterations, 0.0);
}

}  // namespace
}  // namespace veloce
