// The time-scaling governor (time_scaling.hpp): its torque model against the inverse dynamics,
// a feasible motion left bit for bit as it is, an infeasible one kept within the limit and
// back to full speed after the hard part, a path gravity alone cannot hold, bad input, and no
// allocation on the real-time path.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include <veloce/closed_loop.hpp>
#include <veloce/veloce.hpp>

#include "support/alloc_counter.hpp"

namespace veloce {
namespace {

constexpr double kPeriod = 1e-4;

// One pick-and-place cycle as the fair evaluation runs it (six moves, 0.1 s of dwell each).
PointToPointTrajectory cycle(double move_time) {
  PickAndPlaceOptions o;
  o.cycles = 1;
  o.dwell = 0.1;
  return pick_and_place(Model{}, move_time, o);
}

double peak_nominal_torque(const Model& model, const Reference& reference, double duration) {
  double peak = 0.0;
  for (double t = 0.0; t <= duration; t += 1e-3) {
    const ReferenceSample r = reference.sample_cartesian(t);
    Vec4 tau;
    EXPECT_EQ(model.inverse_dynamics(r.X, r.Xd, r.Xdd, tau), ModelStatus::kOk);
    peak = std::max(peak, tau.cwiseAbs().maxCoeff());
  }
  return peak;
}

TEST(TimeScaling, ItsTorqueModelIsTheInverseDynamicsOfTheScaledPath) {
  // Γ(s, ṡ, s̈) = a s̈ + b ṡ² + c holds exactly for the model's Γ_ID(X, X' ṡ, X'' ṡ² + X' s̈):
  // checked on the grid points, where no interpolation enters.
  const Model model;
  const PointToPointTrajectory path = cycle(0.15);
  TimeScalingSettings settings;
  settings.grid_step = 1e-3;
  const TimeScaling governor(path, model, kPeriod, settings);
  for (double s = 0.0; s <= path.duration(); s += 0.0371) {
    const double grid_s = std::round(s / 1e-3) * 1e-3;
    const ReferenceSample n = path.sample_cartesian(grid_s);
    for (const auto& [s_dot, s_ddot] : {std::pair{1.0, 0.0}, {0.4, -30.0}, {0.8, 55.0}, {0.0, 10.0}}) {
      Vec4 tau;
      ASSERT_EQ(model.inverse_dynamics(n.X, n.Xd * s_dot, n.Xdd * s_dot * s_dot + n.Xd * s_ddot, tau), ModelStatus::kOk);
      const Vec4 predicted = governor.nominal_torque(grid_s, s_dot, s_ddot);
      EXPECT_LT((predicted - tau).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + tau.cwiseAbs().maxCoeff())) << grid_s;
    }
  }
}

TEST(TimeScaling, AFeasibleMotionIsLeftBitForBit) {
  // The 0.5 s moves ask well under the margin's limit: the governed run is the ungoverned one.
  const PointToPointTrajectory path = cycle(0.5);
  ASSERT_LT(peak_nominal_torque(Model{}, path, path.duration()), 0.75 * 8.0);
  PdFeedforwardController a, b;
  Plant plant_a(Params{}, PlantOptions::realistic(3)), plant_b(Params{}, PlantOptions::realistic(3));
  const SimulationLog plain = simulate(a, path, plant_a);
  SimulationOptions options;
  options.time_scaling = TimeScalingSettings{};
  const SimulationLog governed = simulate(b, path, plant_b, options);
  ASSERT_EQ(plain.steps, governed.steps);
  const int n = plain.steps;  // the governed log has room for max_time_factor times as many rows
  EXPECT_TRUE(plain.X_d.topRows(n) == governed.X_d.topRows(n));
  EXPECT_TRUE(plain.tau.topRows(n) == governed.tau.topRows(n));
  EXPECT_TRUE(plain.X_true_error.topRows(n) == governed.X_true_error.topRows(n));
  EXPECT_EQ(plain.metrics.true_rmse_tra_mm, governed.metrics.true_rmse_tra_mm);
  EXPECT_EQ(plain.metrics.chatter_rms_nm, governed.metrics.chatter_rms_nm);
  EXPECT_EQ(plain.metrics.path_rmse_tra_mm, governed.metrics.path_rmse_tra_mm);
  const TimeScalingMetrics& ts = governed.time_scaling;
  EXPECT_TRUE(ts.enabled);
  EXPECT_TRUE(ts.completed);
  EXPECT_EQ(ts.min_path_speed, 1.0);
  EXPECT_EQ(ts.slowed_share, 0.0);
  EXPECT_EQ(ts.time_lost_s, 0.0);
  EXPECT_FALSE(plain.time_scaling.enabled);
  // ṡ ≤ 1: the bound of a motion the torque allows at full speed is its own duration.
  EXPECT_NEAR(ts.time_optimal_duration_s, path.duration(), 1e-9);
}

// Records the governor's steps and the governed reference's nominal torque, period by period.
struct ScalingRecorder : ClosedLoopHooks {
  const Model& model;
  std::vector<TimeScalingStep> steps;
  double peak_torque = 0.0;
  explicit ScalingRecorder(const Model& m) : model(m) {}
  double release(long k) const noexcept { return static_cast<double>(k) * kPeriod; }
  void stepped(ClosedLoopPeriod& p) {
    steps.push_back(p.scaling);
  }
};

TEST(TimeScaling, AnInfeasibleMotionStaysWithinTheLimitAndReturnsToFullSpeed) {
  const Model model;
  const PointToPointTrajectory path = cycle(0.15);  // 5.2 g: the nominal torque is far above 8 N m
  ASSERT_GT(peak_nominal_torque(model, path, path.duration()), 8.0);
  TimeScalingSettings settings;
  TimeScaling governor(path, model, kPeriod, settings);
  ASSERT_TRUE(governor.feasible());
  EXPECT_GT(governor.planned_duration(), path.duration());
  EXPECT_GE(governor.planned_duration(), governor.time_optimal_duration());

  // The governor on its own, without a plant: what it hands a controller.
  double peak = 0.0;
  std::vector<TimeScalingStep> steps;
  const long periods = std::lround(4.0 * path.duration() / kPeriod);
  for (long k = 0; k < periods; ++k) {
    const double t = static_cast<double>(k) * kPeriod;
    const TimeScalingStep step = governor.advance(t);
    steps.push_back(step);
    ASSERT_GE(step.s_dot, 0.0);
    ASSERT_LE(step.s_dot, 1.0);
    // The model's own inverse dynamics of the governed sample, not the governor's grid.
    const ReferenceSample r = governor.sample(t);
    Vec4 tau;
    ASSERT_EQ(model.inverse_dynamics(r.X, r.Xd, r.Xdd, tau), ModelStatus::kOk);
    peak = std::max(peak, tau.cwiseAbs().maxCoeff());
    if (step.s >= path.duration()) break;
  }
  EXPECT_LE(peak, settings.torque_limit) << "the nominal torque of the governed reference";
  ASSERT_GE(steps.back().s, path.duration()) << "the path is finished";
  const double lost = static_cast<double>(steps.size()) * kPeriod - path.duration();
  EXPECT_GT(lost, 0.0);
  EXPECT_NEAR(lost + path.duration(), governor.planned_duration(), 0.02 * governor.planned_duration());

  // Back to ṡ = 1 after each move: in every dwell (the last 50 ms of it) the governor is nominal.
  const double move = 0.15, dwell = 0.1;
  int dwells_checked = 0;
  for (const TimeScalingStep& step : steps) {
    const double in_cycle = std::fmod(step.s, move + dwell);
    if (in_cycle > move + 0.05 && step.s < path.duration()) {
      EXPECT_EQ(step.status, TimeScalingStatus::kNominal) << step.s;
      EXPECT_EQ(step.s_dot, 1.0) << step.s;
      ++dwells_checked;
    }
  }
  EXPECT_GT(dwells_checked, 1000);
  const auto slowed = std::count_if(steps.begin(), steps.end(), [](const TimeScalingStep& s) { return s.s_dot < 1.0; });
  EXPECT_GT(slowed, 100);
  EXPECT_LT(static_cast<double>(slowed), 0.9 * static_cast<double>(steps.size()));
}

TEST(TimeScaling, AGovernedRunOfAnInfeasibleMotionCompletesWithoutATrip) {
  const PointToPointTrajectory path = cycle(0.15);
  PdFeedforwardController plain_controller, governed_controller;
  Plant plain_plant(Params{}, PlantOptions::realistic(1)), governed_plant(Params{}, PlantOptions::realistic(1));
  const SimulationLog plain = simulate(plain_controller, path, plain_plant);
  EXPECT_TRUE(plain.tripped) << "without the governor this motion trips the drives";
  SimulationOptions options;
  options.time_scaling = TimeScalingSettings{};
  const SimulationLog governed = simulate(governed_controller, path, governed_plant, options);
  EXPECT_FALSE(governed.tripped) << governed.error;
  EXPECT_TRUE(governed.error.empty()) << governed.error;
  const TimeScalingMetrics& ts = governed.time_scaling;
  EXPECT_TRUE(ts.completed);
  EXPECT_GT(ts.time_lost_s, 0.0);
  EXPECT_LT(ts.min_path_speed, 1.0);
  EXPECT_GT(ts.slowed_share, 0.0);
  EXPECT_NEAR(ts.nominal_duration_s, path.duration(), 1e-9);
  EXPECT_NEAR(static_cast<double>(governed.simulated_steps) * kPeriod, path.duration() + ts.time_lost_s, 1e-9);
  EXPECT_TRUE(std::isfinite(governed.metrics.path_rmse_tra_mm));
  EXPECT_LE(governed.metrics.path_rmse_tra_mm, governed.metrics.true_rmse_tra_mm + 1e-9)
      << "the nearest path point is no farther than the reference's";
}

// A path whose gravity torque passes a limit partway: the governor must stop before it and say so.
TEST(TimeScaling, APathGravityAloneCannotHoldIsHeldBeforeAndReported) {
  const Model model;
  // Down and out: the gravity torque grows from 0.59 to 0.91 N m along the move.
  const PointToPointTrajectory path(model, {Vec4(0.0, 0.0, -0.55, 0.0), Vec4(0.15, 0.0, -0.75, 0.0)},
                                    PointToPointTiming{0.5, 0.2});
  TimeScalingSettings probe;
  probe.margin = 0.0;
  const TimeScaling probing(path, model, kPeriod, probe);
  double gravity_start = 0.0, gravity_peak = 0.0;
  gravity_start = probing.nominal_torque(0.0, 0.0, 0.0).cwiseAbs().maxCoeff();
  for (double s = 0.0; s <= path.duration(); s += 1e-3) {
    gravity_peak = std::max(gravity_peak, probing.nominal_torque(s, 0.0, 0.0).cwiseAbs().maxCoeff());
  }
  ASSERT_GT(gravity_peak, 1.2 * gravity_start) << "the cycle's gravity torque varies along it";
  TimeScalingSettings settings;
  settings.margin = 0.0;
  settings.torque_limit = 0.5 * (gravity_start + gravity_peak);
  TimeScaling governor(path, model, kPeriod, settings);
  ASSERT_FALSE(governor.feasible());
  ASSERT_GT(governor.hold_at(), 0.0);
  ASSERT_LT(governor.hold_at(), path.duration());
  EXPECT_EQ(governor.planned_duration(), std::numeric_limits<double>::infinity());
  EXPECT_EQ(governor.planned_time(path.duration()), std::numeric_limits<double>::infinity()) << "not NaN";
  EXPECT_LT(governor.planned_time(0.5 * governor.hold_at()), governor.hold_at()) << "the part before the hold";
  bool held = false;
  double s_max = 0.0;
  for (long k = 0; k < 20000; ++k) {
    const TimeScalingStep step = governor.advance(static_cast<double>(k) * kPeriod);
    held = held || step.status == TimeScalingStatus::kHolding;
    s_max = std::max(s_max, step.s);
  }
  EXPECT_TRUE(held);
  EXPECT_LE(s_max, governor.hold_at() + kPeriod) << "never past the point it cannot hold";

  PdFeedforwardSettings pd;
  pd.pd.torque_limit = settings.torque_limit;
  PdFeedforwardController controller(Model{}, pd);
  Plant plant;
  SimulationOptions options;
  options.time_scaling = settings;
  const SimulationLog log = simulate(controller, path, plant, options);
  EXPECT_FALSE(log.time_scaling.completed);
  EXPECT_GT(log.time_scaling.holding_steps, 0);
  EXPECT_TRUE(std::isnan(log.time_scaling.time_lost_s));
  EXPECT_NE(log.error.find("gravity alone exceeds"), std::string::npos) << log.error;
}

// A reference without duration: nothing to slow down.
struct EmptyPath final : Reference {
  ReferenceSample sample(double) const noexcept override { return {}; }
  double duration() const noexcept override { return 0.0; }
};

TEST(TimeScaling, BadInputIsRefusedWithTheArgumentNamed) {
  const PointToPointTrajectory path = cycle(0.5);
  const auto message = [&](TimeScalingSettings s, double period = kPeriod) -> std::string {
    try {
      TimeScaling g(path, Model{}, period, s);
    } catch (const InvalidArgument& e) {
      return e.what();
    }
    return "";
  };
  for (double margin : {-0.1, 1.0, std::nan("")}) {
    TimeScalingSettings s;
    s.margin = margin;
    EXPECT_NE(message(s).find("margin"), std::string::npos) << margin;
  }
  TimeScalingSettings s;
  s.torque_limit = 0.0;
  EXPECT_NE(message(s).find("torque_limit"), std::string::npos);
  s = {};
  s.grid_step = std::nan("");
  EXPECT_NE(message(s).find("grid_step"), std::string::npos);
  s = {};
  s.max_time_factor = 0.5;
  EXPECT_NE(message(s).find("max_time_factor"), std::string::npos);
  EXPECT_NE(message({}, 0.0).find("period"), std::string::npos);
  // A governor given to simulate() as the trajectory would never be advanced: refused.
  const TimeScaling governor(path, Model{}, kPeriod);
  PdController pd;
  Plant plant;
  EXPECT_THROW(simulate(pd, governor, plant), InvalidArgument);
  const EmptyPath empty;
  try {
    TimeScaling g(empty, Model{}, kPeriod);
    FAIL() << "an empty path was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("reference"), std::string::npos) << e.what();
  }
}

TEST(TimeScaling, ItsStepAndItsSamplesDoNotAllocate) {
  const PointToPointTrajectory path = cycle(0.15);
  TimeScaling governor(path, Model{}, kPeriod);
  long allocations = 0;
  for (long k = 0; k < 8000; ++k) {
    const double t = static_cast<double>(k) * kPeriod;
    testing::AllocationCounter counter;
    governor.advance(t);
    const ReferenceSample a = governor.sample(t + 5 * kPeriod);
    const ReferenceSample b = governor.sample_cartesian(t + kPeriod);
    const ReferenceSample c = governor.sample_without_qdd(t);
    allocations += counter.count();
    ASSERT_TRUE(a.X.allFinite() && b.Xdd.allFinite() && c.qd.allFinite());
  }
  EXPECT_EQ(allocations, 0);
}

TEST(TimeScaling, ThePathDistanceFindsTheNearestPointOfAStraightMove) {
  // On a straight move the nearest point of a position beside the line is its foot.
  const Model model;
  const Vec4 a(-0.1, 0.0, -0.65, 0.0), b(0.1, 0.0, -0.65, 0.0);
  const PointToPointTrajectory line(model, {a, b}, PointToPointTiming{0.5, 0.1});
  const Vec3 position(0.03, 0.002, -0.65);  // 2 mm beside the line
  double sigma = 0.2;  // the reference elsewhere on the line
  const double d = path_distance(line, position, sigma, 0.1);
  EXPECT_NEAR(d, 0.002, 1e-9);
  EXPECT_NEAR(line.sample(sigma).X[0], 0.03, 1e-6);  // the distance is second order in it
}

}  // namespace
}  // namespace veloce
