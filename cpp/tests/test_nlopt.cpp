// The NLopt backends (docs/nlopt.md): NloptBoxSolver and its status mapping, the NLopt-solved
// parameterized NMPC (same optimum as the fast gradient solver), the classical NMPC (exact
// adjoint gradient, bounds, convergence, tracking, maxtime) and the comparison harness.
// No wall-clock assertion is tight: the CI machines are noisy 2-core VMs.
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <veloce/classical_nmpc.hpp>
#include <veloce/clock.hpp>
#include <veloce/error.hpp>
#include <veloce/ex_fast_nmpc_pd.hpp>
#include <veloce/fast_gradient_solver.hpp>
#include <veloce/nlopt_parameterized_nmpc.hpp>
#include <veloce/nlopt_solver.hpp>
#include <veloce/plant.hpp>
#include <veloce/simulation.hpp>
#include <veloce/solver_comparison.hpp>
#include <veloce/trajectory.hpp>

#include "alloc_counter.hpp"
#include "eigen_testing.hpp"

namespace veloce {
namespace {

const std::vector<std::string> kPaperAlgorithms{"LD_SLSQP", "LD_MMA", "LD_LBFGS", "LN_COBYLA", "LN_BOBYQA"};

// J(p) = Σ w_i (p_i − c_i)² on a box: the minimizer is Proj(c), known exactly.
class Quadratic final : public BoxProblem {
 public:
  Quadratic(int n, double scale = 1.0) : n_(n), scale_(scale), c_(n), w_(n) {
    for (int i = 0; i < n; ++i) {
      c_[i] = 0.5 - 0.4 * i;  // 0.5, 0.1, −0.3, −0.7, … : some outside the box below
      w_[i] = 1.0 + i;
    }
  }
  int dimension() const noexcept override { return n_; }
  void bounds(DecisionVector& lower, DecisionVector& upper) const noexcept override {
    lower = DecisionVector::Constant(n_, -0.5);
    upper = DecisionVector::Constant(n_, 1.0);
  }
  double evaluate(const DecisionVector& p, DecisionVector& gradient) noexcept override {
    ++evaluations;
    gradient = (2.0 * scale_ * gradient_sign) * w_.cwiseProduct(p - c_);
    if (nan_after >= 0 && evaluations > nan_after) return std::numeric_limits<double>::quiet_NaN();
    return scale_ * w_.dot((p - c_).cwiseAbs2());
  }
  double lipschitz(const DecisionVector&) noexcept override { return 2.0 * scale_ * w_.maxCoeff(); }
  DecisionVector solution() const { return c_.cwiseMax(-0.5).cwiseMin(1.0); }
  double cost_at(const DecisionVector& p) const { return scale_ * w_.dot((p - c_).cwiseAbs2()); }

  int evaluations = 0;
  double gradient_sign = 1.0;  // −1: a gradient that contradicts the cost
  int nan_after = -1;          // >= 0: the cost turns NaN after this many evaluations

 private:
  int n_;
  double scale_;
  DecisionVector c_, w_;
};

// A reference that is finite now and NaN over the horizon: the prediction's cost turns NaN.
class PoisonedReference final : public Reference {
 public:
  explicit PoisonedReference(const Reference& inner, double now) : inner_(inner), now_(now) {}
  ReferenceSample sample(double t) const noexcept override {
    ReferenceSample s = inner_.sample(t);
    if (t > now_ + 1e-12) s.X.setConstant(std::numeric_limits<double>::quiet_NaN());
    return s;
  }
  double duration() const noexcept override { return inner_.duration(); }

 private:
  const Reference& inner_;
  double now_;
};

// --- Settings, names ------------------------------------------------------------------------

TEST(NloptSettings, DefaultsAreValidAndEveryPaperAlgorithmIsKnown) {
  EXPECT_EQ(NloptSettings{}.validation_error(), "");
  for (const std::string& a : kPaperAlgorithms) {
    EXPECT_TRUE(nlopt_algorithm_known(a)) << a;
    EXPECT_NE(std::find(nlopt_algorithm_names().begin(), nlopt_algorithm_names().end(), a),
              nlopt_algorithm_names().end());
  }
  EXPECT_TRUE(nlopt_algorithm_uses_gradient("LD_SLSQP"));
  EXPECT_FALSE(nlopt_algorithm_uses_gradient("LN_BOBYQA"));
  EXPECT_TRUE(nlopt_algorithm_supports_constraints("LN_COBYLA"));
  EXPECT_FALSE(nlopt_algorithm_supports_constraints("LD_LBFGS"));
}

TEST(NloptSettings, UnknownAlgorithmListsTheValidOnes) {
  NloptSettings s;
  s.algorithm = "LD_NOPE";
  const std::string error = s.validation_error();
  EXPECT_NE(error.find("LD_NOPE"), std::string::npos) << error;
  for (const std::string& a : kPaperAlgorithms) EXPECT_NE(error.find(a), std::string::npos) << error;
  try {
    NloptBoxSolver solver(s);
    FAIL() << "no exception";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("LN_BOBYQA"), std::string::npos) << e.what();
  }
  NloptParameterizedNmpcSettings ns;
  ns.solver.algorithm = "bogus";
  EXPECT_THROW(NloptParameterizedNmpc(Model{}, ns), InvalidArgument);
  ClassicalNmpcSettings cs;
  cs.solver.algorithm = "bogus";
  try {
    ClassicalNmpc c(Model{}, cs);
    FAIL() << "no exception";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("LD_SLSQP"), std::string::npos) << e.what();
  }
}

TEST(NloptSettings, RejectsEachBadValue) {
  const auto rejected = [](auto change, const char* field) {
    NloptSettings s;
    change(s);
    const std::string error = s.validation_error();
    EXPECT_NE(error.find(field), std::string::npos) << field << ": '" << error << "'";
  };
  rejected([](NloptSettings& s) { s.xtol_rel = -1; }, "xtol_rel");
  rejected([](NloptSettings& s) { s.xtol_abs = std::nan(""); }, "xtol_abs");
  rejected([](NloptSettings& s) { s.ftol_rel = -1; }, "ftol_rel");
  rejected([](NloptSettings& s) { s.ftol_abs = -1; }, "ftol_abs");
  rejected([](NloptSettings& s) { s.maxeval = -1; }, "maxeval");
  rejected([](NloptSettings& s) { s.maxtime = -1; }, "maxtime");
  rejected([](NloptSettings& s) { s.initial_step = -1; }, "initial_step");
  rejected(
      [](NloptSettings& s) {
        s.xtol_rel = s.xtol_abs = s.ftol_rel = s.ftol_abs = 0.0;
        s.maxeval = 0;
      },
      "stopping criterion");
}

// --- NloptBoxSolver -------------------------------------------------------------------------

class EveryAlgorithm : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryAlgorithm, FindsTheBoxMinimizerOfAQuadratic) {
  NloptSettings s;
  s.algorithm = GetParam();
  NloptBoxSolver solver(s, 4);
  Quadratic problem(4, 1e-9);  // a tiny cost scale, like the NMPC's: scale_cost copes with it
  DecisionVector p = DecisionVector::Zero(4);
  const SolveInfo info = solver.solve(problem, p);
  EXPECT_EQ(info.status, SolverStatus::kConverged) << to_string(info.status) << " code " << solver.last_nlopt_code();
  const double tol = nlopt_algorithm_uses_gradient(GetParam()) ? 1e-5 : 1e-3;
  EXPECT_EIGEN_NEAR(p, problem.solution(), tol);
  EXPECT_EQ(info.iterations, problem.evaluations);
  EXPECT_NEAR(info.cost, problem.cost_at(p), 0.0);
}

INSTANTIATE_TEST_SUITE_P(Nlopt, EveryAlgorithm, ::testing::ValuesIn(nlopt_algorithm_names()),
                         [](const ::testing::TestParamInfo<std::string>& param_info) { return param_info.param; });

TEST(NloptBoxSolver, MaxevalIsReportedAsMaxIterations) {
  NloptSettings s;
  s.algorithm = "LD_MMA";
  s.maxeval = 2;
  NloptBoxSolver solver(s, 4);
  Quadratic problem(4);
  DecisionVector p = DecisionVector::Constant(4, 0.9);
  const SolveInfo info = solver.solve(problem, p);
  EXPECT_EQ(info.status, SolverStatus::kMaxIterations) << to_string(info.status);
  EXPECT_LE(info.iterations, 2);
  EXPECT_TRUE(((p.array() >= -0.5) && (p.array() <= 1.0)).all()) << p.transpose();
}

// A cost that takes a while: the solve can only stop on its time budget.
class SlowQuadratic final : public BoxProblem {
 public:
  int dimension() const noexcept override { return 4; }
  double evaluate(const DecisionVector& p, DecisionVector& gradient) noexcept override {
    const double until = monotonic_us() + 20.0;
    while (monotonic_us() < until) {
    }
    gradient = 2.0 * (p - DecisionVector::Constant(4, 0.3));
    return (p - DecisionVector::Constant(4, 0.3)).squaredNorm();
  }
  double lipschitz(const DecisionVector&) noexcept override { return 2.0; }
};

TEST(NloptBoxSolver, MaxtimeIsHonouredWithTimeLimitStatus) {
  NloptSettings s;
  s.algorithm = "LN_COBYLA";
  s.xtol_rel = s.xtol_abs = s.ftol_rel = s.ftol_abs = 0.0;  // only the budget can stop it
  s.maxeval = 0;
  s.maxtime = 2e-3;
  NloptBoxSolver solver(s, 4);
  SlowQuadratic problem;
  DecisionVector p = DecisionVector::Zero(4);
  const double start = monotonic_us();
  const SolveInfo info = solver.solve(problem, p);
  const double elapsed_us = monotonic_us() - start;
  EXPECT_EQ(info.status, SolverStatus::kTimeLimit) << to_string(info.status);
  EXPECT_LE(elapsed_us, 50.0 * 2e3 + 5e3);  // a generous multiple: never a tight timing
  EXPECT_TRUE(std::isfinite(info.cost));
}

TEST(NloptBoxSolver, NonFiniteCostStopsTheSolveWithoutAnException) {
  for (const std::string& algorithm : kPaperAlgorithms) {
    NloptSettings s;
    s.algorithm = algorithm;
    NloptBoxSolver solver(s, 4);
    Quadratic problem(4);
    problem.nan_after = 2;
    DecisionVector p = DecisionVector::Constant(4, 0.2);
    SolveInfo info;
    EXPECT_NO_THROW(info = solver.solve(problem, p));
    EXPECT_EQ(info.status, SolverStatus::kNotFinite) << algorithm << ": " << to_string(info.status);
    EXPECT_TRUE(p.allFinite());
    EXPECT_TRUE(((p.array() >= -0.5) && (p.array() <= 1.0)).all()) << algorithm << ": " << p.transpose();
  }
}

TEST(NloptBoxSolver, AnInconsistentGradientIsAFailureNotAnException) {
  // The gradient points uphill: L-BFGS's line search fails, NLopt throws roundoff_limited inside
  // optimize, and solve() maps it. Other algorithms may stop anywhere, but never throw.
  for (const std::string& algorithm : nlopt_algorithm_names()) {
    if (!nlopt_algorithm_uses_gradient(algorithm)) continue;
    NloptSettings s;
    s.algorithm = algorithm;
    NloptBoxSolver solver(s, 4);
    Quadratic problem(4);
    problem.gradient_sign = -1.0;
    DecisionVector p = DecisionVector::Constant(4, 0.2);
    SolveInfo info;
    EXPECT_NO_THROW(info = solver.solve(problem, p)) << algorithm;
    EXPECT_TRUE(p.allFinite()) << algorithm;
    EXPECT_TRUE(((p.array() >= -0.5) && (p.array() <= 1.0)).all()) << algorithm << ": " << p.transpose();
    if (algorithm == "LD_LBFGS") {
      EXPECT_LT(solver.last_nlopt_code(), 0) << "NLopt reported success on a wrong gradient";
      EXPECT_EQ(info.status, SolverStatus::kFailure) << to_string(info.status);
    }
  }
}

TEST(NloptOptimizer, RejectsConstraintsTheAlgorithmCannotTake) {
  NloptSettings s;
  s.algorithm = "LD_LBFGS";
  try {
    NloptOptimizer o(s, 4, 2);
    FAIL() << "no exception";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("constraints"), std::string::npos) << e.what();
  }
  s.algorithm = "LD_SLSQP";
  EXPECT_NO_THROW(NloptOptimizer(s, 4, 2));
  EXPECT_THROW(NloptOptimizer(s, 0), InvalidArgument);
}

// --- The parameterized problem: NLopt and the fast gradient solver agree --------------------

// The agreement criterion of the issue: |J_fg − J_nlopt| <= 1 % of |J_nlopt| plus an absolute
// floor of 1e-20 m² (a pose error of 0.1 nm, far below the encoder resolution), so that a cost of
// zero does not make the relative test meaningless.
constexpr double kAgreement = 0.01;
constexpr double kCostFloor = 1e-20;

class ParameterizedAgreement : public ::testing::TestWithParam<int> {};

TEST_P(ParameterizedAgreement, NloptAndTheFastGradientSolverFindTheSameOptimumOverAClosedLoopRun) {
  const int horizon = GetParam();
  const Model model;
  const PointToPointTrajectory scenario = paper_scenario(model);
  ExFastNmpcPdSettings es;
  es.cost.horizon = horizon;
  ExFastNmpcPd ex(model, es);
  Plant plant;
  plant.reset(scenario.sample(0.0).X);
  ex.reset();
  // The fast gradient solver run to convergence, and NLopt at its default ("converged") settings.
  FastGradientSettings fs;
  fs.max_iterations = 5000;
  fs.tolerance = 1e-12;
  FastGradientSolver fast(fs);
  std::vector<NloptBoxSolver> nlopt;
  const std::vector<std::string> algorithms{"LD_SLSQP", "LD_MMA", "LD_LBFGS", "LN_BOBYQA"};
  for (const std::string& a : algorithms) {
    NloptSettings s;
    s.algorithm = a;
    nlopt.emplace_back(s, 4);
  }
  int compared = 0;
  for (int k = 0; k < 800; ++k) {
    const Measurement m{plant.measured_position(), plant.measured_velocity()};
    const DecisionVector warm = ex.decision();
    Vec4 tau;
    const StepInfo info = ex.step(m, scenario, k * 1e-4, tau);
    ASSERT_NE(info.status, ControllerStatus::kFault);
    if (k % 20 == 0) {
      ParameterizedNmpcProblem& problem = ex.problem();
      DecisionVector p_fast = warm;
      fast.solve(problem, p_fast);
      const double J_fast = problem.cost(p_fast);
      for (std::size_t a = 0; a < nlopt.size(); ++a) {
        DecisionVector p = warm;
        const SolveInfo r = nlopt[a].solve(problem, p);
        const double J = problem.cost(p);
        EXPECT_NE(r.status, SolverStatus::kNotFinite);
        EXPECT_LE(std::abs(J_fast - J), kAgreement * std::abs(J) + kCostFloor)
            << algorithms[a] << " N_p=" << horizon << " k=" << k << ": J_fg=" << J_fast << " J_nlopt=" << J;
        // And neither is beaten by the real-time answer (10 fast gradient iterations).
        EXPECT_LE(J, problem.cost(ex.decision()) + kAgreement * std::abs(J) + kCostFloor) << algorithms[a];
      }
      ++compared;
    }
    ASSERT_EQ(plant.step(tau).status, ModelStatus::kOk);
  }
  EXPECT_EQ(compared, 40);
}

INSTANTIATE_TEST_SUITE_P(Horizons, ParameterizedAgreement, ::testing::Values(1, 5));

TEST(NloptParameterizedNmpc, TracksTheScenarioLikeTheExFastNmpcPd) {
  const Model model;
  const PointToPointTrajectory scenario = paper_scenario(model);
  SimulationOptions o;
  o.duration = 0.05;
  NloptParameterizedNmpc nl(model);
  EXPECT_STREQ(nl.name(), "nlopt_LD_SLSQP");
  Plant p1;
  const SimulationLog log = simulate(nl, scenario, p1, o);
  ASSERT_TRUE(log.error.empty()) << log.error;
  ExFastNmpcPd ex(model);
  Plant p2;
  const TrackingMetrics m_ex = tracking_metrics(simulate(ex, scenario, p2, o));
  const TrackingMetrics m = tracking_metrics(log);
  EXPECT_TRUE(std::isfinite(m.rmse_tra_mm));
  EXPECT_LT(m.rmse_tra_mm, 0.5);
  EXPECT_LT(m.rmse_tra_mm, 1.5 * m_ex.rmse_tra_mm + 1e-3);
  int ok = 0;
  for (int k = 0; k < log.steps; ++k) {
    EXPECT_NE(log.status[k], static_cast<int>(ControllerStatus::kFault));
    ok += log.status[k] == static_cast<int>(ControllerStatus::kOk);
  }
  EXPECT_GE(ok, 0.95 * log.steps);
}

TEST(NloptBackends, NloptExceptionsNeverEscapeAStep) {
  const Model model;
  const PointToPointTrajectory scenario = paper_scenario(model);
  const PoisonedReference poisoned(scenario, 0.0);
  ReferenceSample r0 = scenario.sample(0.0);
  const Measurement m{r0.q, Vec4::Zero()};
  NloptParameterizedNmpc nl(model);
  ClassicalNmpcSettings cs;
  cs.cost.horizon = 3;
  ClassicalNmpc classical(model, cs);
  for (Controller* c : {static_cast<Controller*>(&nl), static_cast<Controller*>(&classical)}) {
    Vec4 torque = Vec4::Constant(99.0);
    StepInfo info;
    EXPECT_NO_THROW(info = c->step(m, poisoned, 0.0, torque)) << c->name();
    EXPECT_EQ(info.status, ControllerStatus::kSolverFailure) << c->name() << ": " << to_string(info.status);
    EXPECT_TRUE(torque.allFinite()) << c->name();
    EXPECT_LE(torque.cwiseAbs().maxCoeff(), 8.0) << c->name();
    EXPECT_FALSE(c->faulted());
    // A good reference afterwards: the controller recovers.
    info = c->step(m, scenario, 1e-4, torque);
    EXPECT_EQ(info.status, ControllerStatus::kOk) << c->name() << ": " << to_string(info.status);
    // A bad measurement is a latched fault with zero torque, as for every controller.
    Measurement bad = m;
    bad.q[0] = std::numeric_limits<double>::quiet_NaN();
    info = c->step(bad, scenario, 2e-4, torque);
    EXPECT_EQ(info.status, ControllerStatus::kFault);
    EXPECT_EIGEN_NEAR(torque, Vec4::Zero(), 0.0);
  }
}

// --- The classical problem ------------------------------------------------------------------

struct PreparedState {
  Vec4 X, Xd, last, offset;
  Measurement m;
  double t;
};

PreparedState mid_motion_state(const Reference& scenario) {
  const double t = 0.25;
  const ReferenceSample r = scenario.sample(t);
  PreparedState s;
  s.X = r.X + Vec4(1e-4, 0.0, -1e-4, 1e-3);
  s.Xd = r.Xd + Vec4(0.01, -0.01, 0.02, 0.05);
  s.m = Measurement{r.q + Vec4::Constant(1e-4), r.qd};
  s.last = Vec4(0.5, -0.3, 1.0, 0.2);
  s.offset = Vec4(0.1, 0.0, -0.05, 0.0);
  s.t = t;
  return s;
}

struct GradientCase {
  int horizon;
  int prediction_step_periods;
  bool pd_in_prediction;
};

class ClassicalGradient : public ::testing::TestWithParam<GradientCase> {};

TEST_P(ClassicalGradient, AdjointMatchesCentralDifferences) {
  const GradientCase c = GetParam();
  const Model model;
  const PointToPointTrajectory scenario = paper_scenario(model);
  NmpcCostSettings cost;
  cost.horizon = c.horizon;
  cost.prediction_step_periods = c.prediction_step_periods;
  cost.pd_in_prediction = c.pd_in_prediction;
  ClassicalNmpcProblem problem(model, cost, TorqueSequenceSettings{}, PdSettings{});
  const PreparedState s = mid_motion_state(scenario);
  ASSERT_EQ(problem.prepare(s.X, s.Xd, s.m, scenario, s.t, s.last, s.offset), ModelStatus::kOk);
  std::mt19937 rng(7u + c.horizon);
  std::uniform_real_distribution<double> uniform(-0.3, 0.3);
  for (int trial = 0; trial < 3; ++trial) {
    SequenceVector u(problem.dimension()), gradient;
    for (int i = 0; i < u.size(); ++i) u[i] = uniform(rng);
    const double J = problem.evaluate(u, gradient);
    ASSERT_TRUE(std::isfinite(J));
    EXPECT_NEAR(problem.cost(u), J, 1e-12 * std::abs(J));  // the double and AD paths agree to roundoff
    ASSERT_EQ(gradient.size(), u.size());
    // Central differences: truncation O(e²) with e = 1e-6 (8 µN m); the tolerance is relative to
    // the largest gradient entry, and covers the kinks of the predicted PD saturation.
    const double e = 1e-6, scale = gradient.cwiseAbs().maxCoeff();
    ASSERT_GT(scale, 0.0);
    SequenceVector numeric(u.size());
    for (int i = 0; i < u.size(); ++i) {
      SequenceVector up = u, down = u;
      up[i] += e;
      down[i] -= e;
      numeric[i] = (problem.cost(up) - problem.cost(down)) / (2 * e);
    }
    EXPECT_EIGEN_NEAR(gradient, numeric, 1e-4 * scale);
  }
}

INSTANTIATE_TEST_SUITE_P(Classical, ClassicalGradient,
                         ::testing::Values(GradientCase{1, 1, true}, GradientCase{2, 1, true},
                                           GradientCase{5, 1, true}, GradientCase{5, 1, false},
                                           GradientCase{12, 1, true}, GradientCase{4, 3, true}));

TEST(ClassicalNmpcProblem, PrepareBoundsAndEvaluateDoNotAllocate) {
  const Model model;
  const PointToPointTrajectory scenario = paper_scenario(model);
  TorqueSequenceSettings seq;
  seq.rate_limit = 0.05;
  for (const int horizon : {1, 5}) {
    NmpcCostSettings cost;
    cost.horizon = horizon;
    ClassicalNmpcProblem problem(model, cost, seq, PdSettings{});
    const PreparedState s = mid_motion_state(scenario);
    SequenceVector u = SequenceVector::Constant(problem.dimension(), 0.1), gradient, lower, upper;
    testing::AllocationCounter counter;
    ASSERT_EQ(problem.prepare(s.X, s.Xd, s.m, scenario, s.t, s.last, s.offset, PdVelocity::kFromState),
              ModelStatus::kOk);
    problem.bounds(lower, upper);
    const double J = problem.evaluate(u, gradient);
    const double c = problem.cost(u);
    EXPECT_EQ(counter.count(), 0) << horizon;
    EXPECT_TRUE(std::isfinite(J) && std::isfinite(c)) << horizon;
  }
}

TEST(ClassicalNmpcProblem, WithOneStepAndARateBoundItIsTheParameterizedProblem) {
  // N_p = 1, q = 1 and rate_limit = δ_max: Γ(k) = Γ(k−1) + p δ_max = Γ_max u(0) maps one box
  // onto the other, and the costs (prediction, targets, move suppression) coincide.
  const Model model;
  const PointToPointTrajectory scenario = paper_scenario(model);
  ParameterizationSettings ps;  // q = 1, δ_max = 0.05
  NmpcCostSettings cost;        // N_p = 1
  TorqueSequenceSettings seq;
  seq.rate_limit = ps.delta_max[0];
  ClassicalNmpcProblem classical(model, cost, seq, PdSettings{});
  ParameterizedNmpcProblem parameterized(model, ExponentialParameterization(ps), cost, PdSettings{});
  const PreparedState s = mid_motion_state(scenario);
  ASSERT_EQ(classical.prepare(s.X, s.Xd, s.m, scenario, s.t, s.last, s.offset), ModelStatus::kOk);
  ASSERT_EQ(parameterized.prepare(s.X, s.Xd, s.m, scenario, s.t, s.last, s.offset), ModelStatus::kOk);
  EXPECT_NEAR(classical.move_scale(), 0.0, 1.0);  // defined; compared through the costs below
  const auto to_u = [&](const DecisionVector& p) {
    SequenceVector u(4);
    u = (s.last + ps.delta_max.cwiseProduct(p.head<4>())) / seq.torque_limit;
    return u;
  };
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    DecisionVector p(4);
    for (int j = 0; j < 4; ++j) p[j] = uniform(rng);
    const double Jp = parameterized.cost(p), Jc = classical.cost(to_u(p));
    EXPECT_NEAR(Jc, Jp, 1e-12 * std::abs(Jp) + 1e-30) << trial;
  }
  DecisionVector lower, upper;
  parameterized.bounds(lower, upper);
  SequenceVector ul, uu;
  classical.bounds(ul, uu);
  EXPECT_EIGEN_NEAR(ul, to_u(lower), 1e-15);
  EXPECT_EIGEN_NEAR(uu, to_u(upper), 1e-15);
  // And the optima agree.
  NloptBoxSolver tight(tight_nlopt_settings(), 4);
  DecisionVector p = DecisionVector::Zero(4);
  tight.solve(parameterized, p);
  NloptOptimizer tight_c(tight_nlopt_settings(), 4);
  SequenceVector u = to_u(DecisionVector::Zero(4));
  tight_c.minimize(classical, u.data(), ul.data(), uu.data(), classical.cost_scale());
  const double Jp = parameterized.cost(p), Jc = classical.cost(u);
  EXPECT_NEAR(Jc, Jp, 1e-9 * std::abs(Jp));
  EXPECT_EIGEN_NEAR(classical.first_torque(u), parameterized.first_torque(p), 1e-6);
}

TEST(ClassicalNmpcProblem, RateConstraintsAndTheirJacobian) {
  const Model model;
  NmpcCostSettings cost;
  cost.horizon = 3;
  cost.prediction_step_periods = 2;
  TorqueSequenceSettings seq;
  seq.rate_limit = 0.1;
  ClassicalNmpcProblem problem(model, cost, seq, PdSettings{});
  ASSERT_EQ(problem.constraint_count(), 16);
  std::vector<double> u(12), c(16), jac(16 * 12);
  for (int i = 0; i < 12; ++i) u[i] = 0.01 * i;
  problem.constraints(u.data(), c.data(), jac.data());
  const double r = 0.1 * 2 / 8.0;  // per prediction step, in units of Γ_max
  for (int row = 0; row < 16; row += 2) {
    const int i = 1 + row / 8, j = (row % 8) / 2;
    const double move = u[4 * i + j] - u[4 * (i - 1) + j];
    EXPECT_NEAR(c[row], move - r, 1e-15);
    EXPECT_NEAR(c[row + 1], -move - r, 1e-15);
    for (int col = 0; col < 12; ++col) {
      const double expected = col == 4 * i + j ? 1.0 : (col == 4 * (i - 1) + j ? -1.0 : 0.0);
      EXPECT_EQ(jac[row * 12 + col], expected);
      EXPECT_EQ(jac[(row + 1) * 12 + col], -expected);
    }
  }
  TorqueSequenceSettings none;
  EXPECT_EQ(ClassicalNmpcProblem(model, cost, none, PdSettings{}).constraint_count(), 0);
}

// --- The classical controller ---------------------------------------------------------------

TEST(ClassicalNmpc, RespectsItsBoundsAndConvergesOnASmallHorizon) {
  const Model model;
  const PointToPointTrajectory scenario = paper_scenario(model);
  ClassicalNmpcSettings cs;
  cs.cost.horizon = 2;
  cs.sequence.rate_limit = 0.05;
  ClassicalNmpc controller(model, cs);
  EXPECT_EQ(controller.problem().dimension(), 8);
  Plant plant;
  plant.reset(scenario.sample(0.0).X);
  controller.reset();
  Vec4 previous = Vec4::Zero();
  const double tol = 1e-9;
  for (int k = 0; k < 300; ++k) {
    const Measurement m{plant.measured_position(), plant.measured_velocity()};
    Vec4 torque;
    const StepInfo info = controller.step(m, scenario, k * 1e-4, torque);
    ASSERT_EQ(info.status, ControllerStatus::kOk) << "k=" << k << " code " << controller.last_nlopt_code();
    const SequenceVector& u = controller.decision();
    EXPECT_LE(u.cwiseAbs().maxCoeff(), 1.0 + tol);
    const Vec4 gamma = controller.nmpc_torque();
    EXPECT_LE(gamma.cwiseAbs().maxCoeff(), 8.0 + tol);
    EXPECT_LE((gamma - previous).cwiseAbs().maxCoeff(), 0.05 + tol) << "k=" << k;  // first-move box
    EXPECT_LE(8.0 * (u.segment<4>(4) - u.head<4>()).cwiseAbs().maxCoeff(), 0.05 + 1e-6) << "k=" << k;
    EXPECT_LE(torque.cwiseAbs().maxCoeff(), 8.0);
    previous = gamma;
    ASSERT_EQ(plant.step(torque).status, ModelStatus::kOk);
  }
}

TEST(ClassicalNmpc, TracksTheScenario) {
  const Model model;
  const PointToPointTrajectory scenario = paper_scenario(model);
  SimulationOptions o;
  o.duration = 0.05;
  ClassicalNmpcSettings cs;
  cs.cost.horizon = 3;
  ClassicalNmpc controller(model, cs);
  EXPECT_STREQ(controller.name(), "classical_LD_SLSQP");
  Plant plant;
  const SimulationLog log = simulate(controller, scenario, plant, o);
  ASSERT_TRUE(log.error.empty()) << log.error;
  ASSERT_EQ(log.steps, 500);
  const TrackingMetrics m = tracking_metrics(log);
  EXPECT_TRUE(std::isfinite(m.rmse_tra_mm) && std::isfinite(m.rmse_rot_deg));
  EXPECT_LT(m.rmse_tra_mm, 0.5);
  EXPECT_LT(m.rmse_rot_deg, 0.5);
  EXPECT_LE(m.max_abs_torque, 8.0);
  for (int k = 0; k < log.steps; ++k) EXPECT_NE(log.status[k], static_cast<int>(ControllerStatus::kFault));
}

TEST(ClassicalNmpc, MaxtimeIsHonouredWithTimeLimitStatus) {
  const Model model;
  const PointToPointTrajectory scenario = paper_scenario(model);
  ClassicalNmpcSettings cs;
  cs.cost.horizon = 20;  // 80 variables: BOBYQA needs 161 evaluations before its first step
  cs.solver.algorithm = "LN_BOBYQA";
  cs.solver.maxtime = 2e-4;
  cs.solver.maxeval = 0;
  ClassicalNmpc controller(model, cs);
  const ReferenceSample r0 = scenario.sample(0.0);
  const Measurement m{r0.q, Vec4::Zero()};
  for (int k = 0; k < 5; ++k) {
    Vec4 torque;
    const StepInfo info = controller.step(m, scenario, k * 1e-4, torque);
    EXPECT_EQ(info.status, ControllerStatus::kTimeLimit) << to_string(info.status);
    EXPECT_LE(info.compute_us, 50.0 * 200.0 + 5000.0);  // 50× the budget + 5 ms: never tight
    EXPECT_TRUE(torque.allFinite());
  }
}

TEST(ClassicalNmpc, ValidatesItsSettings) {
  ClassicalNmpcSettings cs;
  EXPECT_EQ(cs.validation_error(), "");
  cs.cost.horizon = 3;
  cs.sequence.rate_limit = 0.05;
  cs.solver.algorithm = "LD_LBFGS";
  EXPECT_NE(cs.validation_error().find("LD_SLSQP"), std::string::npos) << cs.validation_error();
  EXPECT_THROW(ClassicalNmpc(Model{}, cs), InvalidArgument);
  cs.cost.horizon = 1;  // a first-move rate bound is a box bound: any algorithm
  EXPECT_EQ(cs.validation_error(), "");
  cs = ClassicalNmpcSettings{};
  cs.pd_term = false;
  EXPECT_NE(cs.validation_error().find("pd_in_prediction"), std::string::npos);
  cs.cost.pd_in_prediction = false;
  EXPECT_EQ(cs.validation_error(), "");
  cs = ClassicalNmpcSettings{};
  cs.sequence.rate_limit = 0.0;
  EXPECT_NE(cs.validation_error().find("rate_limit"), std::string::npos);
  cs = ClassicalNmpcSettings{};
  cs.sequence.torque_limit = -1.0;
  EXPECT_NE(cs.validation_error().find("torque_limit"), std::string::npos);
  cs = ClassicalNmpcSettings{};
  cs.period = -1e-4;
  EXPECT_NE(cs.validation_error().find("period"), std::string::npos);
}

// --- The comparison -------------------------------------------------------------------------

TEST(TimingStatistics, MedianNearestRankP99AndMax) {
  Eigen::VectorXd v(100);
  for (int i = 0; i < 100; ++i) v[i] = 100 - i;  // 100 … 1, unsorted on purpose
  const TimingStatistics t = timing_statistics(v, 100);
  EXPECT_DOUBLE_EQ(t.median, 50.5);
  EXPECT_DOUBLE_EQ(t.p99, 99.0);
  EXPECT_DOUBLE_EQ(t.max, 100.0);
  EXPECT_DOUBLE_EQ(t.mean, 50.5);
  EXPECT_DOUBLE_EQ(timing_statistics(v, 3).median, 99.0);  // the first n entries only
}

TEST(SolverComparison, ASmallRunReportsEveryController) {
  SolverComparisonSettings s;
  s.horizons = {1, 2};
  s.algorithms = {"LD_SLSQP", "LN_BOBYQA"};
  s.duration_fast = 0.01;
  s.duration_slow = 0.005;
  s.cost_samples = 3;
  const SolverComparison c = compare_solvers(s);
  ASSERT_EQ(c.runs.size(), 10u);  // per horizon: Ex-Fast + 2 algorithms × 2 families
  for (const ComparisonRun& r : c.runs) {
    SCOPED_TRACE(r.family + " " + r.solver + " N_p=" + std::to_string(r.horizon));
    EXPECT_TRUE(r.error.empty()) << r.error;
    EXPECT_EQ(r.steps, r.family == "exfast" ? 100 : 50);
    EXPECT_EQ(r.shortened, r.family != "exfast");
    EXPECT_GT(r.compute_us.median, 0.0);
    EXPECT_LE(r.compute_us.median, r.compute_us.p99);
    EXPECT_LE(r.compute_us.p99, r.compute_us.max);
    EXPECT_GT(r.speed_ratio_median, 0.0);
    EXPECT_TRUE(std::isfinite(r.tracking.rmse_tra_mm));
    EXPECT_EQ(r.cost_gap.samples, 3);
    EXPECT_GE(r.cost_gap.relative_median, 0.0);
    EXPECT_EQ(r.status_counts[static_cast<std::size_t>(ControllerStatus::kFault)], 0);
    int counted = 0;  // every simulated step has one status
    for (int n : r.status_counts) counted += n;
    EXPECT_EQ(counted, r.steps);
    EXPECT_EQ(r.decision_size, r.family == "classical" ? 4 * r.horizon : 4);
  }
  EXPECT_GT(c.wall_time_s, 0.0);
  // A wall budget no run can meet: every slow run is cut to min_slow_steps and says so.
  s.horizons = {1};
  s.algorithms = {"LD_SLSQP"};
  s.slow_run_budget_s = 1e-9;
  s.min_slow_steps = 7;
  for (const ComparisonRun& r : compare_solvers(s).runs) {
    EXPECT_EQ(r.budget_limited, r.family != "exfast") << r.family;
    EXPECT_EQ(r.steps, r.family == "exfast" ? 100 : 7) << r.family;
  }
}

TEST(SolverComparison, RejectsBadSettings) {
  SolverComparisonSettings s;
  s.horizons = {0};
  EXPECT_THROW(compare_solvers(s), InvalidArgument);
  s = SolverComparisonSettings{};
  s.algorithms = {"LD_SLSQP", "nope"};
  try {
    compare_solvers(s);
    FAIL() << "no exception";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("LN_COBYLA"), std::string::npos) << e.what();
  }
  s = SolverComparisonSettings{};
  s.duration_slow = 0.0;
  EXPECT_NE(s.validation_error().find("duration_slow"), std::string::npos);
}

}  // namespace
}  // namespace veloce
