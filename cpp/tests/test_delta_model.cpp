// The Delta robot's kernel (cpp/include/veloce/delta/, docs/delta.md) against computations
// that share none of its formulas: Newton on the closure equations for the forward
// kinematics, finite differences of the inverse kinematics for J_m, kinetic and potential
// energy summed over the point masses' positions for M and G, and an RK4 energy balance.

// The kernel's headers first: they must compile (and link) on their own.
#include <veloce/delta/delta_dynamics.hpp>
#include <veloce/delta/delta_kinematics.hpp>
#include <veloce/delta/delta_params.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <gtest/gtest.h>
#include <unsupported/Eigen/AutoDiff>

namespace {

using namespace veloce::delta;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// ---- Independent geometry: straight from the description, by std::cos/sin of φ_i.

Vec3 u(int i) { return Vec3(std::cos(i * 2.0 * kPi / 3.0), std::sin(i * 2.0 * kPi / 3.0), 0.0); }

Vec3 elbow(const DeltaParams& p, int i, double qi) {
  return (p.base_radius + p.arm_length * std::cos(qi)) * u(i) - p.arm_length * std::sin(qi) * Vec3::UnitZ();
}

Vec3 arm_centre(const DeltaParams& p, int i, double qi) {
  return (p.base_radius + 0.5 * p.arm_length * std::cos(qi)) * u(i) - 0.5 * p.arm_length * std::sin(qi) * Vec3::UnitZ();
}

// Newton on f_i(P) = ‖P + R_e u_i − B_i‖² − L_b², from below the base.
bool newton_fk(const DeltaParams& p, const Vec3& q, Vec3& P) {
  P = Vec3(0.0, 0.0, -0.7);
  for (int it = 0; it < 100; ++it) {
    Vec3 f = Vec3::Zero();
    Mat3 J = Mat3::Zero();
    for (int i = 0; i < 3; ++i) {
      const Vec3 n = P + p.platform_radius * u(i) - elbow(p, i, q[i]);
      f[i] = n.squaredNorm() - p.forearm_length * p.forearm_length;
      J.row(i) = 2.0 * n.transpose();
    }
    const Vec3 step = J.partialPivLu().solve(-f);
    P += step;
    if (step.norm() < 1e-15) return true;
  }
  // converged to rounding is fine: check the residual
  for (int i = 0; i < 3; ++i) {
    const double r = (P + p.platform_radius * u(i) - elbow(p, i, q[i])).norm() - p.forearm_length;
    if (std::abs(r) > 1e-13) return false;
  }
  return true;
}

// Point masses and rotors of the simplified model, each from its position in space: the arm
// as a uniform rod (centre L_a/2, inertia m_a L_a²/12 about it: the parallel-axis theorem is
// not assumed), the rotor I_act, half of each forearm pair at its elbow, the other halves
// with the platform and gripper at P.
double kinetic_from_positions(const DeltaParams& p, const Vec3& q, const Vec3& qd) {
  const double h = 1e-5;
  Vec3 Pp = Vec3::Zero(), Pm = Vec3::Zero();
  EXPECT_TRUE(newton_fk(p, q + h * qd, Pp));
  EXPECT_TRUE(newton_fk(p, q - h * qd, Pm));
  const Vec3 vP = (Pp - Pm) / (2 * h);
  double T = 0.5 * (p.platform_mass + p.payload_mass + 3 * 0.5 * p.forearm_mass) * vP.squaredNorm();
  for (int i = 0; i < 3; ++i) {
    const Vec3 vB = (elbow(p, i, q[i] + h * qd[i]) - elbow(p, i, q[i] - h * qd[i])) / (2 * h);
    const Vec3 vG = (arm_centre(p, i, q[i] + h * qd[i]) - arm_centre(p, i, q[i] - h * qd[i])) / (2 * h);
    T += 0.5 * (0.5 * p.forearm_mass) * vB.squaredNorm();
    T += 0.5 * p.arm_mass * vG.squaredNorm() + 0.5 * (p.arm_mass * p.arm_length * p.arm_length / 12.0) * qd[i] * qd[i];
    T += 0.5 * p.actuator_inertia * qd[i] * qd[i];
  }
  return T;
}

double potential_from_positions(const DeltaParams& p, const Vec3& q) {
  Vec3 P = Vec3::Zero();
  EXPECT_TRUE(newton_fk(p, q, P));
  double U = (p.platform_mass + p.payload_mass + 1.5 * p.forearm_mass) * p.gravity * P.z();
  for (int i = 0; i < 3; ++i) {
    U += 0.5 * p.forearm_mass * p.gravity * elbow(p, i, q[i]).z();
    U += p.arm_mass * p.gravity * arm_centre(p, i, q[i]).z();
  }
  return U;
}

double rel(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return (a - b).norm() / std::max(b.norm(), 1e-300); }

// Poses spread over the useful workspace (and a little beyond the cycle's region).
std::vector<Vec3> workspace_grid() {
  std::vector<Vec3> out;
  for (double x = -0.30; x <= 0.30 + 1e-9; x += 0.05)
    for (double y = -0.30; y <= 0.30 + 1e-9; y += 0.05)
      for (double z = -1.00; z <= -0.55 + 1e-9; z += 0.05) out.emplace_back(x, y, z);
  return out;
}

std::vector<Vec3> random_regular_poses(int count, unsigned seed) {
  const DeltaParams p;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> xy(-0.25, 0.25), z(-0.95, -0.6);
  std::vector<Vec3> out;
  while (static_cast<int>(out.size()) < count) {
    const Vec3 P(xy(rng), xy(rng), z(rng));
    DeltaGeometry<double> g;
    if (ok(geometry(p, P, g)) && parallel_conditioning(g.A) > 0.2) out.push_back(P);
  }
  return out;
}

// ---- Parameters

TEST(DeltaParams, DefaultsAndDerivedQuantities) {
  const DeltaParams p;
  EXPECT_STREQ(p.validate(), "");
  EXPECT_NEAR(p.arm_inertia(), 0.0105, 1e-15);
  EXPECT_NEAR(p.motor_inertia(), 0.0200, 1e-15);  // 0.005 + 0.0105 + 0.09 · 0.05
  EXPECT_NEAR(p.platform_point_mass(), 0.45, 1e-15);
  EXPECT_NEAR(p.arm_gravity_moment(), (0.3 * 0.05 + 0.35 * 0.15) * 9.81, 1e-15);
  EXPECT_EQ(p.encoder_counts_per_rev, 20000);
  EXPECT_EQ(p.torque_limit, 20.0);
}

TEST(DeltaParams, ValidateNamesTheField) {
  const auto msg = [](auto edit) {
    DeltaParams p;
    edit(p);
    return std::string(p.validate());
  };
  EXPECT_NE(msg([](DeltaParams& p) { p.arm_length = 0; }).find("arm_length"), std::string::npos);
  EXPECT_NE(msg([](DeltaParams& p) { p.base_radius = -1; }).find("base_radius"), std::string::npos);
  EXPECT_NE(msg([](DeltaParams& p) { p.forearm_length = std::nan(""); }).find("forearm_length"), std::string::npos);
  EXPECT_NE(msg([](DeltaParams& p) { p.arm_mass = -0.1; }).find("arm_mass"), std::string::npos);
  EXPECT_NE(msg([](DeltaParams& p) { p.payload_mass = INFINITY; }).find("payload_mass"), std::string::npos);
  EXPECT_NE(msg([](DeltaParams& p) { p.torque_limit = 0; }).find("torque_limit"), std::string::npos);
  EXPECT_NE(msg([](DeltaParams& p) { p.encoder_counts_per_rev = 0; }).find("encoder"), std::string::npos);
  EXPECT_NE(msg([](DeltaParams& p) { p.forearm_length = 0.45; }).find("impossible geometry"), std::string::npos);
  EXPECT_NE(msg([](DeltaParams& p) {
              p.arm_mass = p.actuator_inertia = p.forearm_mass = p.platform_mass = 0;
            }).find("impossible dynamics"),
            std::string::npos);
  EXPECT_EQ(msg([](DeltaParams& p) { p.payload_mass = 1.0; }), "");
}

// ---- Kinematics

TEST(DeltaKinematics, HomePose) {
  const DeltaParams p;
  const Vec3 home = home_pose(p);
  EXPECT_NEAR(home.z(), -std::sqrt(0.8 * 0.8 - 0.45 * 0.45), 1e-15);
  EXPECT_NEAR(home.z(), -0.661438, 1e-6);
  Vec3 P = Vec3::Zero(), q = Vec3::Zero();
  ASSERT_EQ(forward_kinematics(p, Vec3::Zero().eval(), P), DeltaStatus::kOk);
  EXPECT_LT((P - home).norm(), 1e-15);
  ASSERT_EQ(inverse_kinematics(p, home, q), DeltaStatus::kOk);
  EXPECT_LT(q.cwiseAbs().maxCoeff(), 1e-15);
}

TEST(DeltaKinematics, InverseThenForwardRoundTripOnAGrid) {
  const DeltaParams p;
  int tested = 0;
  double worst_pose = 0, worst_newton = 0, worst_closure = 0, min_cond = 1;
  for (const Vec3& P : workspace_grid()) {
    DeltaGeometry<double> g;
    if (!ok(geometry(p, P, g))) continue;
    ++tested;
    min_cond = std::min(min_cond, parallel_conditioning(g.A));
    Vec3 q = Vec3::Zero(), back = Vec3::Zero(), newton = Vec3::Zero();
    ASSERT_EQ(inverse_kinematics(p, P, q), DeltaStatus::kOk);
    EXPECT_EQ(q, g.q);
    for (int i = 0; i < 3; ++i) {
      const double closure = (P + p.platform_radius * u(i) - elbow(p, i, q[i])).norm() - p.forearm_length;
      worst_closure = std::max(worst_closure, std::abs(closure));
    }
    ASSERT_EQ(forward_kinematics(p, q, back), DeltaStatus::kOk) << P.transpose();
    worst_pose = std::max(worst_pose, (back - P).cwiseAbs().maxCoeff());
    ASSERT_TRUE(newton_fk(p, q, newton));
    worst_newton = std::max(worst_newton, (newton - back).cwiseAbs().maxCoeff());
  }
  std::printf("IK->FK grid: %d poses, max |FK(IK(P)) - P| = %.3g m, |FK - Newton| = %.3g m, closure %.3g m; min conditioning %.3f\n",
              tested, worst_pose, worst_newton, worst_closure, min_cond);
  EXPECT_GT(tested, 500);
  EXPECT_LE(worst_pose, 1e-9);
  EXPECT_LE(worst_newton, 1e-9);
  EXPECT_LE(worst_closure, 1e-12);
}

TEST(DeltaKinematics, ForwardThenInverseRoundTripOnAJointGrid) {
  const DeltaParams p;
  int tested = 0;
  double worst = 0;
  for (double a = -40; a <= 80; a += 10)
    for (double b = -40; b <= 80; b += 10)
      for (double c = -40; c <= 80; c += 10) {
        const Vec3 q(a * kDeg, b * kDeg, c * kDeg);
        Vec3 P = Vec3::Zero(), back = Vec3::Zero();
        if (!ok(forward_kinematics(p, q, P))) continue;
        ++tested;
        EXPECT_LT(P.z(), 0.0);
        ASSERT_EQ(inverse_kinematics(p, P, back), DeltaStatus::kOk);
        worst = std::max(worst, (back - q).cwiseAbs().maxCoeff());
      }
  std::printf("FK->IK joint grid: %d configurations, max |IK(FK(q)) - q| = %.3g rad\n", tested, worst);
  EXPECT_GT(tested, 1000);
  EXPECT_LE(worst, 1e-9);
}

// Where G = E the textbook root (−F − √Δ)/(G − E) is 0/0 (the other root is q = π): on the
// axis at z = −√(L_b² − (R_b − R_e − L_a)²) for every chain at once.
TEST(DeltaKinematics, InverseKinematicsWhereTheTextbookHalfAngleFormIsZeroOverZero) {
  const DeltaParams p;
  const double z = -std::sqrt(std::pow(p.forearm_length, 2) - std::pow(p.base_radius - p.platform_radius - p.arm_length, 2));
  for (double dz : {0.0, 1e-12, -1e-12, 1e-7}) {
    const Vec3 P(0, 0, z + dz);
    Vec3 q = Vec3::Zero(), back = Vec3::Zero();
    ASSERT_EQ(inverse_kinematics(p, P, q), DeltaStatus::kOk);
    for (int i = 0; i < 3; ++i) {
      EXPECT_LT(std::abs((P + p.platform_radius * u(i) - elbow(p, i, q[i])).norm() - p.forearm_length), 1e-15);
      EXPECT_GT(q[i], 0.0);
      EXPECT_LT(q[i], kPi / 2);
    }
    ASSERT_EQ(forward_kinematics(p, q, back), DeltaStatus::kOk);
    EXPECT_LT((back - P).norm(), 1e-14);
  }
}

TEST(DeltaKinematics, JacobianMatchesFiniteDifferencesOfInverseKinematics) {
  const DeltaParams p;
  double worst = 0;
  for (const Vec3& P : random_regular_poses(200, 1)) {
    Mat3 Jm = Mat3::Zero(), fd = Mat3::Zero();
    ASSERT_EQ(inverse_jacobian(p, P, Jm), DeltaStatus::kOk);
    const double h = 1e-6;
    for (int j = 0; j < 3; ++j) {
      Vec3 qp = Vec3::Zero(), qm = Vec3::Zero();
      ASSERT_TRUE(ok(inverse_kinematics(p, (P + h * Vec3::Unit(j)).eval(), qp)));
      ASSERT_TRUE(ok(inverse_kinematics(p, (P - h * Vec3::Unit(j)).eval(), qm)));
      fd.col(j) = (qp - qm) / (2 * h);
    }
    worst = std::max(worst, rel(Jm, fd));
  }
  std::printf("J_m vs central differences of IK: max relative error %.3g\n", worst);
  EXPECT_LE(worst, 1e-7);
}

TEST(DeltaKinematics, JacobianMatchesForwardModeAutomaticDifferentiation) {
  using AD = Eigen::AutoDiffScalar<Eigen::Vector3d>;
  const DeltaParams p;
  double worst = 0;
  for (const Vec3& P : random_regular_poses(50, 2)) {
    Vec3T<AD> Pa = Vec3T<AD>::Zero();
    for (int j = 0; j < 3; ++j) Pa[j] = AD(P[j], 3, j);
    Vec3T<AD> qa = Vec3T<AD>::Zero();
    ASSERT_EQ(inverse_kinematics(p, Pa, qa), DeltaStatus::kOk);
    Mat3 ad = Mat3::Zero(), Jm = Mat3::Zero();
    for (int i = 0; i < 3; ++i) ad.row(i) = qa[i].derivatives().transpose();
    ASSERT_EQ(inverse_jacobian(p, P, Jm), DeltaStatus::kOk);
    worst = std::max(worst, rel(Jm, ad));
    // and the forward kinematics' derivative is J_m⁻¹
    Vec3 q = Vec3::Zero();
    ASSERT_TRUE(ok(inverse_kinematics(p, P, q)));
    Vec3T<AD> qv = Vec3T<AD>::Zero(), Pv = Vec3T<AD>::Zero();
    for (int j = 0; j < 3; ++j) qv[j] = AD(q[j], 3, j);
    ASSERT_EQ(forward_kinematics(p, qv, Pv), DeltaStatus::kOk);
    Mat3 dP = Mat3::Zero();
    for (int i = 0; i < 3; ++i) dP.row(i) = Pv[i].derivatives().transpose();
    worst = std::max(worst, rel(dP * Jm, Mat3::Identity()));
  }
  EXPECT_LE(worst, 1e-12);
}

TEST(DeltaKinematics, JdotXdotMatchesFiniteDifferencesOfTheJacobian) {
  const DeltaParams p;
  std::mt19937 rng(3);
  std::normal_distribution<double> n01;
  double worst = 0, worst_second = 0;
  for (const Vec3& P : random_regular_poses(200, 4)) {
    const Vec3 Xd(n01(rng), n01(rng), n01(rng));
    Vec3 jd = Vec3::Zero();
    ASSERT_EQ(jdot_xdot(p, P, Xd, jd), DeltaStatus::kOk);
    const double h = 1e-6;
    Mat3 Jp = Mat3::Zero(), Jm_ = Mat3::Zero();
    ASSERT_TRUE(ok(inverse_jacobian(p, (P + h * Xd).eval(), Jp)));
    ASSERT_TRUE(ok(inverse_jacobian(p, (P - h * Xd).eval(), Jm_)));
    const Vec3 fd = (Jp - Jm_) * Xd / (2 * h);
    worst = std::max(worst, rel(jd, fd));
    // a second route: q(t) = IK(P + t Ẋ) has q̈(0) = J̇_m Ẋ
    const double k = 1e-4;
    Vec3 q0 = Vec3::Zero(), qp = Vec3::Zero(), qm = Vec3::Zero();
    ASSERT_TRUE(ok(inverse_kinematics(p, P, q0)));
    ASSERT_TRUE(ok(inverse_kinematics(p, (P + k * Xd).eval(), qp)));
    ASSERT_TRUE(ok(inverse_kinematics(p, (P - k * Xd).eval(), qm)));
    worst_second = std::max(worst_second, rel(jd, (qp - 2 * q0 + qm) / (k * k)));
  }
  std::printf("J̇_m Ẋ vs differences of J_m Ẋ: %.3g, vs second differences of IK: %.3g\n", worst, worst_second);
  EXPECT_LE(worst, 1e-7);
  EXPECT_LE(worst_second, 1e-5);
}

TEST(DeltaKinematics, CartesianVelocityInvertsTheJacobian) {
  const DeltaParams p;
  for (const Vec3& P : random_regular_poses(50, 5)) {
    const Vec3 qd(0.3, -1.2, 0.7);
    Vec3 Xd = Vec3::Zero();
    Mat3 Jm = Mat3::Zero();
    ASSERT_EQ(cartesian_velocity(p, P, qd, Xd), DeltaStatus::kOk);
    ASSERT_EQ(inverse_jacobian(p, P, Jm), DeltaStatus::kOk);
    EXPECT_LT((Jm * Xd - qd).norm(), 1e-12);
  }
}

TEST(DeltaKinematics, SingularityMeasures) {
  const DeltaParams p;
  DeltaGeometry<double> g;
  ASSERT_EQ(geometry(p, home_pose(p), g), DeltaStatus::kOk);
  // at home n_i = −(R_b + L_a − R_e) u_i + z e_z: |det A| / L_b³ in closed form
  const double r = p.base_radius + p.arm_length - p.platform_radius, z = home_pose(p).z();
  const double expected = 3.0 * std::sqrt(3.0) / 2.0 * r * r * std::abs(z) / std::pow(p.forearm_length, 3);
  EXPECT_NEAR(parallel_conditioning(g.A), expected, 1e-14);
  EXPECT_EQ(parallel_conditioning(Mat3((Mat3() << 1, 0, 0, 0, 1, 0, 1, 1, 0).finished())), 0.0);
  // Forearms all horizontal, the classic parallel singularity, is out of the default robot's
  // reach (it would need R_b + L_a cos q − R_e = L_b). A robot with R_e > R_b has it at
  // q_i = 120° (arms inward, forearms horizontal and radial): the two intersections of the
  // spheres merge there, and the forward kinematics must not return a pose.
  DeltaParams wide;
  wide.base_radius = 0.05;
  wide.platform_radius = 0.2;
  wide.forearm_length = 0.3;
  ASSERT_STREQ(wide.validate(), "");
  Vec3 P = Vec3::Zero();
  const DeltaStatus st = forward_kinematics(wide, Vec3::Constant(120 * kDeg).eval(), P);
  EXPECT_TRUE(st == DeltaStatus::kParallelSingularity || st == DeltaStatus::kNoIntersection) << to_string(st);
  EXPECT_EQ(P, Vec3::Zero());
  // forearms 1e-14 m longer put the modes h ≈ 8e-8 m apart: still merged (h < 1e-6 L_b)...
  wide.forearm_length = 0.3 + 1e-14;
  EXPECT_EQ(forward_kinematics(wide, Vec3::Constant(120 * kDeg).eval(), P), DeltaStatus::kParallelSingularity);
  // ...and 0.1 mm longer, h ≈ 8 mm: a pose, with a small but regular conditioning (of the
  // forearms of this assembly, not of the inverse kinematics' elbow-out branch at P)
  wide.forearm_length = 0.3 + 1e-4;
  ASSERT_EQ(forward_kinematics(wide, Vec3::Constant(120 * kDeg).eval(), P), DeltaStatus::kOk);
  Mat3 Aw = Mat3::Zero();
  for (int i = 0; i < 3; ++i) Aw.row(i) = (P + wide.platform_radius * u(i) - elbow(wide, i, 120 * kDeg)).transpose();
  EXPECT_GT(parallel_conditioning(Aw), 1e-3);
  EXPECT_LT(parallel_conditioning(Aw), 0.1);
  wide.forearm_length = 0.3;
  // and its elbow-out inverse kinematics at that platform position takes the other branch
  Vec3 q = Vec3::Zero();
  ASSERT_EQ(inverse_kinematics(wide, Vec3(0, 0, -0.3 * std::sin(120 * kDeg)), q), DeltaStatus::kOk);
  EXPECT_LT(q.cwiseAbs().maxCoeff(), 1e-12);
  // the reach boundary, arm and forearm aligned: beyond it out of reach, just inside it a
  // serial singularity (inverse kinematics exists, J_m does not)
  const double top = -std::sqrt(std::pow(p.arm_length + p.forearm_length, 2) - std::pow(p.base_radius - p.platform_radius, 2));
  EXPECT_EQ(inverse_kinematics(p, Vec3(0, 0, top - 1e-6), q), DeltaStatus::kOutOfReach);
  ASSERT_EQ(inverse_kinematics(p, Vec3(0, 0, top + 1e-14), q), DeltaStatus::kOk);
  EXPECT_EQ(geometry(p, Vec3(0, 0, top + 1e-14), g), DeltaStatus::kSerialSingularity);
  EXPECT_EQ(geometry(p, Vec3(0, 0, top + 1e-3), g), DeltaStatus::kOk);
}

TEST(DeltaKinematics, BadInputsGiveStatusesNotNaN) {
  const DeltaParams p;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Vec3 sentinel(7, 7, 7);
  Vec3 out = sentinel;
  Mat3 J = Mat3::Constant(7);
  EXPECT_EQ(inverse_kinematics(p, Vec3(0, 0, -2.0), out), DeltaStatus::kOutOfReach);
  EXPECT_EQ(inverse_kinematics(p, Vec3(1.5, 0, -0.7), out), DeltaStatus::kOutOfReach);
  EXPECT_EQ(inverse_kinematics(p, Vec3(0, 0, 1.5), out), DeltaStatus::kOutOfReach);
  EXPECT_EQ(inverse_kinematics(p, Vec3(nan, 0, -0.7), out), DeltaStatus::kNotFinite);
  EXPECT_EQ(inverse_kinematics(p, Vec3(0, INFINITY, -0.7), out), DeltaStatus::kNotFinite);
  EXPECT_EQ(forward_kinematics(p, Vec3(0, nan, 0), out), DeltaStatus::kNotFinite);
  // forearms too short to meet: the three spheres have no common point
  DeltaParams shortf;
  shortf.forearm_length = 0.46;
  EXPECT_EQ(forward_kinematics(shortf, Vec3(-180 * kDeg, -90 * kDeg, 60 * kDeg), out), DeltaStatus::kNoIntersection);
  // arms turned in to q = ±120°: every sphere centre on the z axis
  EXPECT_EQ(forward_kinematics(p, Vec3(120 * kDeg, -120 * kDeg, 120 * kDeg), out), DeltaStatus::kCollinearCentres);
  EXPECT_EQ(inverse_jacobian(p, Vec3(0, 0, -2.0), J), DeltaStatus::kOutOfReach);
  EXPECT_EQ(jdot_xdot(p, home_pose(p), Vec3(nan, 0, 0), out), DeltaStatus::kNotFinite);
  EXPECT_EQ(cartesian_velocity(p, home_pose(p), Vec3(nan, 0, 0), out), DeltaStatus::kNotFinite);
  EXPECT_EQ(out, sentinel);
  EXPECT_EQ(J, Mat3::Constant(7));
}

TEST(DeltaKinematics, FunctionsAreNoexcept) {
  const DeltaParams p;
  Vec3 v = Vec3::Zero();
  Mat3 m = Mat3::Zero();
  DeltaJointDynamics<double> jd;
  DeltaEnergy<double> e;
  double u0;
  static_assert(noexcept(inverse_kinematics(p, v, v)));
  static_assert(noexcept(forward_kinematics(p, v, v)));
  static_assert(noexcept(inverse_jacobian(p, v, m)));
  static_assert(noexcept(jdot_xdot(p, v, v, v)));
  static_assert(noexcept(forward_dynamics(p, v, v, v, v)));
  static_assert(noexcept(inverse_dynamics(p, v, v, v, v)));
  static_assert(noexcept(joint_dynamics(p, v, v, jd)));
  static_assert(noexcept(energy(p, v, v, e)));
  static_assert(noexcept(potential_energy(p, v, u0)));
  static_assert(noexcept(p.validate()));
  SUCCEED();
}

// ---- Dynamics

TEST(DeltaDynamics, HomeFigures) {
  const DeltaParams p;
  Vec3 G = Vec3::Zero();
  ASSERT_EQ(joint_gravity(p, home_pose(p), G), DeltaStatus::kOk);
  // arm: −(L_a m_f/2 + m_a L_a/2) g; platform: −m_p g L_a / 3 by symmetry (docs/delta.md §3)
  const double expected = -(0.3 * 0.05 + 0.35 * 0.15) * 9.81 - 0.45 * 9.81 * 0.3 / 3.0;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(G[i], expected, 1e-12);
  std::printf("home: z = %.6f m, G = %.6f N m per motor, I_tot = %.4f kg m^2\n", home_pose(p).z(), G[0],
              p.motor_inertia());
  Mat3 M = Mat3::Zero();
  ASSERT_EQ(joint_mass_matrix(p, home_pose(p), M), DeltaStatus::kOk);
  std::printf("home: M diagonal %.6f, off-diagonal %.6f kg m^2\n", M(0, 0), M(0, 1));
}

TEST(DeltaDynamics, MassMatrixIsTheHessianOfTheKineticEnergy) {
  const DeltaParams p;
  double worst = 0;
  for (const Vec3& P : random_regular_poses(40, 6)) {
    Vec3 q = Vec3::Zero();
    ASSERT_TRUE(ok(inverse_kinematics(p, P, q)));
    Vec3 Pf = Vec3::Zero();
    ASSERT_TRUE(ok(forward_kinematics(p, q, Pf)));
    Mat3 M = Mat3::Zero();
    ASSERT_EQ(joint_mass_matrix(p, Pf, M), DeltaStatus::kOk);
    // T is quadratic in q̇ (velocities are linear in q̇, differences included): polarization
    Mat3 H = Mat3::Zero();
    for (int i = 0; i < 3; ++i) H(i, i) = 2.0 * kinetic_from_positions(p, q, Vec3::Unit(i));
    for (int i = 0; i < 3; ++i)
      for (int j = i + 1; j < 3; ++j)
        H(i, j) = H(j, i) = kinetic_from_positions(p, q, (Vec3::Unit(i) + Vec3::Unit(j)).eval()) -
                            0.5 * H(i, i) - 0.5 * H(j, j);
    worst = std::max(worst, rel(M, H));
  }
  std::printf("M vs Hessian of T from the masses' positions: max relative error %.3g\n", worst);
  EXPECT_LE(worst, 1e-7);
}

TEST(DeltaDynamics, MassMatrixSymmetricPositiveDefinite) {
  for (double payload : {0.0, 2.0}) {
    DeltaParams p;
    p.payload_mass = payload;
    for (const Vec3& P : random_regular_poses(100, 7)) {
      Mat3 M = Mat3::Zero();
      ASSERT_EQ(joint_mass_matrix(p, P, M), DeltaStatus::kOk);
      EXPECT_LE((M - M.transpose()).norm(), 1e-15 * M.norm());
      const Eigen::SelfAdjointEigenSolver<Mat3> eig(M);
      EXPECT_GE(eig.eigenvalues().minCoeff(), p.motor_inertia() * (1 - 1e-12));
    }
  }
}

TEST(DeltaDynamics, GravityIsTheGradientOfThePotential) {
  double worst = 0;
  for (double payload : {0.0, 1.5}) {
    DeltaParams p;
    p.payload_mass = payload;
    std::vector<Vec3> poses = random_regular_poses(30, 8);
    poses.push_back(home_pose(p));
    for (const Vec3& P : poses) {
      Vec3 q = Vec3::Zero(), G = Vec3::Zero(), fd = Vec3::Zero();
      ASSERT_TRUE(ok(inverse_kinematics(p, P, q)));
      ASSERT_EQ(joint_gravity(p, P, G), DeltaStatus::kOk);
      const double h = 1e-6;
      for (int j = 0; j < 3; ++j) {
        fd[j] = (potential_from_positions(p, q + h * Vec3::Unit(j)) - potential_from_positions(p, q - h * Vec3::Unit(j))) /
                (2 * h);
      }
      worst = std::max(worst, rel(G, fd));
      // the kernel's own potential agrees with the masses' one (same zero: the motor plane)
      double U;
      ASSERT_EQ(potential_energy(p, P, U), DeltaStatus::kOk);
      EXPECT_NEAR(U, potential_from_positions(p, q), 1e-12);
    }
  }
  std::printf("G vs gradient of U(FK(q)): max relative error %.3g\n", worst);
  EXPECT_LE(worst, 1e-7);
}

TEST(DeltaDynamics, KineticEnergyFromTheMasses) {
  const DeltaParams p;
  for (const Vec3& P : random_regular_poses(20, 9)) {
    const Vec3 Xd(0.4, -0.2, 0.9);
    DeltaEnergy<double> e;
    ASSERT_EQ(energy(p, P, Xd, e), DeltaStatus::kOk);
    Vec3 q = Vec3::Zero(), qd = Vec3::Zero();
    ASSERT_TRUE(ok(inverse_kinematics(p, P, q)));
    Mat3 Jm = Mat3::Zero();
    ASSERT_TRUE(ok(inverse_jacobian(p, P, Jm)));
    qd = Jm * Xd;
    EXPECT_NEAR(e.kinetic, kinetic_from_positions(p, q, qd), 1e-8 * e.kinetic);
  }
}

TEST(DeltaDynamics, InverseDynamicsInvertsForwardDynamicsAndTheJointFormAgrees) {
  const DeltaParams p;
  std::mt19937 rng(10);
  std::normal_distribution<double> n01;
  double worst_inv = 0, worst_joint = 0;
  for (const Vec3& P : random_regular_poses(200, 11)) {
    const Vec3 Xd(n01(rng), n01(rng), n01(rng));
    const Vec3 tau = 5.0 * Vec3(n01(rng), n01(rng), n01(rng));
    Vec3 Xdd = Vec3::Zero(), back = Vec3::Zero();
    ASSERT_EQ(forward_dynamics(p, P, Xd, tau, Xdd), DeltaStatus::kOk);
    ASSERT_EQ(inverse_dynamics(p, P, Xd, Xdd, back), DeltaStatus::kOk);
    worst_inv = std::max(worst_inv, rel(back, tau));
    Mat3 Jm = Mat3::Zero();
    Vec3 jd = Vec3::Zero();
    ASSERT_TRUE(ok(inverse_jacobian(p, P, Jm)));
    ASSERT_TRUE(ok(jdot_xdot(p, P, Xd, jd)));
    const Vec3 qdd = Jm * Xdd + jd;
    DeltaJointDynamics<double> d;
    ASSERT_EQ(joint_dynamics(p, P, Xd, d), DeltaStatus::kOk);
    worst_joint = std::max(worst_joint, rel(d.M * qdd + d.coriolis + d.gravity, tau));
  }
  std::printf("inverse(forward(tau)) vs tau: %.3g; M qdd + N qd + G vs tau: %.3g\n", worst_inv, worst_joint);
  EXPECT_LE(worst_inv, 1e-12);
  EXPECT_LE(worst_joint, 1e-12);
}

TEST(DeltaDynamics, GravityTorqueHoldsTheRobotStill) {
  const DeltaParams p;
  for (const Vec3& P : random_regular_poses(50, 12)) {
    Vec3 G = Vec3::Zero(), Xdd = Vec3::Zero();
    ASSERT_TRUE(ok(joint_gravity(p, P, G)));
    ASSERT_EQ(forward_dynamics(p, P, Vec3::Zero().eval(), G, Xdd), DeltaStatus::kOk);
    EXPECT_LT(Xdd.norm(), 1e-12);
  }
}

TEST(DeltaDynamics, RunsOnAutomaticDifferentiationScalars) {
  using AD = Eigen::AutoDiffScalar<Eigen::Matrix<double, 9, 1>>;
  const DeltaParams p;
  const Vec3 P(0.05, -0.1, -0.75), Xd(0.3, 0.1, -0.2), tau(1.0, -0.5, 0.2);
  Vec3T<AD> Pa = Vec3T<AD>::Zero(), Xda = Vec3T<AD>::Zero(), taua = Vec3T<AD>::Zero(), Xdda = Vec3T<AD>::Zero();
  for (int j = 0; j < 3; ++j) {
    Pa[j] = AD(P[j], 9, j);
    Xda[j] = AD(Xd[j], 9, 3 + j);
    taua[j] = AD(tau[j], 9, 6 + j);
  }
  ASSERT_EQ(forward_dynamics(p, Pa, Xda, taua, Xdda), DeltaStatus::kOk);
  Vec3 Xdd = Vec3::Zero();
  ASSERT_EQ(forward_dynamics(p, P, Xd, tau, Xdd), DeltaStatus::kOk);
  // values as the double kernel; the torque derivative is the inverse Cartesian mass matrix
  // times J_mᵀ, checked by a central difference
  const double h = 1e-6;
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(Xdda[j].value(), Xdd[j], 1e-13);
    Vec3 plus = Vec3::Zero(), minus = Vec3::Zero();
    ASSERT_TRUE(ok(forward_dynamics(p, P, Xd, (tau + h * Vec3::Unit(0)).eval(), plus)));
    ASSERT_TRUE(ok(forward_dynamics(p, P, Xd, (tau - h * Vec3::Unit(0)).eval(), minus)));
    EXPECT_NEAR(Xdda[j].derivatives()[6], (plus[j] - minus[j]) / (2 * h), 1e-7);
    ASSERT_TRUE(ok(forward_dynamics(p, (P + h * Vec3::Unit(2)).eval(), Xd, tau, plus)));
    ASSERT_TRUE(ok(forward_dynamics(p, (P - h * Vec3::Unit(2)).eval(), Xd, tau, minus)));
    EXPECT_NEAR(Xdda[j].derivatives()[2], (plus[j] - minus[j]) / (2 * h), 1e-5);
  }
}

// RK4 on (P, Ẋ) with the work W = ∫ Γᵀ q̇ dt as a third state: E(t) − E(0) − W(t) is then
// the integrator's error alone.
struct EnergyRun {
  double max_kinetic = 0, max_work = 0, worst_balance = 0;
  bool ok = true;
};

// zero_order_hold: the torque of each step's start held over the step (a sampled controller;
// the random torques' jumps then fall between steps, where RK4 does not see them).
template <class Torque>
EnergyRun integrate(const DeltaParams& p, Vec3 P, Vec3 Xd, Torque torque, double duration, double dt,
                    bool zero_order_hold = false) {
  struct State {
    Vec3 P = Vec3::Zero(), Xd = Vec3::Zero();
    double W;
  };
  double t_step = 0;
  const auto deriv = [&](const State& s, double t, State& ds) {
    Mat3 Jm = Mat3::Zero();
    Vec3 Xdd = Vec3::Zero();
    const Vec3 tau = torque(zero_order_hold ? t_step : t);
    if (!ok(inverse_jacobian(p, s.P, Jm)) || !ok(forward_dynamics(p, s.P, s.Xd, tau, Xdd))) return false;
    ds = State{s.Xd, Xdd, tau.dot(Jm * s.Xd)};
    return true;
  };
  const auto axpy = [](const State& s, double a, const State& d) { return State{s.P + a * d.P, s.Xd + a * d.Xd, s.W + a * d.W}; };
  EnergyRun run;
  State s{P, Xd, 0.0};
  DeltaEnergy<double> e0, e;
  if (!ok(energy(p, P, Xd, e0))) return EnergyRun{0, 0, 0, false};
  const int steps = static_cast<int>(std::lround(duration / dt));
  for (int k = 0; k < steps; ++k) {
    const double t = k * dt;
    t_step = t;
    State k1, k2, k3, k4;
    if (!deriv(s, t, k1) || !deriv(axpy(s, dt / 2, k1), t + dt / 2, k2) ||
        !deriv(axpy(s, dt / 2, k2), t + dt / 2, k3) || !deriv(axpy(s, dt, k3), t + dt, k4)) {
      run.ok = false;
      return run;
    }
    s = State{s.P + dt / 6 * (k1.P + 2 * k2.P + 2 * k3.P + k4.P), s.Xd + dt / 6 * (k1.Xd + 2 * k2.Xd + 2 * k3.Xd + k4.Xd),
              s.W + dt / 6 * (k1.W + 2 * k2.W + 2 * k3.W + k4.W)};
    if (!ok(energy(p, s.P, s.Xd, e))) {
      run.ok = false;
      return run;
    }
    run.max_kinetic = std::max(run.max_kinetic, e.kinetic);
    run.max_work = std::max(run.max_work, std::abs(s.W));
    run.worst_balance = std::max(run.worst_balance, std::abs(e.total() - e0.total() - s.W));
  }
  return run;
}

TEST(DeltaDynamics, EnergyBalanceUnderRandomTorques) {
  const DeltaParams p;
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> amp(-1.5, 1.5), freq(5, 40), phase(0, 2 * kPi);
  Vec3 G0 = Vec3::Zero();
  const Vec3 P0(0.04, -0.03, -0.78), Xd0(0.2, -0.3, 0.1);
  ASSERT_TRUE(ok(joint_gravity(p, P0, G0)));
  for (int trial = 0; trial < 3; ++trial) {
    std::array<double, 9> c{};
    for (int i = 0; i < 3; ++i) {
      c[3 * i] = amp(rng);
      c[3 * i + 1] = freq(rng);
      c[3 * i + 2] = phase(rng);
    }
    const auto torque = [&](double t) {
      Vec3 tau = G0;
      for (int i = 0; i < 3; ++i) tau[i] += c[3 * i] * std::sin(2 * kPi * c[3 * i + 1] * t + c[3 * i + 2]);
      return tau;
    };
    const EnergyRun run = integrate(p, P0, Xd0, torque, 0.2, 1e-4);
    ASSERT_TRUE(run.ok);
    const double scale = std::max(run.max_work, run.max_kinetic);
    std::printf("energy balance, trial %d: |E - E0 - W| <= %.3g J, max |W| %.3g J, max T %.3g J (relative %.3g)\n", trial,
                run.worst_balance, run.max_work, run.max_kinetic, run.worst_balance / scale);
    EXPECT_GT(run.max_work, 1e-3);
    EXPECT_LE(run.worst_balance, 1e-9 * scale);
  }
}

TEST(DeltaDynamics, EnergyBalanceUnderRandomSampledTorques) {
  const DeltaParams p;
  std::mt19937 rng(14);
  std::uniform_real_distribution<double> level(-2.0, 2.0);
  Vec3 G0 = Vec3::Zero();
  const Vec3 P0(-0.05, 0.06, -0.80), Xd0(-0.1, 0.2, 0.05);
  ASSERT_TRUE(ok(joint_gravity(p, P0, G0)));
  // a new random torque about gravity compensation every 1 ms, held (10 RK4 steps each)
  std::vector<Vec3> levels(200);
  for (Vec3& l : levels) l = G0 + Vec3(level(rng), level(rng), level(rng));
  const auto torque = [&](double t) { return levels[std::min<std::size_t>(199, static_cast<std::size_t>(t / 1e-3 + 1e-9))]; };
  const EnergyRun run = integrate(p, P0, Xd0, torque, 0.2, 1e-4, true);
  ASSERT_TRUE(run.ok);
  const double scale = std::max(run.max_work, run.max_kinetic);
  std::printf("energy balance, sampled random torques: |E - E0 - W| <= %.3g J, max |W| %.3g J, max T %.3g J (relative %.3g)\n",
              run.worst_balance, run.max_work, run.max_kinetic, run.worst_balance / scale);
  EXPECT_GT(run.max_work, 1e-3);
  EXPECT_LE(run.worst_balance, 1e-9 * scale);
}

TEST(DeltaDynamics, EnergyConservedWithoutTorque) {
  const DeltaParams p;
  const EnergyRun run = integrate(p, Vec3(0.05, 0.02, -0.70), Vec3(0.3, -0.2, 0.8), [](double) { return Vec3::Zero().eval(); },
                            0.2, 1e-4);
  ASSERT_TRUE(run.ok);
  std::printf("energy conservation at zero torque: |E - E0| <= %.3g J, max T %.3g J (relative %.3g)\n",
              run.worst_balance, run.max_kinetic, run.worst_balance / run.max_kinetic);
  EXPECT_LE(run.worst_balance, 1e-9 * run.max_kinetic);
}

TEST(DeltaDynamics, BadInputsGiveStatusesNotNaN) {
  const DeltaParams p;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Vec3 sentinel(7, 7, 7), home = home_pose(p);
  Vec3 out = sentinel;
  DeltaEnergy<double> e;
  e.kinetic = e.potential = 7;
  EXPECT_EQ(forward_dynamics(p, home, Vec3(0, 0, 0), Vec3(nan, 0, 0), out), DeltaStatus::kNotFinite);
  EXPECT_EQ(forward_dynamics(p, Vec3(0, 0, -2), Vec3(0, 0, 0), Vec3(0, 0, 0), out), DeltaStatus::kOutOfReach);
  EXPECT_EQ(inverse_dynamics(p, home, Vec3(0, 0, 0), Vec3(0, nan, 0), out), DeltaStatus::kNotFinite);
  EXPECT_EQ(joint_gravity(p, Vec3(nan, 0, -0.7), out), DeltaStatus::kNotFinite);
  EXPECT_EQ(energy(p, Vec3(3, 0, -0.7), Vec3(0, 0, 0), e), DeltaStatus::kOutOfReach);
  // finite but overflowing: a status, not an infinity
  EXPECT_EQ(energy(p, home, Vec3(1e300, 0, 0), e), DeltaStatus::kNotFinite);
  EXPECT_EQ(inverse_dynamics(p, home, Vec3(1e300, 0, 0), Vec3(0, 0, 0), out), DeltaStatus::kNotFinite);
  EXPECT_EQ(forward_dynamics(p, home, Vec3(0, 1e300, 0), Vec3(0, 0, 0), out), DeltaStatus::kNotFinite);
  EXPECT_EQ(jdot_xdot(p, home, Vec3(0, 0, 1e300), out), DeltaStatus::kNotFinite);
  DeltaJointDynamics<double> jd;
  jd.M.setConstant(7);
  EXPECT_EQ(joint_dynamics(p, home, Vec3(1e300, 1e300, 0), jd), DeltaStatus::kNotFinite);
  EXPECT_EQ(jd.M, Mat3::Constant(7));
  EXPECT_EQ(out, sentinel);
  EXPECT_EQ(e.kinetic, 7);
}

// ---- The Adept-style cycle of the later benchmark (docs/delta.md §5)

TEST(DeltaWorkspace, AdeptCycleAtTheWorkingHeight) {
  const DeltaParams p;
  constexpr double z_work = -0.80, rise = 0.025, across = 0.305;
  double q_min = 1e9, q_max = -1e9, worst_cond = 1e9, worst_serial = 1e9, worst_gravity = 0;
  // every azimuth of the 305 mm move, along the whole path (up, across, down)
  for (double azimuth = 0; azimuth < 360; azimuth += 15) {
    Vec3 lo = Vec3::Constant(1e9), hi = Vec3::Constant(-1e9);
    const Vec3 d(std::cos(azimuth * kDeg), std::sin(azimuth * kDeg), 0);
    const Vec3 start = z_work * Vec3::UnitZ() - 0.5 * across * d;
    std::vector<Vec3> path;
    for (int k = 0; k <= 25; ++k) path.push_back(start + rise * k / 25.0 * Vec3::UnitZ());
    for (int k = 0; k <= 305; ++k) path.push_back(start + rise * Vec3::UnitZ() + across * k / 305.0 * d);
    for (int k = 0; k <= 25; ++k) path.push_back(start + across * d + rise * (1 - k / 25.0) * Vec3::UnitZ());
    for (const Vec3& P : path) {
      DeltaGeometry<double> g;
      ASSERT_EQ(geometry(p, P, g), DeltaStatus::kOk) << P.transpose();
      lo = lo.cwiseMin(g.q);
      hi = hi.cwiseMax(g.q);
      q_min = std::min(q_min, g.q.minCoeff());
      q_max = std::max(q_max, g.q.maxCoeff());
      worst_cond = std::min(worst_cond, parallel_conditioning(g.A));
      for (int i = 0; i < 3; ++i) worst_serial = std::min(worst_serial, std::abs(g.b[i]) / (p.arm_length * p.forearm_length));
      // gravity alone must be far below the torque limit along the cycle
      Vec3 G = Vec3::Zero();
      ASSERT_TRUE(ok(joint_gravity(p, P, G)));
      EXPECT_LT(G.cwiseAbs().maxCoeff(), 0.1 * p.torque_limit);
      worst_gravity = std::max(worst_gravity, G.cwiseAbs().maxCoeff());
    }
    if (azimuth == 0 || azimuth == 90) {
      std::printf("Adept cycle along azimuth %.0f deg: q1 [%.2f, %.2f], q2 [%.2f, %.2f], q3 [%.2f, %.2f] deg\n", azimuth,
                  lo[0] / kDeg, hi[0] / kDeg, lo[1] / kDeg, hi[1] / kDeg, lo[2] / kDeg, hi[2] / kDeg);
    }
  }
  std::printf("Adept cycle at z = %.3f m: q in [%.2f, %.2f] deg, min conditioning %.3f, min |B_ii|/(L_a L_b) %.3f, max |G| %.3f N m\n",
              z_work, q_min / kDeg, q_max / kDeg, worst_cond, worst_serial, worst_gravity);
  EXPECT_GT(worst_cond, 0.5);
  EXPECT_GT(worst_serial, 0.9);
  EXPECT_GT(q_min, 5 * kDeg);
  EXPECT_LT(q_max, 42 * kDeg);
  // "well inside": the same cycle twice as wide, and 100 mm higher or lower, is still regular
  for (double dz : {-0.1, 0.0, 0.1})
    for (double azimuth = 0; azimuth < 360; azimuth += 15) {
      const Vec3 d(std::cos(azimuth * kDeg), std::sin(azimuth * kDeg), 0);
      for (double s = -across; s <= across + 1e-12; s += across / 20) {
        DeltaGeometry<double> g;
        const Vec3 P = (z_work + dz) * Vec3::UnitZ() + s * d;
        ASSERT_EQ(geometry(p, P, g), DeltaStatus::kOk) << P.transpose();
        EXPECT_GT(parallel_conditioning(g.A), 0.3) << P.transpose();
      }
    }
}

}  // namespace
