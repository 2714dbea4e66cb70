// Dynamics of docs/model.md §3: mass matrices, agreement of the Cartesian and joint forms,
// inverse dynamics, gravity at home, energy conservation, no allocation.
#include <random>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <veloce/model.hpp>
#include <veloce/plant.hpp>

#include "alloc_counter.hpp"
#include "eigen_testing.hpp"
#include "workspace_sampling.hpp"

namespace veloce {
namespace {

constexpr int kSamples = 300;

TEST(Dynamics, JointMassMatrixIsSymmetricPositiveDefinite) {
  const Model model;
  std::mt19937_64 rng(11);
  for (int n = 0; n < kSamples; ++n) {
    const Vec4 X = testing::random_pose(rng);
    JointDynamics jd;
    ASSERT_EQ(model.joint_dynamics(X, Vec4::Zero(), jd), ModelStatus::kOk);
    EXPECT_EIGEN_NEAR(jd.M, jd.M.transpose(), 1e-12 * jd.M.norm());
    const Eigen::SelfAdjointEigenSolver<Mat4> eig(jd.M);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
    // Never lighter than the bare actuators.
    EXPECT_GE(eig.eigenvalues().minCoeff(), model.constants().I_tot * (1 - 1e-12));
  }
}

TEST(Dynamics, CartesianAndJointFormsAgree) {
  const Model model;
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> torque(-8.0, 8.0);
  for (int n = 0; n < kSamples; ++n) {
    const Vec4 X = testing::random_pose(rng);
    const Vec4 Xd = testing::random_velocity(rng);
    const Vec4 tau(torque(rng), torque(rng), torque(rng), torque(rng));
    Vec4 Xdd, jdx;
    ASSERT_EQ(model.forward_dynamics(X, Xd, tau, Xdd), ModelStatus::kOk);
    ASSERT_EQ(model.jdot_xdot(X, Xd, jdx), ModelStatus::kOk);
    Mat4 Jm;
    ASSERT_EQ(model.jacobian(X, Jm), ModelStatus::kOk);
    const Vec4 qd = Jm * Xd;
    const Vec4 qdd = Jm * Xdd + jdx;
    JointDynamics jd;
    ASSERT_EQ(model.joint_dynamics(X, Xd, jd), ModelStatus::kOk);
    const Vec4 tau_joint = jd.M * qdd + jd.Nqd + jd.G;
    EXPECT_EIGEN_NEAR(tau_joint, tau, 1e-9 * std::max(1.0, tau.norm()));
    (void)qd;
  }
}

TEST(Dynamics, InverseDynamicsInvertsForwardDynamics) {
  const Model model;
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> torque(-8.0, 8.0);
  for (int n = 0; n < kSamples; ++n) {
    const Vec4 X = testing::random_pose(rng);
    const Vec4 Xd = testing::random_velocity(rng);
    const Vec4 tau(torque(rng), torque(rng), torque(rng), torque(rng));
    Vec4 Xdd, tau_back;
    ASSERT_EQ(model.forward_dynamics(X, Xd, tau, Xdd), ModelStatus::kOk);
    ASSERT_EQ(model.inverse_dynamics(X, Xd, Xdd, tau_back), ModelStatus::kOk);
    EXPECT_EIGEN_NEAR(tau_back, tau, 1e-9);
  }
}

TEST(Dynamics, HoldingTorqueIsTheJointGravity) {
  const Model model;
  std::mt19937_64 rng(14);
  for (int n = 0; n < 50; ++n) {
    const Vec4 X = testing::random_pose(rng);
    JointDynamics jd;
    ASSERT_EQ(model.joint_dynamics(X, Vec4::Zero(), jd), ModelStatus::kOk);
    Vec4 Xdd;
    ASSERT_EQ(model.forward_dynamics(X, Vec4::Zero(), jd.G, Xdd), ModelStatus::kOk);
    EXPECT_EIGEN_NEAR(Xdd, Vec4::Zero(), 1e-10);
  }
}

TEST(Dynamics, GravityAtHomeMatchesStaticVirtualWork) {
  // Independent statics: G(q) = dU/dq with the potential U(X(q)) evaluated through
  // forward kinematics, differentiated numerically in joint space.
  const Model model;
  const Vec4 home = model.home_pose();
  JointDynamics jd;
  ASSERT_EQ(model.joint_dynamics(home, Vec4::Zero(), jd), ModelStatus::kOk);
  const double h = 1e-6;
  Vec4 dU;
  for (int j = 0; j < 4; ++j) {
    Vec4 Xp, Xm;
    ASSERT_EQ(model.forward_kinematics(h * Vec4::Unit(j), home, Xp).status, ModelStatus::kOk);
    ASSERT_EQ(model.forward_kinematics(-h * Vec4::Unit(j), home, Xm).status, ModelStatus::kOk);
    double Up = 0, Um = 0;
    ASSERT_EQ(model.energy(Xp, Vec4::Zero(), Up), ModelStatus::kOk);
    ASSERT_EQ(model.energy(Xm, Vec4::Zero(), Um), ModelStatus::kOk);
    dU[j] = (Up - Um) / (2 * h);
  }
  EXPECT_EIGEN_NEAR(jd.G, dU, 1e-7);
  // docs/model.md §3: about -0.7 N m per motor (the plate hangs from arms pushed down by q > 0).
  for (int j = 0; j < 4; ++j) {
    EXPECT_LT(jd.G[j], -0.5);
    EXPECT_GT(jd.G[j], -0.9);
  }
}

TEST(Dynamics, EnergyIsConservedWithZeroTorque) {
  // RK4 at 0.1 ms over 0.1 s from a moving start on the ideal plant.
  Plant plant(Params{}, PlantOptions::ideal());
  const Vec4 X0(0.02, -0.01, -0.62, 0.1), Xd0(0.2, -0.1, 0.1, 1.0);
  plant.reset(X0, Xd0);
  double E0 = 0;
  ASSERT_EQ(plant.model().energy(X0, Xd0, E0), ModelStatus::kOk);
  double worst = 0, scale = std::abs(E0);
  for (int k = 0; k < 1000; ++k) {
    ASSERT_EQ(plant.step(Vec4::Zero()).status, ModelStatus::kOk);
    double E = 0;
    ASSERT_EQ(plant.model().energy(plant.pose(), plant.pose_velocity(), E), ModelStatus::kOk);
    worst = std::max(worst, std::abs(E - E0));
  }
  // The plate fell and moved: the test is not trivially at rest.
  EXPECT_GT((plant.pose() - X0).norm(), 1e-3);
  EXPECT_LT(worst / scale, 1e-9) << "E0 = " << E0;
}

TEST(Dynamics, BadInputsAreStatuses) {
  const Model model;
  const Vec4 home = model.home_pose();
  Vec4 out;
  EXPECT_EQ(model.forward_dynamics(home, Vec4::Zero(), Vec4(NAN, 0, 0, 0), out), ModelStatus::kNotFinite);
  EXPECT_EQ(model.forward_dynamics(Vec4(0, 0, -3, 0), Vec4::Zero(), Vec4::Zero(), out),
            ModelStatus::kOutOfReach);
  EXPECT_EQ(model.inverse_dynamics(home, Vec4::Zero(), Vec4(0, INFINITY, 0, 0), out),
            ModelStatus::kNotFinite);
  double E = 0;
  EXPECT_EQ(model.energy(Vec4(0, 0, -3, 0), Vec4::Zero(), E), ModelStatus::kOutOfReach);
}

TEST(Dynamics, NoHeapAllocation) {
  const Model model;
  const Vec4 X(0.05, -0.03, -0.6, 0.2), Xd(0.3, 0.1, -0.2, 1.0), tau(1, -2, 3, -4);
  Vec4 Xdd, tau_back;
  JointDynamics jd;
  double E = 0;
  testing::AllocationCounter counter;
  ASSERT_EQ(model.forward_dynamics(X, Xd, tau, Xdd), ModelStatus::kOk);
  ASSERT_EQ(model.joint_dynamics(X, Xd, jd), ModelStatus::kOk);
  ASSERT_EQ(model.inverse_dynamics(X, Xd, Xdd, tau_back), ModelStatus::kOk);
  ASSERT_EQ(model.energy(X, Xd, E), ModelStatus::kOk);
  EXPECT_EQ(counter.count(), 0);
}

}  // namespace
}  // namespace veloce
