// SampledTrajectory (a cubic spline through sampled poses) and the scenarios built on the
// trajectories: the contour, the pick-and-place cycles and their peak acceleration.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <veloce/error.hpp>
#include <veloce/sampled_trajectory.hpp>
#include <veloce/trajectory.hpp>

#include "alloc_counter.hpp"
#include "eigen_testing.hpp"

namespace veloce {
namespace {

// An analytic rest-to-rest curve: X(t) = X0 + A sin²(π t / T), so Ẋ(0) = Ẋ(T) = 0.
struct Curve {
  double T = 1.0;
  Vec4 X0{0.0, 0.0, -0.62, 0.0};
  Vec4 A{0.08, -0.05, 0.03, 0.5};
  Vec4 X(double t) const { return X0 + A * std::pow(std::sin(M_PI * t / T), 2); }
  Vec4 Xd(double t) const { return A * (M_PI / T) * std::sin(2 * M_PI * t / T); }
  Vec4 Xdd(double t) const { return A * (2 * M_PI * M_PI / (T * T)) * std::cos(2 * M_PI * t / T); }
};

SampledTrajectory sampled(const Curve& c, int n, SplineEnd end = SplineEnd::kRest) {
  std::vector<double> t(n);
  std::vector<Vec4> X(n);
  for (int i = 0; i < n; ++i) {
    t[i] = c.T * i / (n - 1);
    X[i] = c.X(t[i]);
  }
  return SampledTrajectory(Model{}, t, X, end);
}

TEST(SampledTrajectory, InterpolatesAnAnalyticCurveInPoseVelocityAndAcceleration) {
  const Curve c;
  const SampledTrajectory s = sampled(c, 101);  // h = 10 ms
  EXPECT_DOUBLE_EQ(s.duration(), 1.0);
  double e0 = 0, e1 = 0, e2 = 0;
  for (double t = 0.0; t <= 1.0; t += 0.0007) {
    const ReferenceSample r = s.sample(t);
    e0 = std::max(e0, (r.X - c.X(t)).cwiseAbs().maxCoeff());
    e1 = std::max(e1, (r.Xd - c.Xd(t)).cwiseAbs().maxCoeff());
    e2 = std::max(e2, (r.Xdd - c.Xdd(t)).cwiseAbs().maxCoeff());
  }
  // A cubic spline errs as O(h⁴), O(h³), O(h²) in the three; peak values are 0.5, 1.6, 9.9.
  EXPECT_LT(e0, 1e-7);
  EXPECT_LT(e1, 2e-5);
  EXPECT_LT(e2, 1e-2);
  // Halving h cuts the acceleration error about four times (second order).
  const SampledTrajectory fine = sampled(c, 201);
  double f2 = 0;
  for (double t = 0.0; t <= 1.0; t += 0.0007) f2 = std::max(f2, (fine.sample(t).Xdd - c.Xdd(t)).cwiseAbs().maxCoeff());
  EXPECT_LT(f2, 0.35 * e2);
}

TEST(SampledTrajectory, IsExactAtSamplesAndC2AtKnots) {
  const Curve c;
  const SampledTrajectory s = sampled(c, 13);
  const double eps = 1e-9;
  for (std::size_t i = 0; i < s.times().size(); ++i) {
    const double ti = s.times()[i];
    EXPECT_EIGEN_NEAR(s.sample(ti).X, s.poses()[i], 1e-14);
    if (i == 0 || i + 1 == s.times().size()) continue;
    const ReferenceSample a = s.sample(ti - eps), b = s.sample(ti + eps);
    // Across 2 ns each quantity may change by 2 ns times its derivative (|Ẋ| < 1.6, |Ẍ| < 10,
    // |jerk| < 32): a jump would be many orders larger.
    EXPECT_EIGEN_NEAR(a.X, b.X, 1e-8);
    EXPECT_EIGEN_NEAR(a.Xd, b.Xd, 1e-7);
    EXPECT_EIGEN_NEAR(a.Xdd, b.Xdd, 1e-6);
  }
  // Rest end conditions: zero velocity at both ends, then the end pose is held at rest.
  EXPECT_EIGEN_NEAR(s.sample(0.0).Xd, Vec4::Zero(), 1e-15);
  EXPECT_EIGEN_NEAR(s.sample(1.0).Xd, Vec4::Zero(), 1e-15);
  EXPECT_EIGEN_NEAR(s.sample(1e-9).Xd, Vec4::Zero(), 1e-6);
  EXPECT_EIGEN_NEAR(s.sample(1.0 - 1e-9).Xd, Vec4::Zero(), 1e-6);
  EXPECT_EIGEN_NEAR(s.sample(5.0).X, s.poses().back(), 0.0);
  EXPECT_EIGEN_NEAR(s.sample(5.0).Xd, Vec4::Zero(), 0.0);
}

TEST(SampledTrajectory, NaturalEndsHaveZeroAcceleration) {
  const SampledTrajectory s = sampled(Curve{}, 21, SplineEnd::kNatural);
  EXPECT_EIGEN_NEAR(s.sample(1e-12).Xdd, Vec4::Zero(), 1e-9);
  EXPECT_EIGEN_NEAR(s.sample(1.0 - 1e-12).Xdd, Vec4::Zero(), 1e-9);
}

TEST(SampledTrajectory, JointPartIsTheModels) {
  const Model model;
  const SampledTrajectory s = sampled(Curve{}, 41);
  const ReferenceSample r = s.sample(0.37);
  Vec4 q, qd, qdd;
  ASSERT_EQ(model.joint_motion(r.X, r.Xd, r.Xdd, q, qd, qdd), ModelStatus::kOk);
  EXPECT_EIGEN_NEAR(r.q, q, 0.0);
  EXPECT_EIGEN_NEAR(r.qd, qd, 0.0);
  EXPECT_EIGEN_NEAR(r.qdd, qdd, 0.0);
  // q̇ is the derivative of q along the path.
  const double h = 1e-6;
  EXPECT_EIGEN_NEAR(r.qd, (s.sample(0.37 + h).q - s.sample(0.37 - h).q) / (2 * h), 1e-6);
}

void expect_rejected(const std::vector<double>& t, const std::vector<Vec4>& X, const std::string& needle) {
  try {
    SampledTrajectory(Model{}, t, X);
    ADD_FAILURE() << "accepted; expected an error with " << needle;
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(SampledTrajectory, RejectsBadInputNamingIt) {
  const Vec4 a(0.0, 0.0, -0.6, 0.0), b(0.05, 0.0, -0.62, 0.2);
  expect_rejected({0.0}, {a}, "t: need at least two");
  expect_rejected({0.0, 1.0, 2.0}, {a, b}, "X: has 2 samples but t has 3");
  expect_rejected({0.0, 1.0, 1.0}, {a, b, a}, "t: must be strictly increasing");
  expect_rejected({0.0, 2.0, 1.0}, {a, b, a}, "t: must be strictly increasing");
  expect_rejected({0.0, NAN, 2.0}, {a, b, a}, "t[1]");
  expect_rejected({0.0, INFINITY}, {a, b}, "t[1]");
  expect_rejected({-1.0, 1.0}, {a, b}, "t[0]");
  expect_rejected({0.0, 1.0}, {a, Vec4(0.0, NAN, -0.6, 0.0)}, "X[1]");
  expect_rejected({0.0, 1.0, 2.0}, {a, Vec4(0.0, 0.0, -2.0, 0.0), a}, "X[1]: ");  // unreachable
  // Reachable samples, but the spline overshoots far out of the workspace between them.
  expect_rejected({0.0, 0.01, 1.0}, {a, b, b}, "X: the spline between samples 1 and 2");
}

TEST(SampledTrajectory, SamplingDoesNotAllocate) {
  const SampledTrajectory s = contour_scenario();
  testing::AllocationCounter counter;
  double sum = 0;
  for (double t = 0; t < s.duration(); t += 0.003) sum += s.sample(t).q[0] + s.sample_cartesian(t).Xdd[2];
  EXPECT_EQ(counter.count(), 0);
  EXPECT_TRUE(std::isfinite(sum));
}

TEST(ContourScenario, IsAClosedRestToRestEllipseWithVaryingHeightAndRotation) {
  const ContourOptions o;
  const SampledTrajectory s = contour_scenario(Model{}, o);
  EXPECT_DOUBLE_EQ(s.duration(), o.laps * o.lap_time);
  EXPECT_EQ(s.times().size(), static_cast<std::size_t>(o.laps * o.samples_per_lap + 1));
  const Vec4 start(o.radius_x, 0.0, o.z_center, 0.0);
  EXPECT_EIGEN_NEAR(s.sample(0.0).X, start, 1e-15);
  EXPECT_EIGEN_NEAR(s.sample(s.duration()).X, start, 1e-12);
  double min_y = 0, max_y = 0, max_z = -1, max_a = 0;
  for (double t = 0; t < s.duration(); t += 1e-3) {
    const ReferenceSample r = s.sample(t);
    // On the ellipse (within the spline's error) at every instant, not only at the samples.
    const double rho = std::pow(r.X[0] / o.radius_x, 2) + std::pow(r.X[1] / o.radius_y, 2);
    EXPECT_NEAR(rho, 1.0, 1e-3) << "t = " << t;
    min_y = std::min(min_y, r.X[1]);
    max_y = std::max(max_y, r.X[1]);
    max_z = std::max(max_z, r.X[2]);
    max_a = std::max(max_a, std::abs(r.X[3]));
  }
  EXPECT_NEAR(min_y, -o.radius_y, 1e-4);
  EXPECT_NEAR(max_y, o.radius_y, 1e-4);
  EXPECT_NEAR(max_z, o.z_center + o.z_amplitude, 1e-4);
  EXPECT_NEAR(max_a, o.rotation_amplitude, 1e-3);
  ContourOptions bad;
  bad.samples_per_lap = 3;
  EXPECT_THROW(contour_scenario(Model{}, bad), InvalidArgument);
  bad = ContourOptions{};
  bad.radius_x = 1.0;  // out of the workspace
  EXPECT_THROW(contour_scenario(Model{}, bad), InvalidArgument);
}

TEST(PickAndPlace, IsUpAcrossDownAndBackRepeated) {
  PickAndPlaceOptions o;
  const PointToPointTrajectory p = pick_and_place(Model{}, 0.2, o);
  ASSERT_EQ(p.waypoints().size(), static_cast<std::size_t>(1 + 6 * o.cycles));
  EXPECT_NEAR(p.duration(), 6 * o.cycles * (0.2 + o.dwell), 1e-12);
  const Vec4 pick(-0.1, 0.0, -0.65, 0.0), place(0.1, 0.0, -0.65, o.rotation);
  EXPECT_EIGEN_NEAR(p.waypoints()[0], pick, 1e-15);
  EXPECT_EIGEN_NEAR(p.waypoints()[1], Vec4(-0.1, 0.0, -0.60, 0.0), 1e-15);  // up
  EXPECT_EIGEN_NEAR(p.waypoints()[2], Vec4(0.1, 0.0, -0.60, o.rotation), 1e-15);  // across, turning
  EXPECT_EIGEN_NEAR(p.waypoints()[3], place, 1e-15);  // down
  EXPECT_EIGEN_NEAR(p.waypoints()[6], pick, 1e-15);  // and back
  EXPECT_EIGEN_NEAR(p.waypoints().back(), pick, 1e-15);
}

TEST(PickAndPlace, PeakAccelerationIsTheQuinticsAndGrowsAsOneOverTSquared) {
  for (double T : {0.4, 0.2, 0.1}) {
    const PointToPointTrajectory p = pick_and_place(Model{}, T);
    // The across move is the longest: 0.2 m with the quintic's peak 10/√3 D/T².
    const double expected = 10.0 / std::sqrt(3.0) * 0.2 / (T * T) / kStandardGravity;
    EXPECT_NEAR(peak_acceleration_g(p, 1e-5), expected, 1e-4 * expected) << T;
  }
  EXPECT_THROW(peak_acceleration_g(paper_scenario(), 0.0), InvalidArgument);
  EXPECT_THROW(peak_acceleration_g(paper_scenario(), NAN), InvalidArgument);
  // Longer than the trajectory: only its two ends, at rest, were sampled (a peak of 0 g).
  EXPECT_THROW(peak_acceleration_g(paper_scenario(), 1e308), InvalidArgument);
  EXPECT_THROW(peak_acceleration_g(paper_scenario(), 2.0 * paper_scenario().duration()), InvalidArgument);
}

TEST(PickAndPlace, RejectsBadTimingsAndOptions) {
  EXPECT_THROW(pick_and_place(Model{}, 0.0), InvalidArgument);
  EXPECT_THROW(pick_and_place(Model{}, NAN), InvalidArgument);
  // Each move finite, the whole trajectory not (issue 22's re-audit: its duration was inf).
  EXPECT_THROW(pick_and_place(Model{}, 1e308), InvalidArgument);
  PickAndPlaceOptions long_dwell;
  long_dwell.dwell = 1e308;
  EXPECT_THROW(pick_and_place(Model{}, 0.3, long_dwell), InvalidArgument);
  PickAndPlaceOptions o;
  o.cycles = 0;
  EXPECT_THROW(pick_and_place(Model{}, 0.3, o), InvalidArgument);
  o = PickAndPlaceOptions{};
  o.z = -2.0;  // unreachable
  EXPECT_THROW(pick_and_place(Model{}, 0.3, o), InvalidArgument);
  o = PickAndPlaceOptions{};
  o.height = -0.01;
  EXPECT_NE(o.validation_error().find("height"), std::string::npos);
}

}  // namespace
}  // namespace veloce
