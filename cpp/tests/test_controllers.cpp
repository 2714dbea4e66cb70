// The PD and the Ex-Fast NMPC-PD as controllers: the closed loop, faults, the real-time
// promises (no allocation, bounded iterations, determinism), warm start, and the optimality
// of the fast gradient result against a reference solver on the same subproblems.
#include <cmath>
#include <memory>

#include <gtest/gtest.h>

#include <veloce/error.hpp>
#include <veloce/ex_fast_nmpc_pd.hpp>
#include <veloce/pd_controller.hpp>
#include <veloce/plant.hpp>
#include <veloce/simulation.hpp>
#include <veloce/trajectory.hpp>

#include "alloc_counter.hpp"
#include "eigen_testing.hpp"
#include "paper_fixtures.hpp"

namespace veloce {
namespace {

using testing::model;
using testing::scenario;

TEST(PdController, IsTheSaturatedLawOfTableII) {
  PdController pd;
  const ReferenceSample r = scenario().sample(0.7);
  const Measurement m{r.q + Vec4(1e-3, -2e-3, 0.0, 5e-4), r.qd + Vec4(0.01, 0.0, -0.02, 0.0)};
  Vec4 torque;
  const StepInfo info = pd.step(m, scenario(), 0.7, torque);
  EXPECT_EQ(info.status, ControllerStatus::kOk);
  const Vec4 expected = 4000.0 * (r.q - m.q) + 110.0 * (r.qd - m.qd);
  EXPECT_EIGEN_NEAR(torque, expected.cwiseMax(-8.0).cwiseMin(8.0), 1e-12);
  EXPECT_NEAR(torque[1], 8.0, 1e-12);  // 4000 * 2e-3 = 8: at the limit
}

TEST(PdController, RejectsInvalidSettings) {
  PdSettings s;
  s.kp = -1;
  EXPECT_THROW(PdController{s}, InvalidArgument);
  s = PdSettings{};
  s.torque_limit = 0.0;
  EXPECT_NE(s.validation_error().find("torque_limit"), std::string::npos);
}

class Faults : public ::testing::TestWithParam<int> {};

std::unique_ptr<Controller> make(int which) {
  if (which == 0) return std::make_unique<PdController>();
  ExFastNmpcPdSettings s;
  if (which == 2) s.cost.horizon = 5;
  return std::make_unique<ExFastNmpcPd>(model(), s);
}

TEST_P(Faults, BadMeasurementsGiveSafeTorqueOffLatchedUntilReset) {
  std::unique_ptr<Controller> c = make(GetParam());
  const ReferenceSample r = scenario().sample(0.0);
  const Measurement good{r.q, Vec4::Zero()};
  Vec4 torque;
  ASSERT_NE(c->step(good, scenario(), 0.0, torque).status, ControllerStatus::kFault);
  for (const Measurement& bad : {Measurement{Vec4(NAN, 0, 0, 0), Vec4::Zero()},
                                 Measurement{r.q, Vec4(0, INFINITY, 0, 0)},
                                 Measurement{Vec4(0, 0, 4.0, 0), Vec4::Zero()},     // |q| > max_joint_angle
                                 Measurement{r.q, Vec4(0, 0, 0, 1e3)}}) {           // |q̇| > max_joint_velocity
    c->reset();
    ASSERT_FALSE(c->faulted());
    EXPECT_EQ(c->step(bad, scenario(), 1e-4, torque).status, ControllerStatus::kFault);
    EXPECT_TRUE(torque.allFinite());
    EXPECT_EIGEN_NEAR(torque, Vec4::Zero(), 0.0);
    EXPECT_TRUE(c->faulted());
    // Latched: a good measurement afterwards still gets the safe torque.
    EXPECT_EQ(c->step(good, scenario(), 2e-4, torque).status, ControllerStatus::kFault);
    EXPECT_EIGEN_NEAR(torque, Vec4::Zero(), 0.0);
  }
  c->reset();
  EXPECT_NE(c->step(good, scenario(), 0.0, torque).status, ControllerStatus::kFault);
}

INSTANTIATE_TEST_SUITE_P(Controllers, Faults, ::testing::Values(0, 1, 2));

TEST(ExFastNmpcPd, AnUnreachableMeasurementIsAFault) {
  ExFastNmpcPd c(model());
  Vec4 torque = Vec4::Constant(3.0);
  // Joint angles no pose can produce (forward kinematics fails), but inside the plausible range.
  const Measurement m{Vec4(3.0, -3.0, 3.0, -3.0), Vec4::Zero()};
  EXPECT_EQ(c.step(m, scenario(), 0.0, torque).status, ControllerStatus::kFault);
  EXPECT_EIGEN_NEAR(torque, Vec4::Zero(), 0.0);
}

TEST(ExFastNmpcPd, RejectsInvalidSettings) {
  struct Case {
    const char* field;
    void (*spoil)(ExFastNmpcPdSettings&);
  };
  const Case cases[] = {
      {"kp", [](ExFastNmpcPdSettings& s) { s.pd.kp = -1; }},
      {"lambda", [](ExFastNmpcPdSettings& s) { s.parameterization.lambda = 0; }},
      {"horizon", [](ExFastNmpcPdSettings& s) { s.cost.horizon = 0; }},
      {"max_iterations", [](ExFastNmpcPdSettings& s) { s.solver.max_iterations = 0; }},
      {"bandwidth_hz", [](ExFastNmpcPdSettings& s) { s.observer.bandwidth_hz = -5; }},
      {"period", [](ExFastNmpcPdSettings& s) { s.period = 0.0; }},
      {"bandwidth_hz is too high for the period", [](ExFastNmpcPdSettings& s) { s.period = 1e-2; }},
      {"forward_kinematics", [](ExFastNmpcPdSettings& s) { s.forward_kinematics.max_iterations = 0; }},
  };
  for (const Case& c : cases) {
    ExFastNmpcPdSettings s;
    c.spoil(s);
    EXPECT_NE(s.validation_error().find(c.field), std::string::npos) << s.validation_error();
    EXPECT_THROW(ExFastNmpcPd(model(), s), InvalidArgument) << c.field;
  }
}

// Runs n steps of controller + default plant on the scenario, calling f after each step.
template <class F>
void closed_loop(Controller& c, int n, F&& f, const PlantOptions& options = PlantOptions{}) {
  Plant plant(Params{}, options);
  plant.reset(scenario().sample(0.0).X);
  c.reset();
  for (int k = 0; k < n; ++k) {
    const double t = k * plant.options().period;
    const Measurement m{plant.measured_position(), plant.measured_velocity()};
    Vec4 torque;
    const StepInfo info = c.step(m, scenario(), t, torque);
    f(k, m, info, torque);
    ASSERT_EQ(plant.step(torque).status, ModelStatus::kOk);
  }
}

TEST(ExFastNmpcPd, StepDoesNotAllocate) {
  for (int which : {0, 1, 2}) {
    std::unique_ptr<Controller> c = make(which);
    long allocations = 0;
    closed_loop(*c, 300, [&](int, const Measurement& m, const StepInfo&, const Vec4&) {
      // Step once more at the same state inside the counter (the loop's own vectors aside).
      Vec4 torque;
      testing::AllocationCounter counter;
      c->step(m, scenario(), 0.01, torque);
      allocations += counter.count();
    });
    EXPECT_EQ(allocations, 0) << c->name() << " " << which;
  }
}

TEST(ExFastNmpcPd, IterationsAreBoundedByTheCap) {
  ExFastNmpcPdSettings s;
  s.solver.max_qp_iterations = 3;
  s.solver.max_linearizations = 2;
  s.solver.tolerance = 0.0;  // stops early only on an exactly stationary point
  s.solver.cost_tolerance = 0.0;
  // The fast gradient method alone: at tolerance 0 its QPs run to their cap (the active-set
  // phase would solve many exactly first; its cap is checked below).
  s.solver.active_set_solves = 0;
  ExFastNmpcPd c(model(), s);
  int worst = 0, capped = 0;
  closed_loop(c, 2000, [&](int, const Measurement&, const StepInfo& info, const Vec4&) {
    worst = std::max(worst, info.iterations);
    capped += info.status == ControllerStatus::kMaxIterations ? 1 : 0;
  });
  // At most two box QPs per model (its own and a two-piece one), of three iterations each; the
  // last model's QP runs too (the stopping tests at the final point).
  EXPECT_LE(worst, 2 * 2 * 3);
  EXPECT_GE(worst, 2 * 3);  // both models' QPs ran to their cap on some step
  EXPECT_GT(capped, 1000);
  // Algorithm 1 on the cost itself (no Gauss–Newton model): the cap counts gradient steps.
  s.solver.gauss_newton = false;
  s.solver.max_iterations = 3;
  ExFastNmpcPd legacy(model(), s);
  worst = 0;
  closed_loop(legacy, 1000, [&](int, const Measurement&, const StepInfo& info, const Vec4&) {
    worst = std::max(worst, info.iterations);
  });
  EXPECT_EQ(worst, 3);
  // With active-set solves the cap counts them too.
  s.solver.gauss_newton = true;
  s.solver.active_set_solves = 8;
  ExFastNmpcPd active_set(model(), s);
  worst = 0;
  closed_loop(active_set, 1000, [&](int, const Measurement&, const StepInfo& info, const Vec4&) {
    worst = std::max(worst, info.iterations);
  });
  EXPECT_LE(worst, 2 * 2 * 3);
}

// The certificate in closed loop: on every step the measured fast gradient iterations stay
// within the a-priori bound, and the default settings converge on ≥ 99 % of the steps.
class Certificate : public ::testing::TestWithParam<int> {};

TEST_P(Certificate, MeasuredIterationsNeverExceedTheBound) {
  for (int active_set_solves : {0, FastGradientSettings{}.active_set_solves}) {
    ExFastNmpcPdSettings s;
    s.cost.horizon = GetParam();
    s.solver.active_set_solves = active_set_solves;
    ExFastNmpcPd c(model(), s);
    int steps = 0, converged = 0, with_bound = 0, exercised = 0;
    closed_loop(c, 4000, [&](int, const Measurement&, const StepInfo& info, const Vec4&) {
      ++steps;
      converged += info.status == ControllerStatus::kOk ? 1 : 0;
      if (info.iteration_bound >= 0) {
        ++with_bound;
        EXPECT_LE(info.iterations, info.iteration_bound);
      }
      exercised += info.iterations > 1 ? 1 : 0;
    });
    EXPECT_EQ(with_bound, steps);  // the move suppression makes every QP strongly convex
    EXPECT_GE(converged, 0.99 * steps);
    // Steps with active bounds, where the active-set solves or the fast gradient do the work.
    EXPECT_GT(exercised, 10);
  }
}

INSTANTIATE_TEST_SUITE_P(Horizons, Certificate, ::testing::Values(1, 5, 20));

// The time budget in closed loop, with an injected clock that advances 1 µs per reading: a
// budget of 1.5 µs allows one model per step, so every step that would need a second one
// stops at the budget, with the warm start's (or a better) decision.
double g_controller_clock = 0.0;
double ticking_clock() noexcept { return g_controller_clock += 1.0; }

TEST(ExFastNmpcPd, TimeBudgetStopsTheSolverWithAFakeClock) {
  ExFastNmpcPdSettings s;
  s.cost.horizon = 5;
  s.solver.time_budget_us = 1.5;
  ExFastNmpcPd c(model(), s);
  static_cast<FastGradientSolver&>(c.solver()).set_clock(&ticking_clock);
  int limited = 0, capped = 0;
  closed_loop(c, 1500, [&](int, const Measurement&, const StepInfo& info, const Vec4&) {
    limited += info.status == ControllerStatus::kTimeLimit ? 1 : 0;
    capped += info.status == ControllerStatus::kMaxIterations ? 1 : 0;
  });
  EXPECT_GT(limited, 100);
  EXPECT_EQ(capped, 0);
}

TEST(ExFastNmpcPd, IsDeterministic) {
  ExFastNmpcPd a(model()), b(model());
  Plant pa, pb;
  SimulationOptions o;
  o.duration = 0.5;
  const SimulationLog la = simulate(a, scenario(), pa, o), lb = simulate(b, scenario(), pb, o);
  ASSERT_EQ(la.steps, lb.steps);
  EXPECT_EQ(la.tau, lb.tau);
  EXPECT_EQ(la.X_true_error, lb.X_true_error);
  EXPECT_EQ(la.iterations, lb.iterations);
  EXPECT_EQ(la.iteration_bound, lb.iteration_bound);
}

TEST(ExFastNmpcPd, TorquesStayWithinTheLimit) {
  ExFastNmpcPd c(model());
  closed_loop(c, 5000, [&](int, const Measurement&, const StepInfo&, const Vec4& torque) {
    EXPECT_LE(torque.cwiseAbs().maxCoeff(), 8.0);
    EXPECT_LE(c.nmpc_torque().cwiseAbs().maxCoeff(), 8.0);
  });
}

// Plain projected gradient descent, run to a tight tolerance: a reference method distinct
// from the accelerated solver under test.
double reference_optimum(BoxProblem& problem, DecisionVector p) {
  const int d = problem.dimension();
  DecisionVector lo(d), hi(d), g(d);
  problem.bounds(lo, hi);
  p = p.cwiseMax(lo).cwiseMin(hi);
  const double L = problem.lipschitz(p);
  double J = problem.evaluate(p, g);
  for (int k = 0; k < 20000; ++k) {
    const DecisionVector next = (p - g / L).cwiseMax(lo).cwiseMin(hi);
    if ((next - p).cwiseAbs().maxCoeff() < 1e-13) break;
    p = next;
    J = problem.evaluate(p, g);
  }
  return J;
}

TEST(ExFastNmpcPd, FastGradientReachesWithinOnePercentOfTheOptimum) {
  ExFastNmpcPd c(model());
  int checked = 0, within = 0;
  double worst = 0.0;
  closed_loop(c, 6000, [&](int k, const Measurement&, const StepInfo& info, const Vec4&) {
    if (k % 20 != 0) return;
    const double J_ref = reference_optimum(c.problem(), DecisionVector::Zero(c.problem().dimension()));
    const double gap = (info.cost - J_ref) / std::abs(J_ref);
    worst = std::max(worst, gap);
    ++checked;
    within += gap <= 0.01 ? 1 : 0;
  });
  EXPECT_EQ(within, checked) << "worst relative gap " << worst;
  EXPECT_GT(checked, 250);
}

TEST(ExFastNmpcPd, WarmStartSavesIterations) {
  ExFastNmpcPd c(model());
  FastGradientSolver solver(c.settings().solver);
  DecisionVector previous = c.decision();
  long warm = 0, cold = 0;
  closed_loop(c, 3000, [&](int, const Measurement&, const StepInfo&, const Vec4&) {
    DecisionVector p = previous;
    warm += solver.solve(c.problem(), p).iterations;
    DecisionVector z = DecisionVector::Zero(c.problem().dimension());
    cold += solver.solve(c.problem(), z).iterations;
    previous = c.decision();
  });
  EXPECT_LT(warm, cold);
}

TEST(ExFastNmpcPd, BeatsThePdOnAShortRunOfThePaperScenario) {
  SimulationOptions o;
  o.duration = 3.0;  // two motions and their dwells
  PdController pd;
  ExFastNmpcPd ex(model());
  Plant p1, p2;
  const TrackingMetrics a = tracking_metrics(simulate(pd, scenario(), p1, o));
  const TrackingMetrics b = tracking_metrics(simulate(ex, scenario(), p2, o));
  EXPECT_LT(b.rmse_tra_mm, 0.8 * a.rmse_tra_mm);
  EXPECT_LT(b.rmse_rot_deg, 0.8 * a.rmse_rot_deg);
  EXPECT_LT(b.rmse_q_deg, 0.8 * a.rmse_q_deg);
  EXPECT_LE(b.max_abs_torque, 8.0);
}

TEST(ExFastNmpcPd, WithoutTheNmpcTermItIsThePdOnTheObserver) {
  ExFastNmpcPdSettings s;
  s.nmpc_enabled = false;
  ExFastNmpcPd c(model(), s);
  closed_loop(c, 500, [&](int, const Measurement&, const StepInfo& info, const Vec4&) {
    EXPECT_EQ(info.iterations, 0);
    EXPECT_EIGEN_NEAR(c.nmpc_torque(), Vec4::Zero(), 0.0);
  });
}

}  // namespace
}  // namespace veloce

namespace veloce {
namespace {

// Subproblems of the closed loop at N_p = 20 × 10 periods on the fast pick-and-place scenario,
// default plant (solver_statistics 20 10 3 fast), recorded at the inputs of prepare() and the
// warm start, on steps where the solver without kink steps stopped at its linearization cap
// with a relative cost gap above 1e-4 (steps 9155, 9159 and 9171; 360 such steps in 3 s): the
// predicted torque saturates, and the plain Gauss–Newton step crosses the switch
// (docs/controllers.md, "Steps across a kink").
struct RecordedKinkStep {
  double t;
  Vec4 X, Xd, q, qd, last, offset, p0;
};

const RecordedKinkStep kKinkSteps[] = {
    {0.91550000000000009,
     {0.099127167703164432, 0.099976949924097738, -0.57541994396093687, 0.51817838908681091},
     {-0.15367330295451267, -0.00073904976297738774, -0.0770663154221672, -0.78816862243857977},
     {-0.47029642024239204, -0.43196898986859655, 0.14388494353441253, 0.16964600329384882},
     {0.67505505786261166, 0.25866924030917599, -0.17883044188217476, 0.052521728550165597},
     {6.7662183988776521, 1.4481926773733398, -3.7460588226184472, 0.70501712961139595},
     {0.045358951768926806, -0.41400632697407724, 0.28133286147443226, -22.591117870097587},
     {0.53255179266391917, 0.11522869228726851, -0.14909812823961952, 0.087809180666627018}},
    {0.91590000000000005,
     {0.099064668642330503, 0.099984223230110789, -0.57545464676997304, 0.51802765458898115},
     {-0.16113921054669383, 0.001438255441036017, -0.081225403570932081, -0.75890423572610644},
     {-0.46998226097703305, -0.43196898986859655, 0.14357078426905354, 0.16996016255920782},
     {0.6837240858927125, 0.20271530569301224, -0.32586958693631918, 0.20557347445716359},
     {6.8699124486499601, 1.4706290486668534, -3.7750899684029733, 0.72211460196232824},
     {0.053552814890492351, -0.26053882650091531, 0.21620253860534475, -18.876487128430693},
     {0.49555589669342032, 0.10722385825722576, -0.13874041483458721, 0.081709155546164453}},
    {0.91710000000000003,
     {0.098856516005250555, 0.099989096268691388, -0.57555987356782889, 0.51717622347503256},
     {-0.18337925758101958, 0.00052530204632763732, -0.091452825375186661, -0.97632497566180054},
     {-0.46872562391559713, -0.43165483060323756, 0.14325662500369457, 0.16996016255920782},
     {0.85844597951943646, 0.21163301096686246, -0.34256720752495451, 0.098944654239886687},
     {7.211090371669596, 1.5182709900105895, -3.8562857654410183, 0.74861511810469727},
     {0.026655238987530971, -0.18986040515833463, 0.19196782474905136, -15.45825340022569},
     {0.98216103235830077, -0.05210777985063024, -0.21965993339815632, -0.051695658807220941}},
};

TEST(ExFastNmpcPd, LongHorizonStepsStuckAtASaturationKinkConverge) {
  ExFastNmpcPdSettings s;
  s.cost.horizon = 20;
  s.cost.prediction_step_periods = 10;
  const PointToPointTrajectory fast(model(), paper_scenario_waypoints(), PointToPointTiming{0.2, 0.1});
  const ExponentialParameterization parameterization(s.parameterization, s.period);
  ParameterizedNmpcProblem problem(model(), parameterization, s.cost, s.pd);
  // The tight reference: the better of Algorithm 1 on the cost (3000 iterations, tolerance
  // 1e-13) and the Gauss–Newton solver with 200 models, both from the warm start and from
  // the solution.
  FastGradientSettings legacy;
  legacy.gauss_newton = false;
  legacy.tolerance = 1e-13;
  legacy.max_iterations = 3000;
  FastGradientSettings tight;
  tight.max_linearizations = 200;
  tight.max_qp_iterations = 5000;
  tight.tolerance = 1e-12;
  tight.cost_tolerance = 1e-16;
  for (const RecordedKinkStep& r : kKinkSteps) {
    SCOPED_TRACE(r.t);
    ASSERT_EQ(problem.prepare(r.X, r.Xd, Measurement{r.q, r.qd}, fast, r.t, r.last, r.offset, PdVelocity::kFromState),
              ModelStatus::kOk);
    DecisionVector p = r.p0;
    FastGradientSolver solver(s.solver);
    SolveInfo info;
    {
      // The kink steps (truncation, two-piece step, kink test) run here: on the real-time path.
      testing::AllocationCounter counter;
      info = solver.solve(problem, p);
      EXPECT_EQ(counter.count(), 0);
    }
    static_assert(noexcept(solver.solve(problem, p)));
    EXPECT_EQ(info.status, SolverStatus::kConverged);
    EXPECT_TRUE(info.kink);  // by the kink test: neither smooth test holds at a kink
    EXPECT_LE(info.linearizations, s.solver.max_linearizations);
    EXPECT_LE(info.iterations, info.iteration_bound);
    double reference = problem.cost(p);
    for (const DecisionVector& from : {DecisionVector(r.p0), p}) {
      for (const FastGradientSettings& rs : {legacy, tight}) {
        DecisionVector x = from;
        FastGradientSolver(rs).solve(problem, x);
        reference = std::min(reference, problem.cost(x));
      }
    }
    EXPECT_LE(info.cost - reference, 1e-4 * std::abs(reference));
    EXPECT_NEAR(info.cost, problem.cost(p), 1e-15);
  }
}

}  // namespace
}  // namespace veloce
