// The box QP on states recorded from the closed loop (box_qp.hpp, docs/controllers.md "The
// box QP's active-set phase"): the QP of each step's first Gauss–Newton model, recorded from
// the Ex-Fast NMPC-PD on the paper scenario and on fast pick-and-place moves, then solved by
// the default method (the active-set phase, then the fast gradient method) and by the fast
// gradient method alone (the default before). On every one the default's iterations stay
// within its certificate; where the method alone stops at its first iteration the default
// returns that same point, elsewhere the QP's solution (the fast gradient method run to the
// exact stopping test) to 1e-9; and its tail is a handful of iterations where the method
// alone takes tens. The figures are printed for docs/controllers.md.
#include <algorithm>
#include <cstdio>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include <veloce/box_qp.hpp>
#include <veloce/ex_fast_nmpc_pd.hpp>
#include <veloce/fast_gradient_solver.hpp>
#include <veloce/parameterized_nmpc_pd.hpp>
#include <veloce/plant.hpp>
#include <veloce/trajectory.hpp>

#include "paper_fixtures.hpp"

namespace veloce {
namespace {

struct RecordedQp {
  DecisionMatrix H;
  DecisionVector g, lower, upper, p;
};

// The Ex-Fast solver, recording the box QP of the first model of every solve: the model at
// the (projected) warm start, as FastGradientSolver forms it. The extra evaluation is at the
// same point as the solver's first, so the solve is unchanged.
class RecordingSolver final : public BoxSolver {
 public:
  RecordingSolver(const FastGradientSettings& s, std::vector<RecordedQp>& out) : inner_(s), out_(out) {}
  SolveInfo solve(BoxProblem& problem, DecisionVector& p) noexcept override {
    const int n = problem.dimension();
    RecordedQp q{DecisionMatrix(n, n), DecisionVector(n), DecisionVector(n), DecisionVector(n), DecisionVector(n)};
    problem.bounds(q.lower, q.upper);
    q.p = p.cwiseMax(q.lower).cwiseMin(q.upper);
    double cost = 0.0;
    if (problem.gauss_newton(q.p, cost, q.g, q.H)) out_.push_back(q);
    return inner_.solve(problem, p);
  }
  const char* name() const noexcept override { return "fast_gradient"; }

 private:
  FastGradientSolver inner_;
  std::vector<RecordedQp>& out_;
};

// steps of the closed loop (default plant) at horizon N_p on the trajectory, every QP recorded.
std::vector<RecordedQp> record(const Reference& reference, int horizon, int steps) {
  std::vector<RecordedQp> qps;
  ExFastNmpcPdSettings s;
  s.cost.horizon = horizon;
  ParameterizedNmpcPd c(testing::model(), s, std::make_unique<RecordingSolver>(s.solver, qps), "exfast");
  Plant plant;
  plant.reset(reference.sample(0.0).X);
  c.reset();
  for (int k = 0; k < steps; ++k) {
    const Measurement m{plant.measured_position(), plant.measured_velocity()};
    Vec4 torque;
    c.step(m, reference, k * plant.options().period, torque);
    if (plant.step(torque).status != ModelStatus::kOk) break;
  }
  return qps;
}

int percentile(std::vector<int> v, double q) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

double qp_value(const RecordedQp& q, const DecisionVector& x) {
  const DecisionVector d = x - q.p;
  return q.g.dot(d) + 0.5 * d.dot(q.H * d);
}

struct Case {
  const char* name;
  bool fast;
  int horizon;
  int steps;
  int min_active;  // QPs with active bounds expected at least (few at long horizons)
};

class RecordedBoxQps : public ::testing::TestWithParam<Case> {};

TEST_P(RecordedBoxQps, TheDefaultStaysWithinItsBoundAndReachesTheSolutionInAHandfulOfIterations) {
  const Case& c = GetParam();
  const PointToPointTrajectory fast(testing::model(), paper_scenario_waypoints(), PointToPointTiming{0.2, 0.1});
  const std::vector<RecordedQp> qps = record(c.fast ? static_cast<const Reference&>(fast) : testing::scenario(),
                                             c.horizon, c.steps);
  ASSERT_GT(qps.size(), 0.9 * c.steps);
  const FastGradientSettings defaults;
  std::vector<int> now, before;
  int with_active_bounds = 0;
  int as_before = 0;  // QPs the default solves as the fast gradient method alone does, to 1e-9
  double worst_gap = 0.0, worst_distance = 0.0, worst_before_distance = 0.0;
  for (std::size_t i = 0; i < qps.size(); ++i) {
    const RecordedQp& q = qps[i];
    DecisionVector x(q.p.size()), x_fg(q.p.size()), x_star(q.p.size()), D(q.p.size());
    const BoxQpResult r = solve_box_qp(q.H, q.g, q.lower, q.upper, q.p, defaults.tolerance, defaults.max_qp_iterations,
                                       x, D, defaults.active_set_solves);
    const BoxQpResult fg = solve_box_qp(q.H, q.g, q.lower, q.upper, q.p, defaults.tolerance,
                                        defaults.max_qp_iterations, x_fg, D, 0);
    // The QP's solution: the fast gradient method to the exact stopping test (tolerance 0).
    solve_box_qp(q.H, q.g, q.lower, q.upper, q.p, 0.0, 100000, x_star, D, 0);
    ASSERT_GT(r.bound, 0) << "QP " << i;
    EXPECT_TRUE(r.converged) << "QP " << i;
    EXPECT_LE(r.iterations, r.bound) << "QP " << i;
    const double m_star = qp_value(q, x_star);
    worst_gap = std::max(worst_gap, (qp_value(q, x) - m_star) / std::max(1.0, std::abs(m_star)));
    // A QP the fast gradient method finishes in its first iteration (the unconstrained
    // minimizer, or a first projected step that passes the stopping test) gets that same
    // point; any other gets the exact solution.
    if (fg.iterations == 1) {
      EXPECT_EQ(r.iterations, 1) << "QP " << i;
      EXPECT_EQ(x, x_fg) << "QP " << i;
    } else {
      worst_distance = std::max(worst_distance, (x - x_star).cwiseAbs().maxCoeff());
    }
    as_before += (x - x_fg).cwiseAbs().maxCoeff() <= 1e-9 ? 1 : 0;
    if (fg.iterations > 1) worst_before_distance = std::max(worst_before_distance, (x_fg - x_star).cwiseAbs().maxCoeff());
    now.push_back(r.iterations);
    before.push_back(fg.iterations);
    with_active_bounds += fg.iterations > 1 ? 1 : 0;
  }
  std::printf("[ %s N_p=%d: %zu QPs, %d past the first iteration ] iterations p50/p99/p99.9/max: default "
              "%d/%d/%d/%d, fast gradient alone %d/%d/%d/%d; |x - x*| max there: default %.2e, fast gradient alone "
              "%.2e; the same point to 1e-9 on %d QPs\n",
              c.name, c.horizon, qps.size(), with_active_bounds, percentile(now, 0.5), percentile(now, 0.99),
              percentile(now, 0.999), percentile(now, 1.0), percentile(before, 0.5), percentile(before, 0.99),
              percentile(before, 0.999), percentile(before, 1.0), worst_distance, worst_before_distance, as_before);
  EXPECT_GE(with_active_bounds, c.min_active);  // the recorded QPs exercise the active-set phase
  EXPECT_LE(worst_distance, 1e-9);    // there, the QP's solution, to 1e-9
  EXPECT_LE(worst_gap, 1e-12);
  EXPECT_LE(percentile(now, 1.0), 8);  // a handful: at most 7 solves after the first step, on every QP
  EXPECT_LT(percentile(now, 0.999), percentile(before, 0.999));
}

INSTANTIATE_TEST_SUITE_P(ClosedLoop, RecordedBoxQps,
                         ::testing::Values(Case{"paper", false, 1, 6000, 1000}, Case{"fast", true, 1, 6000, 1000},
                                           Case{"fast", true, 5, 2000, 300}, Case{"fast", true, 20, 600, 10}),
                         [](const ::testing::TestParamInfo<Case>& i) {
                           return std::string(i.param.name) + "_Np" + std::to_string(i.param.horizon);
                         });

}  // namespace
}  // namespace veloce
