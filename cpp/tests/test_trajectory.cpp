// Quintic point-to-point trajectories and the paper's scenario (docs/model.md §7).
#include <cmath>

#include <gtest/gtest.h>

#include <veloce/error.hpp>
#include <veloce/trajectory.hpp>

#include "alloc_counter.hpp"
#include "eigen_testing.hpp"

namespace veloce {
namespace {

TEST(Trajectory, PaperScenarioHasThirteenMotionsOverThirteenSeconds) {
  const Model model;
  const PointToPointTrajectory t = paper_scenario(model);
  EXPECT_EQ(t.waypoints().size(), 14u);
  EXPECT_DOUBLE_EQ(t.duration(), 13.0);
  EXPECT_EIGEN_NEAR(t.sample(0.0).X, Vec4(0, 0, -0.58, 0), 0.0);
  EXPECT_EIGEN_NEAR(t.sample(1.0).X, Vec4(0, 0, -0.625, 0), 1e-15);                    // W1 after S0 -> W1
  EXPECT_EIGEN_NEAR(t.sample(3.0).X, Vec4(0.1, 0.1, -0.575, M_PI / 6), 1e-15);          // W3
  EXPECT_EIGEN_NEAR(t.sample(13.0).X, Vec4(0, 0, -0.625, 0), 0.0);                      // back home
  EXPECT_EIGEN_NEAR(t.sample(50.0).X, Vec4(0, 0, -0.625, 0), 0.0);                      // holds the end
}

TEST(Trajectory, QuinticIsRestToRestWithTheRightPeak) {
  const Model model;
  const Vec4 a(0, 0, -0.625, 0), b(0.1, 0, -0.625, 0);
  const PointToPointTrajectory t(model, {a, b}, PointToPointTiming{0.5, 0.5});
  for (double s : {0.0, 0.5, 0.75, 1.0}) {
    EXPECT_EIGEN_NEAR(t.sample(s).Xd, Vec4::Zero(), 1e-12) << s;
    EXPECT_EIGEN_NEAR(t.sample(s).Xdd, Vec4::Zero(), 1e-9) << s;
  }
  // Peak velocity of 10u³ − 15u⁴ + 6u⁵ is 15/8 d/T at u = 1/2.
  EXPECT_NEAR(t.sample(0.25).Xd[0], 15.0 / 8.0 * 0.1 / 0.5, 1e-12);
  EXPECT_NEAR(t.sample(0.25).X[0], 0.05, 1e-12);
}

TEST(Trajectory, DerivativesAreConsistentInBothSpaces) {
  const Model model;
  const PointToPointTrajectory t = paper_scenario(model);
  const double h = 1e-6;
  for (double time = 0.05; time < 13.0; time += 0.37) {
    const ReferenceSample s = t.sample(time), p = t.sample(time + h), m = t.sample(time - h);
    EXPECT_EIGEN_NEAR(s.Xd, (p.X - m.X) / (2 * h), 1e-6);
    EXPECT_EIGEN_NEAR(s.Xdd, (p.Xd - m.Xd) / (2 * h), 1e-4);
    EXPECT_EIGEN_NEAR(s.qd, (p.q - m.q) / (2 * h), 1e-6);
    EXPECT_EIGEN_NEAR(s.qdd, (p.qd - m.qd) / (2 * h), 1e-4);
    Vec4 q;
    ASSERT_EQ(model.inverse_kinematics(s.X, q), ModelStatus::kOk);
    EXPECT_EIGEN_NEAR(s.q, q, 1e-14);
    const ReferenceSample c = t.sample_cartesian(time);
    EXPECT_EIGEN_NEAR(c.X, s.X, 0.0);
    EXPECT_EIGEN_NEAR(c.Xd, s.Xd, 0.0);
    // What the NMPC's PD term samples: everything but q̈ (left zero), q̇ = J_m Ẋ to rounding.
    const ReferenceSample w = t.sample_without_qdd(time);
    EXPECT_EIGEN_NEAR(w.X, s.X, 0.0);
    EXPECT_EIGEN_NEAR(w.Xd, s.Xd, 0.0);
    EXPECT_EIGEN_NEAR(w.Xdd, s.Xdd, 0.0);
    EXPECT_EIGEN_NEAR(w.q, s.q, 0.0);
    EXPECT_EIGEN_NEAR(w.qd, s.qd, 1e-13);
    EXPECT_EIGEN_NEAR(w.qdd, Vec4::Zero(), 0.0);
  }
}

TEST(Trajectory, RejectsBadWaypointsAndTimings) {
  const Model model;
  const Vec4 home = model.home_pose();
  EXPECT_THROW(PointToPointTrajectory(model, {home}), InvalidArgument);
  EXPECT_THROW(PointToPointTrajectory(model, {home, Vec4(0, 0, -2.0, 0)}), InvalidArgument);
  EXPECT_THROW(PointToPointTrajectory(model, {home, home}, PointToPointTiming{0.0, 0.5}), InvalidArgument);
  EXPECT_THROW(PointToPointTrajectory(model, {home, home}, PointToPointTiming{0.5, -1.0}), InvalidArgument);
  try {
    PointToPointTrajectory(model, {home, home, Vec4(NAN, 0, -0.6, 0)});
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("waypoints[2]"), std::string::npos) << e.what();
  }
}

TEST(Trajectory, SamplingDoesNotAllocate) {
  const PointToPointTrajectory t = paper_scenario(Model{});
  testing::AllocationCounter counter;
  double sum = 0;
  for (double time = 0; time < 13; time += 0.01) sum += t.sample(time).q[0] + t.sample_cartesian(time).X[2];
  EXPECT_EQ(counter.count(), 0);
  EXPECT_TRUE(std::isfinite(sum));
}

}  // namespace
}  // namespace veloce
