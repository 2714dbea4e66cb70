#pragma once
//! The computation-time comparison of the paper's Fig. 4 (docs/nlopt.md), run in C++ so that no
//! interpreter overhead enters the timings: per-step time of the Ex-Fast NMPC-PD (fast gradient),
//! of the same parameterized problem solved by NLopt algorithms, and of the classical NMPC (the
//! whole torque sequence) solved by the same algorithms, for several horizons, all measured one
//! after the other in one process, on closed-loop runs of the paper's scenario.
//!
//! Per run: median, p99 and max of StepInfo::compute_us; the status counts; the tracking RMSE
//! (tracking_metrics); and the cost reached relative to a converged optimum of the same
//! subproblem: at sampled steps the prepared problem and the controller's solution are copied
//! (outside the timed step), and after the run each copy is re-solved by a tight-tolerance NLopt
//! reference (LD_SLSQP and LD_MMA from the controller's solution; the best of the three is J*).
//! The NLopt runs last duration_slow (a shortened run from t = 0); the Ex-Fast runs last
//! duration_fast. Each slow run is paired with a fresh Ex-Fast run of the same horizon over the
//! same window, made right before it, and its speed ratios are taken against that pair, so that
//! both sides of a ratio see the same machine load.

#include <array>
#include <string>
#include <vector>

#include <veloce/classical_nmpc.hpp>
#include <veloce/ex_fast_nmpc_pd.hpp>
#include <veloce/nlopt_solver.hpp>
#include <veloce/params.hpp>
#include <veloce/plant.hpp>
#include <veloce/simulation.hpp>

namespace veloce {

//! The reference solver's settings: xtol_rel 1e-12, xtol_abs 1e-14, ftol_rel 1e-15, 20000 evaluations.
NloptSettings tight_nlopt_settings();

//! What to compare, and how.
struct SolverComparisonSettings {
  std::vector<int> horizons{1, 5, 10, 20};  //!< N_p values
  std::vector<std::string> algorithms{"LD_SLSQP", "LD_MMA", "LD_LBFGS", "LN_COBYLA", "LN_BOBYQA"};
  bool run_parameterized = true;  //!< run the NLopt-parameterized family
  bool run_classical = true;      //!< run the classical family
  double duration_fast = 13.0; //!< Ex-Fast run [s]; <= 0: the whole scenario
  double duration_slow = 0.1;  //!< NLopt runs (shortened, from t = 0) [s]
  //! Wall-time budget of one NLopt run [s]; 0: none. A probe of probe_steps steps estimates the
  //! time per step, and a run that would exceed the budget is shortened further (to no fewer than
  //! min_slow_steps steps): the derivative-free classical NMPC takes seconds per step at N_p = 20.
  double slow_run_budget_s = 60.0;
  int probe_steps = 5;         //!< steps of the budget probe (not part of the statistics)
  int min_slow_steps = 20;     //!< a budget-limited run still has this many steps
  int cost_samples = 10;       //!< sampled steps per run for the cost gap; 0: none
  ExFastNmpcPdSettings exfast; //!< base settings of every parameterized controller (horizon set per run)
  NloptSettings nlopt;         //!< tolerances of the NLopt controllers (algorithm set per run)
  ClassicalNmpcSettings classical;  //!< base settings of the classical NMPC (horizon, solver set per run)
  NloptSettings reference = tight_nlopt_settings();  //!< the J* solver (run as LD_SLSQP and as LD_MMA)
  PlantOptions plant;          //!< the simulated robot (the project's reference plant)
  Params params;               //!< the robot, for plant and controllers alike

  //! Empty when valid, otherwise a message naming the field.
  std::string validation_error() const;
};

//! Order statistics of a sample.
struct TimingStatistics {
  double median = 0.0, p99 = 0.0, max = 0.0, mean = 0.0;  //!< [µs]
};

//! The cost gap at the sampled steps: J the controller's cost, J* the reference optimum, J_0 the
//! cost at the warm start the controller started from.
struct CostGap {
  int samples = 0;
  double relative_median = 0.0;    //!< median of (J − J*) / |J*|
  double relative_max = 0.0;       //!< max of the same
  double reducible_median = 0.0;   //!< median of (J − J*) / (J_0 − J*): the share of the decrease missed
  double reducible_max = 0.0;      //!< max of the same
  double absolute_max = 0.0;       //!< max of J − J*
};

//! One closed-loop run of one controller.
struct ComparisonRun {
  std::string family;      //!< "exfast", "nlopt_parameterized" or "classical"
  std::string solver;      //!< "fast_gradient" or the NLopt algorithm
  int horizon = 0;         //!< N_p
  int decision_size = 0;   //!< 4 or 8 (parameterized), 4 N_p (classical)
  double duration = 0.0;   //!< simulated [s]
  bool shortened = false;  //!< ran duration_slow instead of duration_fast
  bool budget_limited = false;  //!< shortened below duration_slow by slow_run_budget_s
  int steps = 0;
  TimingStatistics compute_us;    //!< per-step computation time over the run
  TimingStatistics exfast_window; //!< the paired Ex-Fast run (same N_p, same window, just before)
  double speed_ratio_median = 0.0;  //!< compute_us.median / exfast_window.median
  double speed_ratio_p99 = 0.0;     //!< compute_us.p99 / exfast_window.p99
  double mean_iterations = 0.0;     //!< solver iterations (NLopt: cost evaluations) per step
  //! Steps per ControllerStatus (indexed by its value), as the run's RunMetrics counted them.
  std::array<int, kControllerStatusCount> status_counts{};
  TrackingMetrics tracking;         //!< RMSE over the run (eq. 14–16)
  TrackingMetrics exfast_tracking_window;  //!< the paired Ex-Fast run's RMSE
  CostGap cost_gap;
  std::string error;                //!< why the run stopped early or could not be made; else empty
};

//! The whole comparison.
struct SolverComparison {
  std::vector<ComparisonRun> runs;
  double wall_time_s = 0.0;  //!< of the whole comparison
};

//! Runs the comparison. Throws InvalidArgument for invalid settings; a controller that cannot be
//! built (e.g. an algorithm that rejects a setting) is reported in its run's error.
SolverComparison compare_solvers(const SolverComparisonSettings& settings = {});

//! Median, p99 (nearest rank) and max of the first n entries of values.
TimingStatistics timing_statistics(const Eigen::VectorXd& values, int n);

}  // namespace veloce
