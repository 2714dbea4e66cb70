// Closed-loop statistics of the Ex-Fast NMPC-PD's solver (docs/controllers.md, "Converged and
// certified"): the share of steps per status, iterations against the certificate, and the cost
// gap to a tight reference solve of the same subproblem, on the paper scenario and on fast
// pick-and-place motions (the paper's waypoints with 0.2 s moves), default plant.
//
//   build/dev/cpp/bench/solver_statistics [horizon] [prediction_step_periods] [seconds] [paper|fast]
//                                         [max_linearizations] [legacy|realistic] [active_set_solves]
//                                         [kink_tolerance]
// realistic: the realistic robot of seed 0 (PlantOptions::realistic, docs/model.md) as the plant.
// legacy: Algorithm 1 on the cost with the last decision as warm start (the solver before).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

#include <veloce/veloce.hpp>

namespace {

using namespace veloce;

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

// The loop's hooks of this program: its time k T_e, and `f` on every step right after it.
template <class F>
struct AfterEachStep : ClosedLoopHooks {
  double period;
  const F& f;
  double release(long k) const noexcept { return static_cast<double>(k) * period; }
  void stepped(ClosedLoopPeriod& p) { f(p); }
};

}  // namespace

int main(int argc, char** argv) {
  const int horizon = argc > 1 ? std::atoi(argv[1]) : 1;
  const int periods = argc > 2 ? std::atoi(argv[2]) : 1;
  const double seconds = argc > 3 ? std::atof(argv[3]) : 13.0;
  const bool fast = argc > 4 && std::strcmp(argv[4], "fast") == 0;

  const Model model;
  PointToPointTiming timing;
  if (fast) timing = PointToPointTiming{0.2, 0.1};
  const PointToPointTrajectory traj(model, paper_scenario_waypoints(), timing);
  ExFastNmpcPdSettings s;
  s.cost.horizon = horizon;
  s.cost.prediction_step_periods = periods;
  if (argc > 5) s.solver.max_linearizations = std::atoi(argv[5]);
  if (argc > 6 && std::strcmp(argv[6], "legacy") == 0) {
    s.solver.gauss_newton = false;
    s.shift_warm_start = false;
  }
  const bool realistic = argc > 6 && std::strcmp(argv[6], "realistic") == 0;
  if (argc > 7) s.solver.active_set_solves = std::atoi(argv[7]);
  if (argc > 8) s.solver.kink_tolerance = std::atof(argv[8]);
  // The Ex-Fast NMPC-PD as ExFastNmpcPd builds it, with the solver's last SolveInfo kept so
  // that the steps that converged by the kink test are known.
  struct Inspected final : BoxSolver {
    explicit Inspected(const FastGradientSettings& settings) : inner(settings) {}
    SolveInfo solve(BoxProblem& problem, DecisionVector& p) noexcept override { return last = inner.solve(problem, p); }
    const char* name() const noexcept override { return "fast_gradient"; }
    FastGradientSolver inner;
    SolveInfo last;
  };
  auto owned_solver = std::make_unique<Inspected>(s.solver);
  const Inspected* solver = owned_solver.get();
  ParameterizedNmpcPd controller(model, s, std::move(owned_solver), "exfast");
  // The reference: Algorithm 1 on the true cost (no Gauss–Newton model), run far beyond the
  // real-time settings, from the controller's solution.
  FastGradientSettings rs;
  rs.gauss_newton = false;
  rs.tolerance = 1e-13;
  rs.max_iterations = 3000;
  FastGradientSolver reference(rs);
  // Algorithm 1 is not monotone at a kink (it returns its last iterate), so the reference is
  // the better of it and of the Gauss–Newton solver run to far tighter tolerances (200
  // linearizations, kink_tolerance 0), both started from the controller's solution.
  FastGradientSettings gs;
  gs.max_linearizations = 200;
  gs.max_qp_iterations = 5000;
  gs.tolerance = 1e-12;
  gs.cost_tolerance = 1e-16;
  gs.kink_tolerance = 0.0;
  FastGradientSolver reference_gn(gs);
  const auto reference_cost = [&](ParameterizedNmpcProblem& problem, const DecisionVector& from) {
    DecisionVector p = from;
    reference.solve(problem, p);
    DecisionVector q = from;
    reference_gn.solve(problem, q);
    return std::min(problem.cost(p), problem.cost(q));
  };

  Plant plant(Params{}, realistic ? PlantOptions::realistic(0) : PlantOptions{});
  plant.reset(traj.sample(0.0).X);
  const int steps = static_cast<int>(std::min(seconds, traj.duration()) / plant.options().period);
  int count[5] = {0, 0, 0, 0, 0};
  int over_bound = 0, no_bound = 0;
  std::vector<double> iterations, bounds, gaps, capped_gaps, kink_gaps;
  double worst_gap = 0.0;
  // The statistics of each step, taken right after it in the library's closed loop
  // (closed_loop.hpp): the realistic plant's following-error trip ends the run as in simulate().
  const auto after_step = [&](const ClosedLoopPeriod& p) {
    const StepInfo& info = p.info;
    const long k = p.k;
    ++count[static_cast<int>(info.status)];
    iterations.push_back(info.iterations);
    if (info.iteration_bound < 0) {
      ++no_bound;
    } else {
      bounds.push_back(info.iteration_bound);
      if (info.iterations > info.iteration_bound) ++over_bound;
    }
    if (info.status == ControllerStatus::kMaxIterations) {
      // How far from optimal the steps that stop at the cap are.
      const DecisionVector p_opt = controller.decision();
      const double c = controller.problem().cost(p_opt);
      const double c_ref = reference_cost(controller.problem(), p_opt);
      capped_gaps.push_back((c - c_ref) / std::max(std::abs(c_ref), 1e-300));
    }
    if (info.status == ControllerStatus::kOk && solver->last.kink) {
      // Every step that converged by the kink test: how far from optimal.
      const DecisionVector p_opt = controller.decision();
      const double c = controller.problem().cost(p_opt);
      const double c_ref = reference_cost(controller.problem(), p_opt);
      kink_gaps.push_back((c - c_ref) / std::max(std::abs(c_ref), 1e-300));
    }
    if (k % 50 == 25 && info.status != ControllerStatus::kFault) {
      const DecisionVector p_opt = controller.decision();
      const double c = controller.problem().cost(p_opt);
      const double c_ref = reference_cost(controller.problem(), p_opt);
      const double gap = (c - c_ref) / std::max(std::abs(c_ref), 1e-300);
      gaps.push_back(gap);
      worst_gap = std::max(worst_gap, gap);
    }
  };
  AfterEachStep<decltype(after_step)> hooks{{}, plant.options().period, after_step};
  const ClosedLoopEnd end = run_closed_loop(controller, &plant, traj, steps, hooks);
  if (end.trip.tripped()) {
    std::printf("following-error trip at t = %g s (step %ld): joint %d |q_d - q| = %g rad > %g rad; the figures "
                "below are of the steps before it\n",
                end.trip.time, end.trip.period, end.trip.joint + 1, end.trip.following_error, end.trip.limit);
  }
  const double n = static_cast<double>(iterations.size());  // the steps run: all of them unless the drives tripped
  std::printf("N_p=%d periods=%d scenario=%s plant=%s steps=%d\n", horizon, periods, fast ? "fast" : "paper",
              realistic ? "realistic" : "default", steps);
  std::printf("  status: ok %.3f %%  max_iterations %.3f %%  time_limit %.3f %%  failure %d  fault %d\n",
              100.0 * count[0] / n, 100.0 * count[1] / n, 100.0 * count[2] / n, count[3], count[4]);
  std::printf("  iterations: p50 %.0f  p99 %.0f  max %.0f;  bound: p50 %.0f  max %.0f;  above bound %d, no bound %d\n",
              percentile(iterations, 0.5), percentile(iterations, 0.99), percentile(iterations, 1.0),
              percentile(bounds, 0.5), percentile(bounds, 1.0), over_bound, no_bound);
  {
    // The iteration distribution in bands: where the active-set solves end and the fast
    // gradient iteration takes over.
    int bands[4] = {0, 0, 0, 0};  // 1, 2..5, 6..20, > 20
    for (double it : iterations) ++bands[it <= 1 ? 0 : it <= 5 ? 1 : it <= 20 ? 2 : 3];
    std::printf("  iterations per step: 1: %.2f %%  2-5: %.2f %%  6-20: %.2f %%  >20: %.2f %%\n", 100.0 * bands[0] / n,
                100.0 * bands[1] / n, 100.0 * bands[2] / n, 100.0 * bands[3] / n);
  }
  std::printf("  relative cost gap to the reference (%zu samples): median %.2e  p99 %.2e  worst %.2e\n", gaps.size(),
              percentile(gaps, 0.5), percentile(gaps, 0.99), worst_gap);
  std::printf("  steps converged at a kink (%zu, %.3f %%): relative cost gap median %.2e  p99 %.2e  worst %.2e\n",
              kink_gaps.size(), 100.0 * kink_gaps.size() / n, percentile(kink_gaps, 0.5), percentile(kink_gaps, 0.99),
              percentile(kink_gaps, 1.0));
  if (!capped_gaps.empty()) {
    std::printf("  steps at the cap (%zu): relative cost gap median %.2e  p90 %.2e  worst %.2e\n", capped_gaps.size(),
                percentile(capped_gaps, 0.5), percentile(capped_gaps, 0.9), percentile(capped_gaps, 1.0));
  }
  return 0;
}
