#include <veloce/fast_gradient_solver.hpp>

#include <cmath>
#include <sstream>

#include <veloce/error.hpp>

namespace veloce {

namespace {

void project(DecisionVector& p, const DecisionVector& lower, const DecisionVector& upper) noexcept {
  p = p.cwiseMax(lower).cwiseMin(upper);
}

bool finite(double cost, const DecisionVector& g) noexcept { return std::isfinite(cost) && g.allFinite(); }

}  // namespace

const char* to_string(SolverStatus status) noexcept {
  switch (status) {
    case SolverStatus::kConverged:
      return "converged";
    case SolverStatus::kMaxIterations:
      return "max_iterations";
    case SolverStatus::kTimeLimit:
      return "time_limit";
    case SolverStatus::kNotFinite:
      return "not_finite";
    case SolverStatus::kFailure:
      return "failure";
  }
  return "unknown";
}

std::string FastGradientSettings::validation_error() const {
  std::ostringstream msg;
  if (max_iterations < 1 || max_iterations > 100000) {
    msg << "max_iterations must lie in [1, 100000], got " << max_iterations;
  } else if (!(std::isfinite(tolerance) && tolerance >= 0.0)) {
    msg << "tolerance must be >= 0 and finite, got " << tolerance;
  } else if (!(beta >= 0.0 && beta < 1.0)) {
    msg << "beta must lie in [0, 1), got " << beta;
  } else if (!(std::isfinite(lipschitz_safety) && lipschitz_safety > 0.0)) {
    msg << "lipschitz_safety must be positive and finite, got " << lipschitz_safety;
  }
  return msg.str();
}

FastGradientSolver::FastGradientSolver(const FastGradientSettings& settings) : settings_(settings) {
  const std::string error = settings_.validation_error();
  if (!error.empty()) throw InvalidArgument("fast gradient solver: " + error);
}

namespace {

// The iteration of Algorithm 1 on vectors of type V: fixed-size Vec4 for the common 4-dimensional
// decision (unrolled, no runtime sizes), DecisionVector otherwise. Problem calls convert.
template <class V>
void iterate(const FastGradientSettings& settings, BoxProblem& problem, const V& lower, const V& upper,
             const V& step_scale, V& x, SolveInfo& info) noexcept {
  DecisionVector point(problem.dimension()), gradient_out(problem.dimension());
  V y = x, x_previous = x, gradient = x;
  double t = 1.0;
  info.status = SolverStatus::kMaxIterations;
  for (int k = 0; k < settings.max_iterations; ++k) {
    point = y;
    const double cost_y = problem.evaluate(point, gradient_out);
    if (!finite(cost_y, gradient_out)) {
      info.status = SolverStatus::kNotFinite;
      info.cost = cost_y;
      return;
    }
    gradient = gradient_out;
    // Algorithm 1, line 2: the projected gradient step from the extrapolated point.
    x = (y - gradient.cwiseQuotient(step_scale)).cwiseMax(lower).cwiseMin(upper);
    const V move = x - y;
    const double step = move.cwiseAbs().maxCoeff();
    info.projected_gradient_norm = move.cwiseProduct(step_scale).cwiseAbs().maxCoeff();
    ++info.iterations;
    if (step <= settings.tolerance) {
      info.status = SolverStatus::kConverged;
      return;
    }
    // Algorithm 1, line 3: extrapolation. The gradient restart scheme drops the momentum
    // when it points uphill, which keeps the iteration monotone in practice.
    if (settings.restart && gradient.dot(x - x_previous) > 0.0) {
      t = 1.0;
      y = x;
    } else {
      double beta = settings.beta;
      if (settings.momentum == MomentumRule::kNesterov) {
        const double t_next = 0.5 * (1.0 + std::sqrt(1.0 + 4.0 * t * t));
        beta = (t - 1.0) / t_next;
        t = t_next;
      }
      y = x + beta * (x - x_previous);
    }
    x_previous = x;
  }
}

}  // namespace

SolveInfo FastGradientSolver::solve(BoxProblem& problem, DecisionVector& p) noexcept {
  SolveInfo info;
  const int n = problem.dimension();
  DecisionVector lower(n), upper(n);
  problem.bounds(lower, upper);
  project(p, lower, upper);

  DecisionVector step_scale(n);  // D (or L in every coordinate): the step is ∇J ./ D
  if (!(settings_.diagonal_scaling && problem.curvature_diagonal(p, step_scale) && step_scale.size() == n &&
        step_scale.allFinite() && (step_scale.array() > 0.0).all())) {
    const double L0 = problem.lipschitz(p);
    // A vanishing estimate means a flat cost: any positive L is then safe.
    step_scale.setConstant(n, (std::isfinite(L0) && L0 > 0.0) ? L0 : 1.0);
  }
  step_scale *= settings_.lipschitz_safety;
  info.lipschitz = step_scale.maxCoeff();

  if (n == 4) {
    Vec4 x = p;
    iterate<Vec4>(settings_, problem, lower, upper, step_scale, x, info);
    p = x;
  } else {
    iterate<DecisionVector>(settings_, problem, lower, upper, step_scale, p, info);
  }
  if (info.status == SolverStatus::kNotFinite) return info;
  DecisionVector gradient(n);
  info.cost = problem.evaluate(p, gradient);
  if (!finite(info.cost, gradient)) info.status = SolverStatus::kNotFinite;
  return info;
}

}  // namespace veloce
