#include <veloce/solver_comparison.hpp>

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <memory>
#include <sstream>

#include <veloce/clock.hpp>
#include <veloce/error.hpp>
#include <veloce/nlopt_parameterized_nmpc.hpp>
#include <veloce/trajectory.hpp>

namespace veloce {

namespace {

// A copy of one step's subproblem, taken right after the step (outside its timed section).
template <class Problem, class Decision>
struct Snapshot {
  Problem problem;
  Decision warm_start;  // the controller's decision before the step
  Decision solution;    // after
};

// Forwards to a controller and copies its subproblem at chosen steps.
template <class Inner, class Problem, class Decision>
class SampledController final : public Controller {
 public:
  SampledController(Inner& inner, std::vector<int> sample_steps)
      : inner_(inner), sample_steps_(std::move(sample_steps)) {
    snapshots_.reserve(sample_steps_.size());
  }

  StepInfo step(const Measurement& measurement, const Reference& reference, double t,
                Vec4& torque) noexcept override {
    const bool sample = next_ < sample_steps_.size() && k_ == sample_steps_[next_];
    if (sample) warm_ = inner_.decision();
    const StepInfo info = inner_.step(measurement, reference, t, torque);
    if (sample) {
      ++next_;
      if (info.status != ControllerStatus::kFault && snapshots_.size() < snapshots_.capacity()) {
        snapshots_.push_back({inner_.problem(), warm_, inner_.decision()});
      }
    }
    ++k_;
    return info;
  }
  void reset() noexcept override {
    inner_.reset();
    k_ = 0;
    next_ = 0;
    snapshots_.clear();
  }
  const char* name() const noexcept override { return inner_.name(); }
  bool faulted() const noexcept override { return inner_.faulted(); }
  PlausibilityLimits plausibility_limits() const noexcept override { return inner_.plausibility_limits(); }
  double period() const noexcept override { return inner_.period(); }

  std::vector<Snapshot<Problem, Decision>>& snapshots() noexcept { return snapshots_; }

 private:
  Inner& inner_;
  std::vector<int> sample_steps_;
  std::vector<Snapshot<Problem, Decision>> snapshots_;
  Decision warm_;
  int k_ = 0;
  std::size_t next_ = 0;
};

std::vector<int> sample_steps(int steps, int count) {
  std::vector<int> k;
  if (count <= 0 || steps <= 0) return k;
  count = std::min(count, steps);
  for (int s = 0; s < count; ++s) k.push_back(static_cast<int>((s + 0.5) * steps / count));
  return k;
}

double median_of(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// J − J*, relative to |J*| and to the decrease available from the warm start.
struct GapSample {
  double J, J_star, J_warm;
};

CostGap summarize(const std::vector<GapSample>& samples) {
  CostGap g;
  g.samples = static_cast<int>(samples.size());
  if (samples.empty()) return g;
  std::vector<double> rel, red;
  for (const GapSample& s : samples) {
    const double gap = std::max(0.0, s.J - s.J_star);
    const double scale = std::max(std::abs(s.J_star), std::numeric_limits<double>::min());
    rel.push_back(gap / scale);
    const double available = s.J_warm - s.J_star;
    red.push_back(available > 0.0 ? gap / available : 0.0);
    g.absolute_max = std::max(g.absolute_max, gap);
  }
  g.relative_median = median_of(rel);
  g.relative_max = *std::max_element(rel.begin(), rel.end());
  g.reducible_median = median_of(red);
  g.reducible_max = *std::max_element(red.begin(), red.end());
  return g;
}

// Status counts, iterations, timing and tracking of a finished run.
void fill_from_log(const SimulationLog& log, ComparisonRun& run) {
  run.steps = log.steps;
  run.duration = log.steps * log.period;
  run.error = log.error;
  run.compute_us = timing_statistics(log.compute_us.cast<double>(), log.steps);
  // Counted over every step by the simulation itself (RunMetrics).
  run.status_counts = log.metrics.status_counts;
  run.mean_iterations = log.metrics.mean_iterations;
  if (log.steps > 0) run.tracking = tracking_metrics(log);
}

// Compares the run with the Ex-Fast run of the same horizon over the same steps.
void compare_with_exfast(const SimulationLog& exfast, ComparisonRun& run) {
  const int n = std::min(run.steps, exfast.steps);
  if (n <= 0) return;
  run.exfast_window = timing_statistics(exfast.compute_us.cast<double>(), n);
  run.exfast_tracking_window = tracking_metrics(exfast, false, n);  // no copy of the 13 s log
  if (run.exfast_window.median > 0.0) run.speed_ratio_median = run.compute_us.median / run.exfast_window.median;
  if (run.exfast_window.p99 > 0.0) run.speed_ratio_p99 = run.compute_us.p99 / run.exfast_window.p99;
}

// J* of parameterized snapshots: the best of the controller's solution and the tight references.
CostGap parameterized_gap(std::vector<Snapshot<ParameterizedNmpcProblem, DecisionVector>>& snapshots,
                          const NloptSettings& reference) {
  std::vector<GapSample> samples;
  if (snapshots.empty()) return {};
  const int d = snapshots.front().problem.dimension();
  NloptSettings slsqp = reference, mma = reference;
  slsqp.algorithm = "LD_SLSQP";
  mma.algorithm = "LD_MMA";
  NloptBoxSolver solvers[] = {NloptBoxSolver(slsqp, d), NloptBoxSolver(mma, d)};
  for (auto& s : snapshots) {
    ParameterizedNmpcProblem& problem = s.problem;
    DecisionVector lower, upper;
    problem.bounds(lower, upper);
    DecisionVector warm = s.warm_start.size() == d ? s.warm_start : DecisionVector::Zero(d);
    warm = warm.cwiseMax(lower).cwiseMin(upper);
    const double J = problem.cost(s.solution);
    double J_star = J;
    for (NloptBoxSolver& solver : solvers) {
      DecisionVector p = s.solution;
      solver.solve(problem, p);
      const double Jr = problem.cost(p);
      if (std::isfinite(Jr)) J_star = std::min(J_star, Jr);
    }
    if (std::isfinite(J) && std::isfinite(J_star)) samples.push_back({J, J_star, problem.cost(warm)});
  }
  return summarize(samples);
}

CostGap classical_gap(std::vector<Snapshot<ClassicalNmpcProblem, SequenceVector>>& snapshots,
                      const NloptSettings& reference) {
  std::vector<GapSample> samples;
  if (snapshots.empty()) return {};
  ClassicalNmpcProblem& first = snapshots.front().problem;
  const int d = first.dimension(), m = first.constraint_count();
  std::vector<std::unique_ptr<NloptOptimizer>> solvers;
  for (const char* algorithm : {"LD_SLSQP", "LD_MMA"}) {
    NloptSettings s = reference;
    s.algorithm = algorithm;
    solvers.push_back(std::make_unique<NloptOptimizer>(s, d, m));
  }
  for (auto& s : snapshots) {
    ClassicalNmpcProblem& problem = s.problem;
    SequenceVector lower, upper;
    problem.bounds(lower, upper);
    // The warm start as the controller formed it: shifted by one interval, then projected.
    SequenceVector warm = s.warm_start.size() == d ? s.warm_start : SequenceVector::Zero(d);
    for (int i = 0; i + 1 < problem.horizon(); ++i) warm.segment<4>(4 * i) = warm.segment<4>(4 * (i + 1));
    warm = warm.cwiseMax(lower).cwiseMin(upper);
    const double J = problem.cost(s.solution);
    double J_star = J;
    for (auto& solver : solvers) {
      SequenceVector u = s.solution;
      const NloptResult r = solver->minimize(problem, u.data(), lower.data(), upper.data(), problem.cost_scale());
      const double Jr = problem.cost(u);
      if (std::isfinite(Jr) && r.max_violation <= 1e-9) J_star = std::min(J_star, Jr);
    }
    if (std::isfinite(J) && std::isfinite(J_star)) samples.push_back({J, J_star, problem.cost(warm)});
  }
  return summarize(samples);
}

SimulationLog run_loop(Controller& controller, const Reference& reference, const SolverComparisonSettings& s,
                       double duration) {
  Plant plant(s.params, s.plant);
  SimulationOptions options;
  options.duration = duration;
  return simulate(controller, reference, plant, options);
}

// Steps of a slow run: duration_slow, unless a probe says the run would exceed the wall budget.
int slow_run_steps(Controller& controller, const Reference& reference, const SolverComparisonSettings& s,
                   int slow_steps, bool& budget_limited) {
  budget_limited = false;
  if (s.slow_run_budget_s <= 0.0) return slow_steps;
  const int probe = std::min(s.probe_steps, slow_steps);
  const double start = monotonic_us();
  run_loop(controller, reference, s, probe * s.plant.period);
  const double per_step_s = (monotonic_us() - start) * 1e-6 / probe;
  if (!(per_step_s > 0.0) || per_step_s * slow_steps <= s.slow_run_budget_s) return slow_steps;
  budget_limited = true;
  const double affordable = s.slow_run_budget_s / per_step_s;
  return std::clamp(static_cast<int>(affordable), std::min(s.min_slow_steps, slow_steps), slow_steps);
}

}  // namespace

NloptSettings tight_nlopt_settings() {
  NloptSettings s;
  s.algorithm = "LD_SLSQP";
  s.xtol_rel = 1e-12;
  s.xtol_abs = 1e-14;
  s.ftol_rel = 1e-15;
  s.ftol_abs = 0.0;
  s.maxeval = 20000;
  s.maxtime = 0.0;
  s.constraint_tolerance = 1e-12;
  return s;
}

TimingStatistics timing_statistics(const Eigen::VectorXd& values, int n) {
  TimingStatistics t;
  n = std::min<int>(n, static_cast<int>(values.size()));
  if (n <= 0) return t;
  std::vector<double> v(values.data(), values.data() + n);
  std::sort(v.begin(), v.end());
  t.median = n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  const int rank = static_cast<int>(std::ceil(0.99 * n));
  t.p99 = v[std::clamp(rank - 1, 0, n - 1)];
  t.max = v.back();
  double sum = 0.0;
  for (double x : v) sum += x;
  t.mean = sum / n;
  return t;
}

std::string SolverComparisonSettings::validation_error() const {
  std::ostringstream msg;
  if (horizons.empty()) return "horizons must not be empty";
  for (int n : horizons) {
    if (n < 1 || n > kMaxHorizon) {
      msg << "horizons: each must lie in [1, " << kMaxHorizon << "], got " << n;
      return msg.str();
    }
  }
  for (const std::string& a : algorithms) {
    if (!nlopt_algorithm_known(a)) return "algorithms: unknown '" + a + "'; valid: " + nlopt_algorithm_list();
  }
  if (!(std::isfinite(duration_fast))) return "duration_fast must be finite";
  if (!(std::isfinite(duration_slow) && duration_slow > 0.0)) return "duration_slow must be positive and finite";
  if (cost_samples < 0 || cost_samples > 100000) return "cost_samples must lie in [0, 100000]";
  if (!(std::isfinite(slow_run_budget_s) && slow_run_budget_s >= 0.0)) {
    return "slow_run_budget_s must be >= 0 and finite (0: none)";
  }
  if (probe_steps < 1 || probe_steps > 1000) return "probe_steps must lie in [1, 1000]";
  if (min_slow_steps < 1) return "min_slow_steps must be >= 1";
  ClassicalNmpcSettings c = classical;
  c.cost.horizon = 1;  // checked per horizon at run time
  const std::string part_error = first_part_error({
      {"exfast", exfast.validation_error()},  {"nlopt", nlopt.validation_error()},
      {"classical", c.validation_error()},    {"reference", reference.validation_error()},
      {"plant", plant.validation_error()},    {"params", params.validation_error()},
  });
  if (!part_error.empty()) return part_error;
  return {};
}

SolverComparison compare_solvers(const SolverComparisonSettings& s) {
  const std::string error = s.validation_error();
  if (!error.empty()) throw InvalidArgument("comparison settings: " + error);
  const double wall_start = monotonic_us();
  const Model model(s.params);
  const PointToPointTrajectory scenario = paper_scenario(model);
  const double period = s.plant.period;
  const double fast = s.duration_fast > 0.0 ? s.duration_fast : scenario.duration();
  const double slow = std::min(s.duration_slow, fast);
  const int slow_steps = static_cast<int>(std::lround(slow / period));

  SolverComparison out;
  for (int horizon : s.horizons) {
    // --- Ex-Fast NMPC-PD: the reference of every ratio at this horizon. ---
    ExFastNmpcPdSettings ex_settings = s.exfast;
    ex_settings.cost.horizon = horizon;
    ExFastNmpcPd exfast(model, ex_settings);
    const int fast_steps = static_cast<int>(std::lround(fast / period));
    SampledController<ParameterizedNmpcPd, ParameterizedNmpcProblem, DecisionVector> ex_sampled(
        exfast, sample_steps(fast_steps, s.cost_samples));
    const SimulationLog ex_log = run_loop(ex_sampled, scenario, s, fast);
    ComparisonRun ex_run;
    ex_run.family = "exfast";
    ex_run.solver = "fast_gradient";
    ex_run.horizon = horizon;
    ex_run.decision_size = ex_settings.parameterization.dimension();
    fill_from_log(ex_log, ex_run);
    compare_with_exfast(ex_log, ex_run);
    ex_run.cost_gap = parameterized_gap(ex_sampled.snapshots(), s.reference);
    out.runs.push_back(ex_run);
    // The Ex-Fast NMPC-PD again over the shortened window, right before each slow run: the
    // paired measurement its speed ratio uses (both see the same machine load).
    const auto exfast_window = [&](int steps) {
      ExFastNmpcPd paired(model, ex_settings);
      return run_loop(paired, scenario, s, steps * period);
    };

    for (const std::string& algorithm : s.algorithms) {
      if (s.run_parameterized) {
        ComparisonRun run;
        run.family = "nlopt_parameterized";
        run.solver = algorithm;
        run.horizon = horizon;
        run.decision_size = ex_settings.parameterization.dimension();
        run.shortened = true;
        try {
          NloptParameterizedNmpcSettings ns;
          static_cast<ParameterizedNmpcPdSettings&>(ns) = ex_settings;
          ns.solver = s.nlopt;
          ns.solver.algorithm = algorithm;
          NloptParameterizedNmpc controller(model, ns);
          const int steps = slow_run_steps(controller, scenario, s, slow_steps, run.budget_limited);
          SampledController<ParameterizedNmpcPd, ParameterizedNmpcProblem, DecisionVector> sampled(
              controller, sample_steps(steps, s.cost_samples));
          const SimulationLog paired = exfast_window(steps);
          const SimulationLog log = run_loop(sampled, scenario, s, steps * period);
          fill_from_log(log, run);
          compare_with_exfast(paired, run);
          run.cost_gap = parameterized_gap(sampled.snapshots(), s.reference);
        } catch (const std::exception& e) {
          run.error = e.what();
        }
        out.runs.push_back(run);
      }
      if (s.run_classical) {
        ComparisonRun run;
        run.family = "classical";
        run.solver = algorithm;
        run.horizon = horizon;
        run.decision_size = 4 * horizon;
        run.shortened = true;
        try {
          ClassicalNmpcSettings cs = s.classical;
          cs.cost.horizon = horizon;
          cs.solver = s.nlopt;
          cs.solver.algorithm = algorithm;
          ClassicalNmpc controller(model, cs);
          const int steps = slow_run_steps(controller, scenario, s, slow_steps, run.budget_limited);
          SampledController<ClassicalNmpc, ClassicalNmpcProblem, SequenceVector> sampled(
              controller, sample_steps(steps, s.cost_samples));
          const SimulationLog paired = exfast_window(steps);
          const SimulationLog log = run_loop(sampled, scenario, s, steps * period);
          fill_from_log(log, run);
          compare_with_exfast(paired, run);
          run.cost_gap = classical_gap(sampled.snapshots(), s.reference);
        } catch (const std::exception& e) {
          run.error = e.what();
        }
        out.runs.push_back(run);
      }
    }
  }
  out.wall_time_s = (monotonic_us() - wall_start) * 1e-6;
  return out;
}

}  // namespace veloce
