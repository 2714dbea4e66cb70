// Algorithm 1 (Nesterov's fast gradient with box projection) on problems with known answers.
#include <cmath>
#include <random>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <veloce/error.hpp>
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
}

}  // namespace
}  // namespace veloce
