// Algorithm 1 (Nesterov's fast gradient with box projection) on problems with known answers.
#include <cmath>
#include <random>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <veloce/error.hpp>
#include <veloce/box_qp.hpp>
#include <veloce/fast_gradient_solver.hpp>

#include "alloc_counter.hpp"

namespace veloce {
namespace {

// J(p) = ½ (p − c)ᵀ H (p − c) on a box, with the exact Lipschitz constant λ_max(H).
class Quadratic final : public BoxProblem {
 public:
  Quadratic(const Eigen::MatrixXd& H, const Eigen::VectorXd& c, double lo = -1.0, double hi = 1.0)
      : H_(H), c_(c), lo_(lo), hi_(hi) {
    L_ = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(H).eigenvalues().maxCoeff();
  }
  int dimension() const noexcept override { return static_cast<int>(c_.size()); }
  void bounds(DecisionVector& lower, DecisionVector& upper) const noexcept override {
    lower = DecisionVector::Constant(dimension(), lo_);
    upper = DecisionVector::Constant(dimension(), hi_);
  }
  double evaluate(const DecisionVector& p, DecisionVector& g) noexcept override {
    ++evaluations;
    const Eigen::VectorXd e = p - c_;
    g = H_ * e;
    return 0.5 * e.dot(H_ * e);
  }
  double lipschitz(const DecisionVector&) noexcept override { return L_; }
  double L() const { return L_; }
  int evaluations = 0;

 private:
  Eigen::MatrixXd H_;
  Eigen::VectorXd c_;
  double lo_, hi_, L_ = 1.0;
};

Eigen::MatrixXd random_spd(int n, double condition, std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  Eigen::MatrixXd A(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) A(i, j) = g(rng);
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(A);
  const Eigen::MatrixXd Q = qr.householderQ();
  Eigen::VectorXd eig(n);
  for (int i = 0; i < n; ++i) eig[i] = std::pow(condition, -static_cast<double>(i) / (n - 1));
  return Q * eig.asDiagonal() * Q.transpose();
}

TEST(FastGradientSolver, ConvergesAtTheNesterovRateOnAQuadraticWithKnownL) {
  // FISTA bound (Beck & Teboulle 2009, Thm 4.4): J(x_k) − J* ≤ 2 L ‖x_0 − x*‖² / (k + 1)².
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::MatrixXd H = random_spd(4, 1e3, rng);
    std::uniform_real_distribution<double> u(-0.8, 0.8);
    const Eigen::VectorXd c = Eigen::VectorXd::NullaryExpr(4, [&] { return u(rng); });
    Quadratic problem(H, c);
    DecisionVector x0 = DecisionVector::Constant(4, 0.9);
    x0[1] = -0.9;
    const double d0 = (x0 - c).squaredNorm();
    FastGradientSettings s;
    s.tolerance = 0.0;
    s.restart = false;  // the bound is for the plain scheme
    for (int k = 1; k <= 60; ++k) {
      s.max_iterations = k;
      DecisionVector x = x0;
      const SolveInfo info = FastGradientSolver(s).solve(problem, x);
      ASSERT_EQ(info.iterations, k);
      EXPECT_LE(info.cost, 2.0 * problem.L() * d0 / ((k + 1.0) * (k + 1.0)) + 1e-15) << "k = " << k;
    }
  }
}

TEST(FastGradientSolver, BeatsPlainProjectedGradientOnIllConditionedProblems) {
  std::mt19937_64 rng(8);
  const Eigen::MatrixXd H = random_spd(4, 1e4, rng);
  const Eigen::VectorXd c = Eigen::VectorXd::Constant(4, 0.3);
  Quadratic problem(H, c);
  // Plain gradient descent needs O(κ) iterations; the accelerated scheme O(√κ).
  FastGradientSettings fast;
  fast.max_iterations = 300;
  fast.tolerance = 0.0;
  FastGradientSettings plain = fast;
  plain.momentum = MomentumRule::kConstant;
  plain.beta = 0.0;
  plain.restart = false;
  DecisionVector a = DecisionVector::Constant(4, -1.0), b = a;
  const double j_fast = FastGradientSolver(fast).solve(problem, a).cost;
  const double j_plain = FastGradientSolver(plain).solve(problem, b).cost;
  EXPECT_LT(j_fast, 0.1 * j_plain);
}

TEST(FastGradientSolver, ProjectsOntoTheBoxAndFindsTheConstrainedOptimum) {
  // Unconstrained optimum at c = (2, −3, 0.5, 0) outside the box [−1, 1]; with H diagonal
  // the constrained optimum is the clipped c.
  Eigen::MatrixXd H = Eigen::Vector4d(1.0, 4.0, 2.0, 3.0).asDiagonal();
  Eigen::VectorXd c(4);
  c << 2.0, -3.0, 0.5, 0.0;
  Quadratic problem(H, c);
  FastGradientSettings s;
  s.max_iterations = 200;
  s.tolerance = 1e-12;
  DecisionVector x = DecisionVector::Constant(4, 5.0);  // infeasible start is projected first
  const SolveInfo info = FastGradientSolver(s).solve(problem, x);
  EXPECT_EQ(info.status, SolverStatus::kConverged);
  EXPECT_NEAR(x[0], 1.0, 1e-12);
  EXPECT_NEAR(x[1], -1.0, 1e-12);
  EXPECT_NEAR(x[2], 0.5, 1e-9);
  EXPECT_NEAR(x[3], 0.0, 1e-9);
  EXPECT_TRUE((x.array() >= -1.0).all() && (x.array() <= 1.0).all());
}

TEST(FastGradientSolver, RespectsAnyBoxTheProblemDeclares) {
  Quadratic problem(Eigen::MatrixXd::Identity(4, 4), Eigen::VectorXd::Constant(4, 0.9), -0.2, 0.3);
  DecisionVector x = DecisionVector::Zero(4);
  FastGradientSolver().solve(problem, x);
  EXPECT_TRUE((x.array() >= -0.2).all() && (x.array() <= 0.3 + 1e-15).all());
  EXPECT_NEAR(x[0], 0.3, 1e-12);
}

TEST(FastGradientSolver, IterationCapBoundsTheWork) {
  std::mt19937_64 rng(9);
  Quadratic problem(random_spd(8, 1e6, rng), Eigen::VectorXd::Constant(8, 0.1));
  FastGradientSettings s;
  s.max_iterations = 7;
  s.tolerance = 0.0;
  DecisionVector x = DecisionVector::Constant(8, 1.0);
  const SolveInfo info = FastGradientSolver(s).solve(problem, x);
  EXPECT_EQ(info.status, SolverStatus::kMaxIterations);
  EXPECT_EQ(info.iterations, 7);
  EXPECT_EQ(problem.evaluations, 8);  // one per iteration plus the returned point
}

TEST(FastGradientSolver, WarmStartAtTheOptimumStopsAtOnce) {
  Quadratic problem(Eigen::MatrixXd::Identity(4, 4), Eigen::VectorXd::Constant(4, 0.25));
  DecisionVector x = DecisionVector::Constant(4, 0.25);
  const SolveInfo info = FastGradientSolver().solve(problem, x);
  EXPECT_EQ(info.status, SolverStatus::kConverged);
  EXPECT_EQ(info.iterations, 1);
}

class NotFinite final : public BoxProblem {
 public:
  int dimension() const noexcept override { return 4; }
  double evaluate(const DecisionVector&, DecisionVector& g) noexcept override {
    g = DecisionVector::Zero(4);
    return std::numeric_limits<double>::quiet_NaN();
  }
  double lipschitz(const DecisionVector&) noexcept override { return 1.0; }
};

TEST(FastGradientSolver, ReportsANonFiniteProblem) {
  NotFinite problem;
  DecisionVector x = DecisionVector::Zero(4);
  EXPECT_EQ(FastGradientSolver().solve(problem, x).status, SolverStatus::kNotFinite);
}

// A fixed-size evaluation, so that the count is the solver's own.
class FixedQuadratic final : public BoxProblem {
 public:
  int dimension() const noexcept override { return 4; }
  double evaluate(const DecisionVector& p, DecisionVector& g) noexcept override {
    g = p - DecisionVector::Constant(4, 0.25);
    return 0.5 * g.squaredNorm();
  }
  double lipschitz(const DecisionVector&) noexcept override { return 1.0; }
};

TEST(FastGradientSolver, SolveDoesNotAllocate) {
  FixedQuadratic problem;
  FastGradientSolver solver;
  DecisionVector x = DecisionVector::Zero(4);
  testing::AllocationCounter counter;
  const SolveInfo info = solver.solve(problem, x);
  EXPECT_EQ(counter.count(), 0);
  EXPECT_EQ(info.status, SolverStatus::kConverged);
}

TEST(FastGradientSolver, RejectsInvalidSettings) {
  FastGradientSettings s;
  s.max_iterations = 0;
  EXPECT_THROW(FastGradientSolver{s}, InvalidArgument);
  s = FastGradientSettings{};
  s.beta = 1.0;
  EXPECT_NE(s.validation_error().find("beta"), std::string::npos);
  s = FastGradientSettings{};
  s.tolerance = -1;
  EXPECT_NE(s.validation_error().find("tolerance"), std::string::npos);
  s = FastGradientSettings{};
  s.lipschitz_safety = 0;
  EXPECT_NE(s.validation_error().find("lipschitz_safety"), std::string::npos);
  s = FastGradientSettings{};
  s.active_set_solves = -1;
  EXPECT_NE(s.validation_error().find("active_set_solves"), std::string::npos);
  s.active_set_solves = 65;
  EXPECT_NE(s.validation_error().find("active_set_solves"), std::string::npos);
}

// ---- The Gauss–Newton mode and its box QPs (box_qp.hpp) ----

// J(p) = ½ (p − c)ᵀ A (p − c) (+ a quartic term when `quartic`), offering a Gauss–Newton model
// whose Hessian is `model_scale` × A: exact for a quadratic at scale 1. Each model evaluation
// advances the fake clock by `eval_us`.
double g_fake_now = 0.0;
double fake_clock() noexcept { return g_fake_now; }

class ModelQuadratic final : public BoxProblem {
 public:
  ModelQuadratic(const Eigen::Matrix4d& A, const Vec4& c, double model_scale = 1.0, double quartic = 0.0)
      : A_(A), c_(c), scale_(model_scale), quartic_(quartic) {}
  int dimension() const noexcept override { return 4; }
  double evaluate(const DecisionVector& p, DecisionVector& g) noexcept override {
    g_fake_now += eval_us;
    return value(p, g);
  }
  double lipschitz(const DecisionVector&) noexcept override { return A_.cwiseAbs().rowwise().sum().maxCoeff(); }
  bool gauss_newton(const DecisionVector& p, double& cost, DecisionVector& g, DecisionMatrix& H) noexcept override {
    ++models;
    g_fake_now += eval_us;
    cost = value(p, g);
    H = scale_ * A_;
    return true;
  }
  double value(const DecisionVector& p, DecisionVector& g) const noexcept {
    const Vec4 e = Vec4(p) - c_;
    g = A_ * e + 4.0 * quartic_ * e.array().cube().matrix();
    return 0.5 * e.dot(A_ * e) + quartic_ * e.array().pow(4).sum();
  }
  int models = 0;
  double eval_us = 0.0;

 private:
  Eigen::Matrix4d A_;
  Vec4 c_;
  double scale_, quartic_;
};

// Exact λ_min of D^{-1/2} A D^{-1/2}, D the row sums of |A|.
double scaled_lambda_min(const Eigen::Matrix4d& A) {
  const Eigen::Vector4d s = A.cwiseAbs().rowwise().sum().cwiseSqrt().cwiseInverse();
  const Eigen::Matrix4d S = s.asDiagonal() * A * s.asDiagonal();
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(S).eigenvalues().minCoeff();
}

double qp_value(const Eigen::Matrix4d& H, const Vec4& g, const Vec4& p, const Vec4& x) {
  const Vec4 d = x - p;
  return g.dot(d) + 0.5 * d.dot(H * d);
}

TEST(BoxQp, MuIsALowerBoundOnTheScaledCurvatureAndNotFarBelowIt) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Matrix4d A = random_spd(4, std::pow(10.0, 1 + trial % 4), rng);
    const Vec4 D = A.cwiseAbs().rowwise().sum();
    Mat4 Li;
    ASSERT_TRUE(scaled_inverse_factor(Mat4(A), Vec4(D.cwiseSqrt().cwiseInverse()), Li));
    const double mu = mu_lower_bound_from_inverse_factor(Li), exact = scaled_lambda_min(A);
    EXPECT_LE(mu, exact * (1 + 1e-12));
    EXPECT_GE(mu, exact / 4.0);  // min(Gershgorin, Frobenius) of a 4×4 is within a factor 2 (√n)
  }
}

TEST(BoxQp, ConvergesAtTheConstantMomentumRateWithKnownMuAndL) {
  // Nesterov (2004), scheme 2.2.19 with constant step: m(x_k) − m* ≤ (1 − √μ)^(k−1) · ½‖p − x*‖²_D
  // in the D-metric (L ≤ 1), x_1 the first projected step. The optimum lies outside the box,
  // so the unconstrained shortcut does not apply and every iterate is a fast gradient one.
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    const Mat4 H = random_spd(4, 1e2, rng);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const Vec4 g = Vec4::NullaryExpr([&] { return 1.5 * u(rng); });
    const Vec4 lower = Vec4::Constant(-1.0), upper = Vec4::Constant(1.0), p = Vec4::Zero();
    Vec4 x_star, D;
    solve_box_qp(H, g, lower, upper, p, 0.0, 20000, x_star, D);
    const double m_star = qp_value(H, g, p, x_star);
    const double r2 = (p - x_star).cwiseProduct(D.cwiseSqrt()).squaredNorm();
    for (int k = 1; k <= 80; ++k) {
      Vec4 x;
      const BoxQpResult r = solve_box_qp(H, g, lower, upper, p, 0.0, k, x, D);
      ASSERT_LE(r.iterations, k);  // fewer: the exact optimum was reached (the test met at 0)
      ASSERT_GT(r.mu, 0.0);
      EXPECT_LE(qp_value(H, g, p, x) - m_star, std::pow(1.0 - std::sqrt(r.mu), k - 1) * 0.5 * r2 + 1e-14)
          << "trial " << trial << ", k = " << k;
    }
  }
}

// A box QP of the kind the Gauss–Newton solver meets: H of condition 10, 100 or 1000 by
// trial, a gradient that often puts the minimum outside a box around the start point p.
struct RandomBoxQp {
  Mat4 H;
  Vec4 g, lower, upper, p;
};

RandomBoxQp random_box_qp(int trial, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  RandomBoxQp q;
  q.H = random_spd(4, std::pow(10.0, 1 + trial % 3), rng);
  q.g = Vec4::NullaryExpr([&] { return 2.0 * u(rng); });
  q.lower = Vec4::Constant(-0.5) + 0.4 * Vec4::NullaryExpr([&] { return u(rng); });
  q.upper = q.lower + Vec4::Constant(0.3) + 0.5 * Vec4::NullaryExpr([&] { return 1.0 + u(rng); });
  q.p = q.lower + 0.5 * (q.upper - q.lower).cwiseProduct(Vec4::NullaryExpr([&] { return 1.0 + u(rng); }));
  return q;
}

TEST(BoxQp, IterationsNeverExceedTheCertificate) {
  std::mt19937_64 rng(21);
  int with_fast_gradient = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const auto [H, g, lower, upper, p] = random_box_qp(trial, rng);
    Vec4 x, D;
    const BoxQpResult r = solve_box_qp(H, g, lower, upper, p, 1e-6, 100000, x, D);
    ASSERT_GT(r.bound, 0);
    EXPECT_TRUE(r.converged);
    EXPECT_LE(r.iterations, r.bound) << "trial " << trial;
    with_fast_gradient += r.iterations > 1 ? 1 : 0;
  }
  EXPECT_GT(with_fast_gradient, 100);  // most trials have active bounds: the certificate is exercised
}

// The active-set solves before the fast gradient iteration (what the Gauss–Newton solver
// uses): the same stopping test, the certificate enlarged by their cap, and the same
// solution as a tight fast gradient solve.
TEST(BoxQp, ActiveSetSolvesKeepTheCertificateAndTheSolution) {
  std::mt19937_64 rng(23);
  int by_solves = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const auto [H, g, lower, upper, p] = random_box_qp(trial, rng);
    Vec4 x, x_star, D;
    solve_box_qp(H, g, lower, upper, p, 0.0, 20000, x_star, D);
    const BoxQpResult r = solve_box_qp(H, g, lower, upper, p, 1e-6, 100000, x, D, 4);
    const BoxQpResult plain = solve_box_qp(H, g, lower, upper, p, 1e-6, 100000, x_star, D);
    ASSERT_GT(r.bound, 0);
    EXPECT_TRUE(r.converged);
    EXPECT_LE(r.iterations, r.bound) << "trial " << trial;
    EXPECT_LE(r.iterations, plain.iterations + 4) << "trial " << trial;
    solve_box_qp(H, g, lower, upper, p, 0.0, 20000, x_star, D);
    const double m_star = qp_value(H, g, p, x_star);
    EXPECT_LE(qp_value(H, g, p, x) - m_star, 1e-9 * std::max(1.0, std::abs(m_star))) << "trial " << trial;
    by_solves += r.iterations > 1 && r.iterations <= 5 && plain.iterations > 5 ? 1 : 0;
  }
  EXPECT_GT(by_solves, 50);  // the solves replace many fast gradient iterations (86 of 400 here)
}

// The active-set phase works on copies of H and the vectors at their fixed capacity: no heap,
// on the unrolled 4-dimensional path and on the runtime-sized one (8 variables at q = 2).
TEST(BoxQp, TheActiveSetPhaseDoesNotAllocate) {
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int by_the_phase = 0;
  for (int n : {4, 8}) {
    for (int trial = 0; trial < 20; ++trial) {
      // Prepared outside the counter (the random matrix is heap-allocated).
      const DecisionMatrix H = random_spd(n, 1e2, rng);
      const DecisionVector g = DecisionVector::NullaryExpr(n, [&] { return 0.5 * u(rng); });
      const DecisionVector lower = DecisionVector::Constant(n, -0.2), upper = DecisionVector::Constant(n, 0.2);
      const DecisionVector p = DecisionVector::Zero(n);
      DecisionVector x(n), D(n);
      BoxQpResult r;
      long allocations = 0;
      if (n == 4) {
        const Mat4 H4 = H;
        const Vec4 g4 = g, l4 = lower, u4 = upper, p4 = p;
        Vec4 x4, D4;
        testing::AllocationCounter counter;
        r = solve_box_qp(H4, g4, l4, u4, p4, 1e-6, 500, x4, D4, 10);
        allocations = counter.count();
      } else {
        testing::AllocationCounter counter;
        r = solve_box_qp(H, g, lower, upper, p, 1e-6, 500, x, D, 10);
        allocations = counter.count();
      }
      EXPECT_EQ(allocations, 0) << "n = " << n << ", trial " << trial;
      EXPECT_TRUE(r.converged);
      by_the_phase += r.iterations >= 2 && r.iterations <= 11 ? 1 : 0;
    }
  }
  EXPECT_GT(by_the_phase, 30);  // the phase ran (the unconstrained minimizer left the box)
}

TEST(BoxQp, ActiveSetSolvesCountAgainstTheIterationCap) {
  std::mt19937_64 rng(29);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    const Mat4 H = random_spd(4, 1e3, rng);
    const Vec4 g = Vec4::NullaryExpr([&] { return 3.0 * u(rng); });
    const Vec4 lower = Vec4::Constant(-0.2), upper = Vec4::Constant(0.2), p = Vec4::Zero();
    for (int cap = 1; cap <= 6; ++cap) {
      Vec4 x, D;
      const BoxQpResult r = solve_box_qp(H, g, lower, upper, p, 0.0, cap, x, D, 4);
      EXPECT_LE(r.iterations, cap);
      EXPECT_TRUE((x.array() >= lower.array()).all() && (x.array() <= upper.array()).all());
    }
  }
}

TEST(FastGradientSolver, GaussNewtonSolvesAQuadraticInOneModel) {
  std::mt19937_64 rng(3);
  const Eigen::Matrix4d A = random_spd(4, 1e3, rng);
  ModelQuadratic problem(A, Vec4(0.3, -0.2, 0.5, 2.0));  // one coordinate's optimum outside the box
  DecisionVector x = DecisionVector::Zero(4);
  const SolveInfo info = FastGradientSolver().solve(problem, x);
  EXPECT_EQ(info.status, SolverStatus::kConverged);
  EXPECT_EQ(info.linearizations, 2);  // the model, and the check at its solution
  EXPECT_LE(info.iterations, info.iteration_bound);
  EXPECT_DOUBLE_EQ(x[3], 1.0);
}

TEST(FastGradientSolver, TimeBudgetReturnsTheBestIterateWithAFakeClock) {
  std::mt19937_64 rng(4);
  const Eigen::Matrix4d A = random_spd(4, 1e2, rng);
  // The model's Hessian is 3× too large: each model step goes a third of the way, so the
  // solver needs many models, and the budget stops it.
  ModelQuadratic problem(A, Vec4(0.3, -0.2, 0.5, -0.4), 3.0, 0.5);
  problem.eval_us = 10.0;
  FastGradientSettings s;
  s.max_linearizations = 50;
  s.time_budget_us = 35.0;
  FastGradientSolver solver(s);
  solver.set_clock(&fake_clock);
  g_fake_now = 1000.0;
  const DecisionVector warm = DecisionVector::Constant(4, 0.9);
  DecisionVector g(4);
  const double warm_cost = problem.value(warm, g);
  DecisionVector x = warm;
  const SolveInfo info = solver.solve(problem, x);
  EXPECT_EQ(info.status, SolverStatus::kTimeLimit);
  // Models at 10, 20, 30 µs; a fourth would end at 40 > 35: stop after three.
  EXPECT_EQ(problem.models, 3);
  EXPECT_EQ(info.linearizations, 3);
  EXPECT_LE(info.cost, warm_cost);
  EXPECT_NEAR(info.cost, problem.value(x, g), 1e-15);
  // Off by default: the same problem runs to convergence.
  problem.models = 0;
  FastGradientSettings unlimited = s;
  unlimited.time_budget_us = 0.0;
  unlimited.max_linearizations = 1000;
  FastGradientSolver free_solver(unlimited);
  free_solver.set_clock(&fake_clock);
  DecisionVector y = warm;
  EXPECT_EQ(free_solver.solve(problem, y).status, SolverStatus::kConverged);
  // Without the Gauss–Newton model, Algorithm 1 honours the budget too.
  FastGradientSettings legacy = s;
  legacy.gauss_newton = false;
  legacy.max_iterations = 1000;
  legacy.time_budget_us = 5.0;  // one evaluation (10 µs) spends it
  FastGradientSolver legacy_solver(legacy);
  legacy_solver.set_clock(&fake_clock);
  DecisionVector z = warm;
  const SolveInfo li = legacy_solver.solve(problem, z);
  EXPECT_EQ(li.status, SolverStatus::kTimeLimit);
  EXPECT_EQ(li.iterations, 1);
}

TEST(FastGradientSolver, GaussNewtonNeverReturnsWorseThanTheWarmStart) {
  // A model that overpromises (Hessian 0.2× the truth, steps 5× too long) is corrected by
  // halving: the result never costs more than the warm start, whatever the cap.
  std::mt19937_64 rng(8);
  for (int trial = 0; trial < 30; ++trial) {
    const Eigen::Matrix4d A = random_spd(4, 1e2, rng);
    ModelQuadratic problem(A, Vec4(0.3, -0.2, 0.5, -0.4), 0.2, 0.1);
    for (int cap = 1; cap <= 6; ++cap) {
      FastGradientSettings s;
      s.max_linearizations = cap;
      const DecisionVector warm = DecisionVector::Constant(4, trial % 2 ? 0.9 : -0.7);
      DecisionVector g(4), x = warm;
      const double warm_cost = problem.evaluate(warm, g);
      const SolveInfo info = FastGradientSolver(s).solve(problem, x);
      EXPECT_LE(info.cost, warm_cost);
      EXPECT_LE(info.linearizations, cap);
    }
  }
}

TEST(FastGradientSolver, GaussNewtonSolveDoesNotAllocate) {
  std::mt19937_64 rng(9);
  const Eigen::Matrix4d A = random_spd(4, 1e2, rng);
  ModelQuadratic problem(A, Vec4(0.3, -0.2, 0.5, 1.4), 1.5, 0.1);
  FastGradientSettings s;
  s.time_budget_us = 1e6;
  FastGradientSolver solver(s);
  DecisionVector x = DecisionVector::Constant(4, 0.9);
  testing::AllocationCounter counter;
  solver.solve(problem, x);
  EXPECT_EQ(counter.count(), 0);
}

}  // namespace
}  // namespace veloce
