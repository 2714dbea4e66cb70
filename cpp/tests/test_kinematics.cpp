// Kinematics of docs/model.md §2: IK/FK round trip, J_m and J̇_m Ẋ against finite
// differences, singularities and bad inputs as statuses, no allocation.
#include <random>

#include <gtest/gtest.h>

#include <veloce/model.hpp>

#include "alloc_counter.hpp"
#include "eigen_testing.hpp"
#include "workspace_sampling.hpp"

namespace veloce {
namespace {

constexpr int kSamples = 500;

TEST(Kinematics, HomeIsZeroJointAngles) {
  const Model model;
  Vec4 q;
  ASSERT_EQ(model.inverse_kinematics(model.home_pose(), q), ModelStatus::kOk);
  EXPECT_EIGEN_NEAR(q, Vec4::Zero(), 1e-12);
}

TEST(Kinematics, InverseThenForwardRoundTrip) {
  const Model model;
  std::mt19937_64 rng(1);
  double worst = 0.0;
  int worst_iterations = 0;
  for (int n = 0; n < kSamples; ++n) {
    const Vec4 X = testing::random_pose(rng);
    Vec4 q;
    ASSERT_EQ(model.inverse_kinematics(X, q), ModelStatus::kOk) << X.transpose();
    Vec4 X_fk;
    const ForwardKinematicsInfo info = model.forward_kinematics(q, model.home_pose(), X_fk);
    ASSERT_EQ(info.status, ModelStatus::kOk) << X.transpose();
    worst = std::max(worst, (X_fk - X).cwiseAbs().maxCoeff());
    worst_iterations = std::max(worst_iterations, info.iterations);
  }
  EXPECT_LT(worst, 1e-10);
  EXPECT_LE(worst_iterations, 12);
}

TEST(Kinematics, ForwardWarmStartNeedsFewIterations) {
  const Model model;
  std::mt19937_64 rng(2);
  for (int n = 0; n < 100; ++n) {
    const Vec4 X = testing::random_pose(rng);
    // A pose one 10 kHz period away at 2 m/s.
    const Vec4 X_next = X + 2e-4 * Vec4(0.5, -0.5, 0.5, 1.0);
    Vec4 q;
    ASSERT_EQ(model.inverse_kinematics(X_next, q), ModelStatus::kOk);
    Vec4 X_fk;
    const ForwardKinematicsInfo info = model.forward_kinematics(q, X, X_fk);
    ASSERT_EQ(info.status, ModelStatus::kOk);
    EXPECT_LE(info.iterations, 3);
    EXPECT_EIGEN_NEAR(X_fk, X_next, 1e-10);
  }
}

TEST(Kinematics, ForwardResidualBoundsTheJointError) {
  // The Newton iteration runs on the loop-closure equations; its residual is a certified bound
  // on max |IK(X) - q| (detail::closure_angle_bound). A loose tolerance leaves a measurable error.
  const Model model;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> off(-0.02, 0.02);
  for (const double tol : {1e-4, 1e-6, 1e-9}) {
    for (int n = 0; n < 200; ++n) {
      const Vec4 X = testing::random_pose(rng);
      Vec4 q;
      ASSERT_EQ(model.inverse_kinematics(X, q), ModelStatus::kOk);
      const Vec4 guess = X + Vec4(off(rng), off(rng), off(rng), 5.0 * off(rng));
      Vec4 X_fk;
      const ForwardKinematicsInfo info = model.forward_kinematics(q, guess, X_fk, {20, tol});
      ASSERT_EQ(info.status, ModelStatus::kOk);
      EXPECT_LE(info.residual, tol);
      Vec4 q_fk;
      ASSERT_EQ(model.inverse_kinematics(X_fk, q_fk), ModelStatus::kOk);
      // 1e-14: the rounding of the inverse kinematics itself (atan2 of rounded cosines).
      EXPECT_LE((q_fk - q).cwiseAbs().maxCoeff(), info.residual + 1e-14) << "tolerance " << tol;
    }
  }
}

TEST(Kinematics, PeriodicForwardKinematicsMatchesAColdStart) {
  // The cached path (chord steps from the last pose, cos/sin from an anchor, the same q
  // returning the cached pose) gives the pose and velocity of a cold start from home.
  const Model model;
  ForwardKinematicsCache cache;
  const Vec4 X0(0.02, -0.01, -0.6, 0.1), V(0.8, -0.5, 0.6, 3.0);
  const double period = 1e-4;
  for (int k = 0; k < 400; ++k) {
    // Every step twice: the second call sees the same encoders (the common case at 10 kHz).
    const Vec4 X = X0 + (k / 2) * period * V;
    Vec4 q;
    Mat4 Jm;
    ASSERT_EQ(model.inverse_kinematics(X, q), ModelStatus::kOk);
    ASSERT_EQ(model.jacobian(X, Jm), ModelStatus::kOk);
    const Vec4 qd = Jm * V;
    Vec4 X_hot, Xd_hot, X_cold, Xd_cold;
    const ForwardKinematicsInfo hot = model.measured_state(q, qd, cache, X_hot, Xd_hot, {10, 1e-9});
    const ForwardKinematicsInfo cold = model.measured_state(q, qd, model.home_pose(), X_cold, Xd_cold, {10, 1e-9});
    ASSERT_EQ(hot.status, ModelStatus::kOk) << k;
    ASSERT_EQ(cold.status, ModelStatus::kOk) << k;
    EXPECT_LE(hot.residual, 1e-9);
    if (k > 0) {  // the first call starts from home
      EXPECT_LE(hot.iterations, 2) << k;
    }
    if (k % 2 == 1) {
      EXPECT_EQ(hot.iterations, 0) << k;
    }
    EXPECT_EIGEN_NEAR(X_hot, X, 1e-9);
    EXPECT_EIGEN_NEAR(X_hot, X_cold, 1e-9);
    EXPECT_EIGEN_NEAR(Xd_hot, V, 1e-6);
    EXPECT_EIGEN_NEAR(Xd_hot, Xd_cold, 1e-6);
  }
}

TEST(Kinematics, JointTrigFromAnAnchorIsExactToRounding) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> step(-3e-3, 3e-3);
  detail::JointTrigAnchor anchor;
  Vec4 q(0.3, -1.2, 2.0, -0.01);
  double worst = 0.0;
  for (int k = 0; k < 20000; ++k) {
    for (int i = 0; i < 4; ++i) q[i] += step(rng);
    Vec4 c, s;
    detail::joint_trig(q, anchor, c, s);
    for (int i = 0; i < 4; ++i) {
      worst = std::max({worst, std::abs(c[i] - std::cos(q[i])), std::abs(s[i] - std::sin(q[i]))});
    }
  }
  EXPECT_LE(worst, 1e-15);
}

TEST(Kinematics, JacobianMatchesCentralDifferences) {
  const Model model;
  std::mt19937_64 rng(3);
  const double h = 1e-6;
  for (int n = 0; n < kSamples; ++n) {
    const Vec4 X = testing::random_pose(rng);
    Mat4 Jm;
    ASSERT_EQ(model.jacobian(X, Jm), ModelStatus::kOk);
    Mat4 fd;
    for (int j = 0; j < 4; ++j) {
      Vec4 qp, qm;
      ASSERT_EQ(model.inverse_kinematics(X + h * Vec4::Unit(j), qp), ModelStatus::kOk);
      ASSERT_EQ(model.inverse_kinematics(X - h * Vec4::Unit(j), qm), ModelStatus::kOk);
      fd.col(j) = (qp - qm) / (2 * h);
    }
    // Central differences: error O(h^2 |q'''|) plus roundoff O(eps/h); 1e-6 relative is ample.
    EXPECT_EIGEN_NEAR(Jm, fd, 1e-6 * std::max(1.0, Jm.cwiseAbs().maxCoeff()));
  }
}

TEST(Kinematics, JdotXdotMatchesTimeDerivativeOfJacobian) {
  const Model model;
  std::mt19937_64 rng(4);
  const double h = 1e-6;
  for (int n = 0; n < kSamples; ++n) {
    const Vec4 X = testing::random_pose(rng);
    const Vec4 Xd = testing::random_velocity(rng);
    Vec4 jdx;
    ASSERT_EQ(model.jdot_xdot(X, Xd, jdx), ModelStatus::kOk);
    Mat4 Jp, Jmn;
    ASSERT_EQ(model.jacobian(X + h * Xd, Jp), ModelStatus::kOk);
    ASSERT_EQ(model.jacobian(X - h * Xd, Jmn), ModelStatus::kOk);
    const Vec4 fd = (Jp - Jmn) * Xd / (2 * h);
    EXPECT_EIGEN_NEAR(jdx, fd, 1e-6 * std::max(1.0, jdx.cwiseAbs().maxCoeff()));
  }
}

TEST(Kinematics, CartesianVelocityInvertsTheJacobian) {
  const Model model;
  std::mt19937_64 rng(5);
  for (int n = 0; n < 100; ++n) {
    const Vec4 X = testing::random_pose(rng);
    const Vec4 Xd = testing::random_velocity(rng);
    Mat4 Jm;
    ASSERT_EQ(model.jacobian(X, Jm), ModelStatus::kOk);
    Vec4 Xd_back;
    ASSERT_EQ(model.cartesian_velocity(X, Jm * Xd, Xd_back), ModelStatus::kOk);
    EXPECT_EIGEN_NEAR(Xd_back, Xd, 1e-10);
  }
}

TEST(Kinematics, OutOfReachIsAStatusNotANaN) {
  const Model model;
  Vec4 q = Vec4::Constant(7.0);
  EXPECT_EQ(model.inverse_kinematics(Vec4(0, 0, -2.0, 0), q), ModelStatus::kOutOfReach);
  EXPECT_EQ(model.inverse_kinematics(Vec4(1.5, 0, -0.6, 0), q), ModelStatus::kOutOfReach);
  EXPECT_EIGEN_NEAR(q, Vec4::Constant(7.0), 0.0);  // untouched
  Mat4 Jm;
  EXPECT_EQ(model.jacobian(Vec4(0, 0, -2.0, 0), Jm), ModelStatus::kOutOfReach);
  Vec4 X;
  const ForwardKinematicsInfo info = model.forward_kinematics(Vec4::Constant(3.0), model.home_pose(), X);
  EXPECT_NE(info.status, ModelStatus::kOk);
}

TEST(Kinematics, NonFiniteInputIsAStatus) {
  const Model model;
  Vec4 q;
  EXPECT_EQ(model.inverse_kinematics(Vec4(NAN, 0, -0.6, 0), q), ModelStatus::kNotFinite);
  EXPECT_EQ(model.inverse_kinematics(Vec4(0, INFINITY, -0.6, 0), q), ModelStatus::kNotFinite);
  Vec4 out;
  EXPECT_EQ(model.jdot_xdot(model.home_pose(), Vec4(0, NAN, 0, 0), out), ModelStatus::kNotFinite);
  Vec4 X;
  EXPECT_EQ(model.forward_kinematics(Vec4(NAN, 0, 0, 0), model.home_pose(), X).status,
            ModelStatus::kNotFinite);
}

TEST(Kinematics, SerialSingularityAtTheWorkspaceBoundary) {
  // Find by bisection the z where chain 1 stretches straight (|G| = rho) and step just inside.
  const Model model;
  double inside = -0.6, outside = -1.2;
  Vec4 q;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (inside + outside);
    (model.inverse_kinematics(Vec4(0, 0, mid, 0), q) == ModelStatus::kOk ? inside : outside) = mid;
  }
  Mat4 Jm;
  EXPECT_EQ(model.jacobian(Vec4(0, 0, inside, 0), Jm), ModelStatus::kSerialSingularity);
  EXPECT_EQ(model.jacobian(Vec4(0, 0, -0.7, 0), Jm), ModelStatus::kOk);
}

TEST(Kinematics, ParallelSingularityIsDetected) {
  // With the plate joints further out than the motors (r > R), the elbow-out branch passes
  // through q = -acos((r - R) / L_a), where every forearm hangs vertically: A loses the
  // x and y directions. The pose below is that configuration, exactly.
  Params p;
  p.plate_radius = 0.45;
  const Model model(p);
  const double q_vertical = -std::acos((p.plate_radius - p.base_radius) / p.arm_length);
  const Vec4 X(0, 0, -p.arm_length * std::sin(q_vertical) - p.forearm_length, 0);
  Vec4 q;
  ASSERT_EQ(model.inverse_kinematics(X, q), ModelStatus::kOk);
  EXPECT_EIGEN_NEAR(q, Vec4::Constant(q_vertical), 1e-9);
  Mat4 Jm;
  EXPECT_EQ(model.jacobian(X, Jm), ModelStatus::kParallelSingularity);
  Vec4 Xdd;
  EXPECT_EQ(model.forward_dynamics(X, Vec4::Zero(), Vec4::Zero(), Xdd), ModelStatus::kParallelSingularity);
  // Away from it the same robot is regular.
  EXPECT_EQ(model.jacobian(X + Vec4(0, 0, -0.1, 0), Jm), ModelStatus::kOk);
}

TEST(Kinematics, NoHeapAllocation) {
  const Model model;
  const Vec4 X(0.05, -0.03, -0.6, 0.2), Xd(0.3, 0.1, -0.2, 1.0);
  Vec4 q, out, X_fk;
  Mat4 Jm;
  testing::AllocationCounter counter;
  ASSERT_EQ(model.inverse_kinematics(X, q), ModelStatus::kOk);
  ASSERT_EQ(model.jacobian(X, Jm), ModelStatus::kOk);
  ASSERT_EQ(model.jdot_xdot(X, Xd, out), ModelStatus::kOk);
  ASSERT_EQ(model.forward_kinematics(q, model.home_pose(), X_fk).status, ModelStatus::kOk);
  ASSERT_EQ(model.cartesian_velocity(X, Jm * Xd, out), ModelStatus::kOk);
  EXPECT_EQ(counter.count(), 0);
}

}  // namespace
}  // namespace veloce
