#include <veloce/nlopt_solver.hpp>

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <new>
#include <sstream>
#include <stdexcept>

#include <nlopt.hpp>

#include <veloce/error.hpp>

namespace veloce {

namespace {

struct AlgorithmEntry {
  const char* name;
  nlopt::algorithm algorithm;
  bool gradient;
  bool constraints;
};

// Local algorithms of NLopt that honour bound constraints.
constexpr AlgorithmEntry kAlgorithms[] = {
    {"LD_SLSQP", nlopt::LD_SLSQP, true, true},
    {"LD_MMA", nlopt::LD_MMA, true, true},
    {"LD_CCSAQ", nlopt::LD_CCSAQ, true, true},
    {"LD_LBFGS", nlopt::LD_LBFGS, true, false},
    {"LD_TNEWTON_PRECOND_RESTART", nlopt::LD_TNEWTON_PRECOND_RESTART, true, false},
    {"LD_VAR2", nlopt::LD_VAR2, true, false},
    {"LN_COBYLA", nlopt::LN_COBYLA, false, true},
    {"LN_BOBYQA", nlopt::LN_BOBYQA, false, false},
    {"LN_NEWUOA_BOUND", nlopt::LN_NEWUOA_BOUND, false, false},
    {"LN_SBPLX", nlopt::LN_SBPLX, false, false},
    {"LN_NELDERMEAD", nlopt::LN_NELDERMEAD, false, false},
};

const AlgorithmEntry* find_algorithm(const std::string& name) noexcept {
  for (const AlgorithmEntry& e : kAlgorithms) {
    if (name == e.name) return &e;
  }
  return nullptr;
}

bool nonnegative_finite(double x) { return std::isfinite(x) && x >= 0.0; }

SolverStatus status_of(nlopt::result code) noexcept {
  switch (code) {
    case nlopt::SUCCESS:
    case nlopt::STOPVAL_REACHED:
    case nlopt::FTOL_REACHED:
    case nlopt::XTOL_REACHED:
      return SolverStatus::kConverged;
    case nlopt::MAXEVAL_REACHED:
      return SolverStatus::kMaxIterations;
    case nlopt::MAXTIME_REACHED:
      return SolverStatus::kTimeLimit;
    default:
      return SolverStatus::kFailure;
  }
}

}  // namespace

// --- Settings and the algorithm table -------------------------------------------------------

const std::vector<std::string>& nlopt_algorithm_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const AlgorithmEntry& e : kAlgorithms) v.emplace_back(e.name);
    return v;
  }();
  return names;
}

std::string nlopt_algorithm_list() {
  std::string s;
  for (const AlgorithmEntry& e : kAlgorithms) {
    if (!s.empty()) s += ", ";
    s += e.name;
  }
  return s;
}

bool nlopt_algorithm_known(const std::string& name) noexcept { return find_algorithm(name) != nullptr; }

bool nlopt_algorithm_uses_gradient(const std::string& name) noexcept {
  const AlgorithmEntry* e = find_algorithm(name);
  return e != nullptr && e->gradient;
}

bool nlopt_algorithm_supports_constraints(const std::string& name) noexcept {
  const AlgorithmEntry* e = find_algorithm(name);
  return e != nullptr && e->constraints;
}

std::string NloptSettings::validation_error() const {
  std::ostringstream msg;
  if (!nlopt_algorithm_known(algorithm)) {
    msg << "algorithm: unknown '" << algorithm << "'; valid: " << nlopt_algorithm_list();
  } else if (!nonnegative_finite(xtol_rel)) {
    msg << "xtol_rel must be >= 0 and finite, got " << xtol_rel;
  } else if (!nonnegative_finite(xtol_abs)) {
    msg << "xtol_abs must be >= 0 and finite, got " << xtol_abs;
  } else if (!nonnegative_finite(ftol_rel)) {
    msg << "ftol_rel must be >= 0 and finite, got " << ftol_rel;
  } else if (!nonnegative_finite(ftol_abs)) {
    msg << "ftol_abs must be >= 0 and finite, got " << ftol_abs;
  } else if (maxeval < 0) {
    msg << "maxeval must be >= 0 (0: no cap), got " << maxeval;
  } else if (!nonnegative_finite(maxtime)) {
    msg << "maxtime must be >= 0 and finite (0: none) [s], got " << maxtime;
  } else if (!nonnegative_finite(initial_step)) {
    msg << "initial_step must be >= 0 and finite (0: NLopt's default), got " << initial_step;
  } else if (!nonnegative_finite(constraint_tolerance)) {
    msg << "constraint_tolerance must be >= 0 and finite, got " << constraint_tolerance;
  } else if (xtol_rel == 0.0 && xtol_abs == 0.0 && ftol_rel == 0.0 && ftol_abs == 0.0 && maxeval == 0 &&
             maxtime == 0.0) {
    msg << "no stopping criterion: set a tolerance, maxeval or maxtime";
  }
  return msg.str();
}

// --- NloptOptimizer -------------------------------------------------------------------------

struct NloptOptimizer::Impl {
  NloptSettings settings;
  int n = 0;
  int m = 0;
  nlopt::opt opt;
  std::vector<double> x, lb, ub;          // NLopt's C++ API takes std::vector
  std::vector<double> best_x, best_g;     // lowest feasible cost seen
  std::vector<double> c;                  // constraint scratch
  // Per minimize()
  NloptObjective* objective = nullptr;
  double scale = 1.0;
  double best_f = std::numeric_limits<double>::infinity();
  bool best_has_gradient = false;
  bool not_finite = false;
  int evaluations = 0;

  double violation(const double* point) noexcept {
    if (m == 0) return 0.0;
    objective->constraints(point, c.data(), nullptr);
    double v = 0.0;
    for (int i = 0; i < m; ++i) {
      if (!(c[i] <= v)) v = std::isnan(c[i]) ? std::numeric_limits<double>::infinity() : c[i];
    }
    return v;
  }

  static double objective_entry(unsigned n, const double* point, double* gradient, void* data) {
    Impl& self = *static_cast<Impl*>(data);
    ++self.evaluations;
    const double value = self.objective->evaluate(point, gradient);
    bool finite = std::isfinite(value);
    if (gradient != nullptr) {
      for (unsigned i = 0; i < n && finite; ++i) finite = std::isfinite(gradient[i]);
    }
    if (!finite) {
      // The prediction left the model's domain: stop the solve (reported as kNotFinite).
      self.not_finite = true;
      self.opt.force_stop();
      return HUGE_VAL;
    }
    if (value < self.best_f && self.violation(point) <= self.settings.constraint_tolerance * 10.0 + 1e-12) {
      self.best_f = value;
      std::copy(point, point + n, self.best_x.begin());
      self.best_has_gradient = gradient != nullptr;
      if (gradient != nullptr) std::copy(gradient, gradient + n, self.best_g.begin());
    }
    if (gradient != nullptr) {
      for (unsigned i = 0; i < n; ++i) gradient[i] *= self.scale;
    }
    return value * self.scale;
  }

  static void constraint_entry(unsigned m, double* result, unsigned n, const double* point, double* jacobian,
                               void* data) {
    Impl& self = *static_cast<Impl*>(data);
    self.objective->constraints(point, result, jacobian);
    (void)m;
    (void)n;
  }
};

NloptOptimizer::NloptOptimizer(const NloptSettings& settings, int dimension, int inequality_constraints)
    : NloptOptimizer((require_valid(settings.validation_error(), "nlopt settings"), settings), dimension,
                     inequality_constraints, Prevalidated{}) {}

NloptOptimizer::NloptOptimizer(const NloptSettings& settings, int dimension, int inequality_constraints,
                               Prevalidated) {
  if (dimension < 1 || dimension > 100000) {
    throw InvalidArgument("nlopt dimension must lie in [1, 100000], got " + std::to_string(dimension));
  }
  if (inequality_constraints < 0) throw InvalidArgument("nlopt constraints: count must be >= 0");
  const AlgorithmEntry& entry = *find_algorithm(settings.algorithm);
  if (inequality_constraints > 0 && !entry.constraints) {
    throw InvalidArgument("nlopt: " + settings.algorithm +
                          " does not support inequality constraints; use LD_SLSQP, LD_MMA, LD_CCSAQ or LN_COBYLA");
  }
  impl_ = std::make_unique<Impl>();
  Impl& m = *impl_;
  m.settings = settings;
  m.n = dimension;
  m.m = inequality_constraints;
  m.x.assign(dimension, 0.0);
  m.lb.assign(dimension, -1.0);
  m.ub.assign(dimension, 1.0);
  m.best_x.assign(dimension, 0.0);
  m.best_g.assign(dimension, 0.0);
  m.c.assign(std::max(inequality_constraints, 1), 0.0);
  try {
    m.opt = nlopt::opt(entry.algorithm, static_cast<unsigned>(dimension));
    m.opt.set_min_objective(&Impl::objective_entry, &m);
    if (inequality_constraints > 0) {
      const std::vector<double> tol(inequality_constraints, settings.constraint_tolerance);
      m.opt.add_inequality_mconstraint(&Impl::constraint_entry, &m, tol);
    }
    m.opt.set_xtol_rel(settings.xtol_rel);
    m.opt.set_xtol_abs(settings.xtol_abs);
    m.opt.set_ftol_rel(settings.ftol_rel);
    m.opt.set_ftol_abs(settings.ftol_abs);
    m.opt.set_maxeval(settings.maxeval);
    m.opt.set_maxtime(settings.maxtime);
    if (settings.initial_step > 0.0) m.opt.set_initial_step(settings.initial_step);
  } catch (const std::exception& e) {
    throw InvalidArgument(std::string("nlopt setup of ") + settings.algorithm + " failed: " + e.what());
  }
}

NloptOptimizer::~NloptOptimizer() = default;
NloptOptimizer::NloptOptimizer(NloptOptimizer&&) noexcept = default;
NloptOptimizer& NloptOptimizer::operator=(NloptOptimizer&&) noexcept = default;

int NloptOptimizer::dimension() const noexcept { return impl_->n; }
int NloptOptimizer::constraint_count() const noexcept { return impl_->m; }
const NloptSettings& NloptOptimizer::settings() const noexcept { return impl_->settings; }

NloptResult NloptOptimizer::minimize(NloptObjective& objective, double* x, const double* lower,
                                     const double* upper, double cost_scale) noexcept {
  Impl& m = *impl_;
  NloptResult result;
  m.objective = &objective;
  m.scale = (std::isfinite(cost_scale) && cost_scale > 0.0) ? cost_scale : 1.0;
  m.best_f = std::numeric_limits<double>::infinity();
  m.best_has_gradient = false;
  m.not_finite = false;
  m.evaluations = 0;
  for (int i = 0; i < m.n; ++i) {
    m.lb[i] = lower[i];
    m.ub[i] = std::max(upper[i], lower[i]);
    m.x[i] = std::clamp(std::isfinite(x[i]) ? x[i] : 0.0, m.lb[i], m.ub[i]);
  }
  try {
    m.opt.set_lower_bounds(m.lb);
    m.opt.set_upper_bounds(m.ub);
    m.opt.set_force_stop(0);
    double f = 0.0;
    const nlopt::result code = m.opt.optimize(m.x, f);
    result.nlopt_code = static_cast<int>(code);
    result.status = status_of(code);
  } catch (const nlopt::roundoff_limited&) {
    result.nlopt_code = NLOPT_ROUNDOFF_LIMITED;
    result.status = SolverStatus::kFailure;
  } catch (const nlopt::forced_stop&) {
    result.nlopt_code = NLOPT_FORCED_STOP;
    result.status = m.not_finite ? SolverStatus::kNotFinite : SolverStatus::kFailure;
  } catch (const std::bad_alloc&) {
    result.nlopt_code = NLOPT_OUT_OF_MEMORY;
    result.status = SolverStatus::kFailure;
  } catch (const std::invalid_argument&) {
    result.nlopt_code = NLOPT_INVALID_ARGS;
    result.status = SolverStatus::kFailure;
  } catch (...) {
    result.nlopt_code = NLOPT_FAILURE;
    result.status = SolverStatus::kFailure;
  }
  if (m.not_finite) result.status = SolverStatus::kNotFinite;
  result.evaluations = m.evaluations;
  if (std::isfinite(m.best_f)) {
    std::copy(m.best_x.begin(), m.best_x.end(), x);
    result.cost = m.best_f;
    result.max_violation = m.violation(x);
    if (m.best_has_gradient) {
      // The fast gradient solver's measure with L = 1/scale: L max |x − Proj(x − ∇J/L)|.
      const double L = 1.0 / m.scale;
      double step = 0.0;
      for (int i = 0; i < m.n; ++i) {
        const double moved = std::clamp(x[i] - m.best_g[i] / L, m.lb[i], m.ub[i]);
        step = std::max(step, std::abs(moved - x[i]));
      }
      result.projected_gradient_norm = L * step;
    }
  } else {
    // Nothing finite was evaluated: return the projected warm start.
    std::copy(m.x.begin(), m.x.end(), x);
    for (int i = 0; i < m.n; ++i) x[i] = std::clamp(x[i], m.lb[i], m.ub[i]);
    result.cost = std::numeric_limits<double>::quiet_NaN();
    if (result.status != SolverStatus::kFailure) result.status = SolverStatus::kNotFinite;
  }
  m.objective = nullptr;
  return result;
}

// --- NloptBoxSolver -------------------------------------------------------------------------

namespace {

// A BoxProblem seen through raw arrays; derivative-free algorithms get the cost-only call.
class BoxObjective final : public NloptObjective {
 public:
  BoxObjective(BoxProblem& problem, int n) noexcept : problem_(problem), p_(n), g_(n) {}

  double evaluate(const double* x, double* gradient) noexcept override {
    for (Eigen::Index i = 0; i < p_.size(); ++i) p_[i] = x[i];
    if (gradient == nullptr) return problem_.cost(p_);
    const double value = problem_.evaluate(p_, g_);
    if (gradient != nullptr) {
      if (g_.size() != p_.size()) return std::numeric_limits<double>::quiet_NaN();
      for (Eigen::Index i = 0; i < p_.size(); ++i) gradient[i] = g_[i];
    }
    return value;
  }

 private:
  BoxProblem& problem_;
  DecisionVector p_, g_;
};

}  // namespace

NloptBoxSolver::NloptBoxSolver(const NloptSettings& settings, int dimension)
    : NloptBoxSolver((require_valid(settings.validation_error(), "nlopt settings"), settings), dimension,
                     Prevalidated{}) {}

NloptBoxSolver::NloptBoxSolver(const NloptSettings& settings, int dimension, Prevalidated) : settings_(settings) {
  uses_gradient_ = nlopt_algorithm_uses_gradient(settings_.algorithm);
  if (dimension > 0) prepare(dimension);
}

NloptBoxSolver::~NloptBoxSolver() = default;
NloptBoxSolver::NloptBoxSolver(NloptBoxSolver&&) noexcept = default;
NloptBoxSolver& NloptBoxSolver::operator=(NloptBoxSolver&&) noexcept = default;

void NloptBoxSolver::prepare(int dimension) {
  if (dimension < 1 || dimension > kMaxDecision) {
    throw InvalidArgument("nlopt box solver: dimension must lie in [1, " + std::to_string(kMaxDecision) +
                          "], got " + std::to_string(dimension));
  }
  if (optimizer_ && optimizer_->dimension() == dimension) return;
  optimizer_ = std::make_unique<NloptOptimizer>(settings_, dimension, 0, Prevalidated{});  // checked at construction
}

SolveInfo NloptBoxSolver::solve(BoxProblem& problem, DecisionVector& p) noexcept {
  SolveInfo info;
  info.status = SolverStatus::kFailure;
  const int n = problem.dimension();
  try {
    prepare(n);  // a no-op unless the dimension changed
  } catch (...) {
    last_code_ = NLOPT_FAILURE;
    return info;
  }
  DecisionVector lower(n), upper(n);
  problem.bounds(lower, upper);
  if (p.size() != n) p = DecisionVector::Zero(n);
  p = p.cwiseMax(lower).cwiseMin(upper);
  double scale = 1.0;
  if (settings_.scale_cost) {
    const double L = problem.lipschitz(p);
    if (std::isfinite(L) && L > 0.0) scale = 1.0 / L;
  }
  BoxObjective objective(problem, n);
  double x[kMaxDecision];
  for (int i = 0; i < n; ++i) x[i] = p[i];
  const NloptResult r = optimizer_->minimize(objective, x, lower.data(), upper.data(), scale);
  for (int i = 0; i < n; ++i) p[i] = x[i];
  last_code_ = r.nlopt_code;
  info.status = r.status;
  info.iterations = r.evaluations;
  info.cost = r.cost;
  info.projected_gradient_norm = r.projected_gradient_norm;
  info.lipschitz = uses_gradient_ ? 1.0 / scale : 0.0;
  return info;
}

}  // namespace veloce
