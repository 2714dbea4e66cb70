// The parameterized NMPC problem: exact gradients against finite differences for every model
// variant (horizon, q, prediction step, PD in the prediction), the fast path against the
// general one, the Lipschitz bound, bounds, and validation.
#include <random>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <veloce/error.hpp>
#include <veloce/nmpc_problem.hpp>
#include <veloce/trajectory.hpp>

#include "alloc_counter.hpp"
#include "eigen_testing.hpp"

namespace veloce {
namespace {

struct Variant {
  int horizon;
  int q;
  int step_periods;
  bool pd_in_prediction;
  bool reference_feedforward = false;
};

std::ostream& operator<<(std::ostream& os, const Variant& v) {
  return os << "N" << v.horizon << "_q" << v.q << "_h" << v.step_periods << (v.pd_in_prediction ? "_pd" : "_nopd")
            << (v.reference_feedforward ? "_ff" : "");
}

struct Fixture {
  Model model;
  PointToPointTrajectory traj = paper_scenario(model);
  ExponentialParameterization param;
  ParameterizedNmpcProblem problem;

  explicit Fixture(const Variant& v, const NmpcCostSettings& base = {})
      : param(make_param(v)), problem(model, param, make_cost(v, base), PdSettings{}) {}

  static ParameterizationSettings make_param(const Variant& v) {
    ParameterizationSettings s;
    s.q = v.q;
    return s;
  }
  static NmpcCostSettings make_cost(const Variant& v, NmpcCostSettings s) {
    s.horizon = v.horizon;
    s.prediction_step_periods = v.step_periods;
    s.pd_in_prediction = v.pd_in_prediction;
    s.reference_feedforward = v.reference_feedforward;
    return s;
  }

  // A state a little off the reference during the first motion, moving.
  ModelStatus prepare(double t = 0.6, const Vec4& last = Vec4(-0.7, -0.6, -0.8, -0.65)) {
    const ReferenceSample r = traj.sample(t);
    const Vec4 X = r.X + Vec4(2e-4, -1e-4, 3e-4, 2e-3);
    const Vec4 Xd = r.Xd + Vec4(1e-3, 2e-3, -1e-3, 1e-2);
    Vec4 q;
    Mat4 Jm;
    model.inverse_kinematics(X, q);
    model.jacobian(X, Jm);
    const Measurement m{q, Jm * Xd};
    return problem.prepare(X, Xd, m, traj, t, last);
  }
};

class NmpcGradient : public ::testing::TestWithParam<Variant> {};

TEST_P(NmpcGradient, MatchesCentralFiniteDifferences) {
  Fixture f(GetParam());
  ASSERT_EQ(f.prepare(), ModelStatus::kOk);
  const int d = f.problem.dimension();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  for (int trial = 0; trial < 5; ++trial) {
    DecisionVector p(d);
    for (int j = 0; j < d; ++j) p[j] = u(rng);
    if (d == 8) p.tail<4>() = DecisionVector::Constant(4, -0.08).head<4>();  // Γ* near the holding torque
    DecisionVector g(d);
    const double J = f.problem.evaluate(p, g);
    ASSERT_TRUE(std::isfinite(J));
    EXPECT_NEAR(J, f.problem.cost(p), 1e-10 * std::abs(J));
    DecisionVector fd(d);
    // A large step: the cost is a quadratic for N_p = 1 (exact central differences) and smooth
    // on the scale of the box otherwise (O(h²) ≈ 1e-6 relative).
    const double h = 1e-3;
    for (int j = 0; j < d; ++j) {
      DecisionVector pp = p, pm = p;
      pp[j] += h;
      pm[j] -= h;
      fd[j] = (f.problem.cost(pp) - f.problem.cost(pm)) / (2 * h);
    }
    const double scale = g.cwiseAbs().maxCoeff();
    ASSERT_GT(scale, 0.0);
    EXPECT_LE((g - fd).cwiseAbs().maxCoeff(), 1e-4 * scale) << "g = " << g.transpose() << "\nfd = " << fd.transpose();
    // The Gauss–Newton model the solver uses: the same cost and gradient, H symmetric positive
    // semi-definite (definite for q = 1 by the move suppression; for q ≥ 2 and N_p = 1 the
    // final torque s does not reach the prediction: b(T_e) = 0).
    double J_gn = 0.0;
    DecisionVector g_gn(d);
    DecisionMatrix H(d, d);
    ASSERT_TRUE(f.problem.gauss_newton(p, J_gn, g_gn, H));
    EXPECT_NEAR(J_gn, J, 1e-12 * std::abs(J));
    EXPECT_LE((g_gn - g).cwiseAbs().maxCoeff(), 1e-12 * scale);
    EXPECT_LE((H - H.transpose()).cwiseAbs().maxCoeff(), 1e-12 * H.cwiseAbs().maxCoeff());
    const Eigen::VectorXd eig = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Eigen::MatrixXd(H)).eigenvalues();
    EXPECT_GE(eig.minCoeff(), -1e-10 * eig.maxCoeff());
    if (d == 4) {
      EXPECT_EQ(Eigen::LLT<DecisionMatrix>(H).info(), Eigen::Success);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Variants, NmpcGradient,
                         ::testing::Values(Variant{1, 1, 1, true}, Variant{1, 1, 1, false}, Variant{1, 2, 1, true},
                                           Variant{3, 1, 1, true}, Variant{3, 2, 1, false}, Variant{5, 1, 10, true},
                                           Variant{10, 3, 5, true}, Variant{20, 1, 1, false}, Variant{5, 1, 1, true},
                                           Variant{10, 1, 1, true}, Variant{20, 1, 1, true}, Variant{20, 1, 10, true},
                                           Variant{20, 2, 10, true}, Variant{1, 1, 1, true, true},
                                           Variant{5, 1, 10, true, true}, Variant{10, 3, 5, false, true},
                                           Variant{20, 1, 10, true, true}),
                         [](const ::testing::TestParamInfo<Variant>& param_info) {
                           std::ostringstream os;
                           os << param_info.param;
                           return os.str();
                         });

TEST(NmpcProblem, LipschitzBoundsTheHessianForOneStep) {
  // N_p = 1 is a quadratic while no bound is active: its Hessian is constant and must not
  // exceed the reported L anywhere in the box.
  Fixture f({1, 1, 1, true});
  ASSERT_EQ(f.prepare(), ModelStatus::kOk);
  const DecisionVector p0 = DecisionVector::Zero(4);
  const double L = f.problem.lipschitz(p0);
  Eigen::Matrix4d H;
  const double h = 1e-3;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      DecisionVector a = p0, b = p0, c = p0, e = p0;
      a[i] += h; a[j] += h;
      b[i] += h; b[j] -= h;
      c[i] -= h; c[j] += h;
      e[i] -= h; e[j] -= h;
      H(i, j) = (f.problem.cost(a) - f.problem.cost(b) - f.problem.cost(c) + f.problem.cost(e)) / (4 * h * h);
    }
  }
  const double lmax = Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(0.5 * (H + H.transpose())).eigenvalues().maxCoeff();
  EXPECT_GT(lmax, 0.0);
  EXPECT_GE(L, lmax * (1 - 1e-6));
  EXPECT_LE(L, 4.0 * lmax);  // and not uselessly loose
}

TEST(NmpcProblem, BoundsKeepTheFirstTorqueInsideTheLimit) {
  Fixture f({1, 1, 1, true});
  const Vec4 last(7.99, -7.97, 0.0, 8.0);
  ASSERT_EQ(f.prepare(0.6, last), ModelStatus::kOk);
  DecisionVector lo, hi;
  f.problem.bounds(lo, hi);
  for (int j = 0; j < 4; ++j) {
    EXPECT_LE(lo[j], hi[j]);
    EXPECT_GE(lo[j], -1.0);
    EXPECT_LE(hi[j], 1.0);
    DecisionVector p = DecisionVector::Zero(4);
    p[j] = hi[j];
    EXPECT_LE(f.problem.first_torque(p)[j], 8.0 + 1e-12);
    p[j] = lo[j];
    EXPECT_GE(f.problem.first_torque(p)[j], -8.0 - 1e-12);
  }
  EXPECT_NEAR(hi[0], 0.01 / 0.05, 1e-9);
  EXPECT_NEAR(hi[3], 0.0, 1e-12);
}

TEST(NmpcProblem, CostIsTheFilteredReferenceOfEq5) {
  // With the state on the reference, the filtered reference is the reference itself; with
  // zero move weight the cost at the torque that produces the reference acceleration is the
  // integration residual only, far below the cost of a wrong torque.
  NmpcCostSettings cost;
  cost.move_weight = 0.0;
  Fixture f({1, 1, 1, false}, cost);
  const double t = 0.6;
  const ReferenceSample r = f.traj.sample(t);
  Vec4 tau;
  ASSERT_EQ(f.model.inverse_dynamics(r.X, r.Xd, r.Xdd, tau), ModelStatus::kOk);
  // Choose Γ(k−1) so that p = 0 applies exactly that torque.
  ASSERT_EQ(f.problem.prepare(r.X, r.Xd, Measurement{r.q, r.qd}, f.traj, t, tau), ModelStatus::kOk);
  const DecisionVector zero = DecisionVector::Zero(4);
  DecisionVector off = zero;
  off[0] = 1.0;
  EXPECT_LT(f.problem.cost(zero), 1e-3 * f.problem.cost(off));
}

TEST(NmpcProblem, EvaluateDoesNotAllocate) {
  // The feedforward variant samples Γ_ff(i) in prepare (detail::sample_targets).
  for (const Variant& v : {Variant{1, 1, 1, true}, Variant{5, 2, 2, true}, Variant{3, 1, 1, true, true}}) {
    Fixture f(v);
    DecisionVector p = DecisionVector::Constant(f.problem.dimension(), 0.1), g(f.problem.dimension());
    testing::AllocationCounter counter;
    ASSERT_EQ(f.prepare(), ModelStatus::kOk);
    f.problem.evaluate(p, g);
    f.problem.lipschitz(p);
    EXPECT_EQ(counter.count(), 0) << v;
  }
}

TEST(NmpcProblem, RejectsInvalidSettings) {
  const Model model;
  const ExponentialParameterization param;
  NmpcCostSettings s;
  s.horizon = 0;
  EXPECT_NE(s.validation_error().find("horizon"), std::string::npos);
  EXPECT_THROW(ParameterizedNmpcProblem(model, param, s, PdSettings{}), InvalidArgument);
  s = NmpcCostSettings{};
  s.horizon = kMaxHorizon + 1;
  EXPECT_NE(s.validation_error().find("horizon"), std::string::npos);
  s = NmpcCostSettings{};
  s.settling_time = 0.0;
  EXPECT_NE(s.validation_error().find("settling_time"), std::string::npos);
  s = NmpcCostSettings{};
  s.pose_weight[1] = -1.0;
  EXPECT_NE(s.validation_error().find("pose_weight"), std::string::npos);
  s = NmpcCostSettings{};
  s.move_weight = NAN;
  EXPECT_NE(s.validation_error().find("move_weight"), std::string::npos);
  s = NmpcCostSettings{};
  s.pose_weight.setZero();
  s.terminal_weight = 0.0;
  EXPECT_NE(s.validation_error().find("weights are all zero"), std::string::npos);
}

TEST(NmpcProblem, NonFiniteStateIsAStatus) {
  Fixture f({1, 1, 1, true});
  const Measurement m{Vec4::Zero(), Vec4::Zero()};
  EXPECT_EQ(f.problem.prepare(Vec4(NAN, 0, -0.6, 0), Vec4::Zero(), m, f.traj, 0.0, Vec4::Zero()),
            ModelStatus::kNotFinite);
  EXPECT_EQ(f.problem.prepare(Vec4(0, 0, -3.0, 0), Vec4::Zero(), m, f.traj, 0.0, Vec4::Zero()),
            ModelStatus::kOutOfReach);
}

}  // namespace
}  // namespace veloce

namespace veloce {
namespace {

// The reference feedforward is the nominal model's inverse dynamics of the reference: at the
// reference state itself, with no NMPC move and no PD error, the predicted acceleration is the
// reference's, and the feedforward is the problem's feedforward().
TEST(NmpcProblem, ReferenceFeedforwardIsTheInverseDynamicsOfTheReference) {
  Model model;
  PointToPointTrajectory traj = paper_scenario(model);
  NmpcCostSettings cost;
  cost.reference_feedforward = true;
  ExponentialParameterization param{ParameterizationSettings{}};
  ParameterizedNmpcProblem problem(model, param, cost, PdSettings{});
  const double t = 0.62;
  const ReferenceSample r = traj.sample(t);
  Vec4 tau_id;
  ASSERT_EQ(model.inverse_dynamics(r.X, r.Xd, r.Xdd, tau_id), ModelStatus::kOk);
  ASSERT_GT(tau_id.cwiseAbs().maxCoeff(), 0.1);  // a moving part of the scenario
  const Measurement m{r.q, r.qd};
  ASSERT_EQ(problem.prepare(r.X, r.Xd, m, traj, t, Vec4::Zero()), ModelStatus::kOk);
  EXPECT_EIGEN_NEAR(problem.feedforward(), tau_id, 1e-12);
  EXPECT_EIGEN_NEAR(problem.acceleration(problem.feedforward()), r.Xdd, 1e-9 * (1.0 + r.Xdd.norm()));

  cost.reference_feedforward = false;
  ParameterizedNmpcProblem plain(model, param, cost, PdSettings{});
  ASSERT_EQ(plain.prepare(r.X, r.Xd, m, traj, t, Vec4::Zero()), ModelStatus::kOk);
  EXPECT_EQ(plain.feedforward(), Vec4::Zero());
}

}  // namespace
}  // namespace veloce
