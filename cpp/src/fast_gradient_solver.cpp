#include <veloce/fast_gradient_solver.hpp>

#include <cmath>
#include <limits>
#include <sstream>

#include <veloce/clock.hpp>
#include <veloce/error.hpp>
#include <veloce/two_piece_model.hpp>

namespace veloce {

namespace {

void project(DecisionVector& p, const DecisionVector& lower, const DecisionVector& upper) noexcept {
  p = p.cwiseMax(lower).cwiseMin(upper);
}

bool finite(double cost, const DecisionVector& g) noexcept { return std::isfinite(cost) && g.allFinite(); }

}  // namespace

const char* to_string(SolverStatus status) noexcept { return enum_name(status); }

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
  } else if (max_linearizations < 1 || max_linearizations > 1000) {
    msg << "max_linearizations must lie in [1, 1000], got " << max_linearizations;
  } else if (max_qp_iterations < 1 || max_qp_iterations > 1000000) {
    msg << "max_qp_iterations must lie in [1, 1000000], got " << max_qp_iterations;
  } else if (!(std::isfinite(cost_tolerance) && cost_tolerance >= 0.0)) {
    msg << "cost_tolerance must be >= 0 and finite, got " << cost_tolerance;
  } else if (!(std::isfinite(time_budget_us) && time_budget_us >= 0.0)) {
    msg << "time_budget_us must be >= 0 and finite (0: no budget), got " << time_budget_us;
  } else if (active_set_solves < 0 || active_set_solves > 64) {
    msg << "active_set_solves must lie in [0, 64], got " << active_set_solves;
  } else if (!(std::isfinite(kink_tolerance) && kink_tolerance >= 0.0 && kink_tolerance < 1.0)) {
    msg << "kink_tolerance must lie in [0, 1), got " << kink_tolerance;
  }
  return msg.str();
}

FastGradientSolver::FastGradientSolver(const FastGradientSettings& settings)
    : FastGradientSolver((require_valid(settings.validation_error(), "fast gradient solver"), settings),
                         Prevalidated{}) {}

FastGradientSolver::FastGradientSolver(const FastGradientSettings& settings, Prevalidated)
    : settings_(settings), clock_(&monotonic_us) {}

namespace {

// The iteration of Algorithm 1 on vectors of type V: fixed-size Vec4 for the common 4-dimensional
// decision (unrolled, no runtime sizes), DecisionVector otherwise. Problem calls convert.
template <class V>
void iterate(const FastGradientSettings& settings, MonotonicClock clock, BoxProblem& problem, const V& lower,
             const V& upper, const V& step_scale, V& x, SolveInfo& info) noexcept {
  DecisionVector point(problem.dimension()), gradient_out(problem.dimension());
  V y = x, x_previous = x, gradient = x;
  double t = 1.0;
  info.status = SolverStatus::kMaxIterations;
  const bool budget = settings.time_budget_us > 0.0;
  const double start = budget ? clock() : 0.0;
  for (int k = 0; k < settings.max_iterations; ++k) {
    if (budget && k > 0 && clock() - start >= settings.time_budget_us) {
      info.status = SolverStatus::kTimeLimit;
      return;
    }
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

// How far past the linearized first switch a truncated step goes, relative to its length.
constexpr double kSwitchMargin = 1e-3;
// The kink test's neighbourhood: best must lie within this distance [decision units] of
// exactly one switch.
constexpr double kKinkRadius = 1e-3;

// The projected Gauss–Newton loop on fixed-size types V (vector) and M (matrix). best is the
// evaluated point of least cost; every candidate is the box QP's solution around best. A
// candidate whose cost rose becomes the cut: the model of the far side of a kink
// (two_piece_model.hpp), and the next candidate minimizes the larger of the two pieces; without
// a usable cut (kink_steps off, or the far side's model does not lie below best) the step is
// halved towards best.
//
// One linearization per pass of run(): the stopping tests at best (converged_at_best), the
// plain or two-piece candidate (propose), then candidates evaluated until one is accepted
// (search: evaluate, accept, or reject and choose the next: truncated past the first switch,
// two-piece, or halved). Every step is noexcept and works on the members below, fixed-size.
template <class V, class M>
class GaussNewtonLoop {
 public:
  GaussNewtonLoop(const FastGradientSettings& s, MonotonicClock clock, double start, BoxProblem& problem,
                  const V& lower, const V& upper, V& best, double& best_cost, const V& best_g, const M& best_H,
                  SolveInfo& info) noexcept
      : s_(s),
        clock_(clock),
        start_(start),
        problem_(problem),
        lower_(lower),
        upper_(upper),
        best_(best),
        best_cost_(best_cost),
        best_g_(best_g),
        best_H_(best_H),
        info_(info),
        n_(static_cast<int>(best.size())),
        budget_(s.time_budget_us > 0.0),
        point_(n_),
        g_out_(n_),
        H_out_(n_, n_),
        candidate_(best),
        D_(best),
        // The kink steps need the problem's record of its saturations (N_p > 1); without one
        // the problem is treated as smooth, and a rejected step is halved.
        kink_steps_(s.kink_steps && problem.switch_count() > 0),
        piece_{best, best_cost, best_g, best_H},
        cut_{best, 0.0, best_g, best_H} {
    now_ = budget_ ? clock_() : 0.0;
    pass_us_ = now_ - start_;
    info_.linearizations = 1;
    info_.iterations = 0;
    info_.iteration_bound = 0;
  }

  // Inlined into its caller, as the one function it replaces was: a call here cost ~1 % of an
  // N_p = 1 step's instructions.
  [[gnu::always_inline]] inline void run() noexcept {
    for (;;) {
      if (converged_at_best()) return;
      // At the cap the model's tests below still run (they need no evaluation).
      const bool at_cap = info_.linearizations >= s_.max_linearizations;
      if (out_of_time()) {
        info_.status = at_cap ? SolverStatus::kMaxIterations : SolverStatus::kTimeLimit;
        return;
      }
      if (propose()) return;
      if (at_cap) {
        info_.status = SolverStatus::kMaxIterations;
        return;
      }
      // Where a plain step switches its first saturation (linearized at best): if the step is
      // rejected, the next candidate goes just past that switch (reject()).
      truncated_ = false;
      first_switch_ = 1.0;
      if (kink_steps_ && !kink_candidate_) {
        point_ = candidate_ - best_;
        first_switch_ = problem_.switching_fraction(point_);
      }
      if (!search()) return;
    }
  }

 private:
  // A candidate's linearization.
  struct Evaluation {
    bool ok;   // finite, in the model's domain
    double c;  // its cost
    V g;       // its gradient (best's when not ok)
    M H;       // its Gauss–Newton Hessian (best's when not ok)
  };

  // A budget is "reached" when it is spent or the next linearization would overrun it.
  bool out_of_time() const noexcept {
    return budget_ && (now_ - start_ >= s_.time_budget_us || now_ - start_ + pass_us_ > s_.time_budget_us);
  }

  // Before another linearization: stop at the cap or at the budget, with the status saying which.
  bool must_stop() noexcept {
    if (info_.linearizations >= s_.max_linearizations) {
      info_.status = SolverStatus::kMaxIterations;
      return true;
    }
    if (out_of_time()) {
      info_.status = SolverStatus::kTimeLimit;
      return true;
    }
    return false;
  }

  void add_qp(const BoxQpResult& qp) noexcept {
    info_.iterations += qp.iterations;
    info_.iteration_bound = (qp.bound < 0 || info_.iteration_bound < 0) ? -1 : info_.iteration_bound + qp.bound;
  }

  // The cut counts only while it lies below best (the far side's model extended back across
  // the kink is below the cost there); otherwise it models no kink at best and is dropped.
  bool cut_usable() const noexcept {
    return have_cut_ && cut_.at(best_) <= best_cost_ + s_.kink_tolerance * std::abs(best_cost_);
  }

  // The two-piece step from best: the box QP of θ* a + (1 − θ*) b around best. Returns the
  // decrease the two-piece model promises (NaN when it could not be formed).
  double two_piece_candidate() noexcept {
    const TwoPieceStep<V, M> tp = two_piece_step(piece_, cut_, best_);
    if (!tp.ok) return std::numeric_limits<double>::quiet_NaN();
    kink_candidate_ = true;
    const BoxQpResult qp = solve_box_qp(tp.hessian, tp.gradient, lower_, upper_, best_, s_.tolerance,
                                        s_.max_qp_iterations, candidate_, D_, s_.active_set_solves);
    add_qp(qp);
    const double promised = best_cost_ - std::max(piece_.at(candidate_), cut_.at(candidate_));
    // Above best (the box cut the combined step): no two-piece step.
    if (promised < -s_.kink_tolerance * std::abs(best_cost_)) {
      kink_candidate_ = false;
      return std::numeric_limits<double>::quiet_NaN();
    }
    return promised;
  }

  // The kink test may declare convergence when the cut is adjacent and best lies near exactly
  // one switch (the kink; at a corner of several the two pieces do not describe the cost).
  // The problem's switches are those of its last linearization, best's in the outer loop.
  bool kink_claim(double promised) const noexcept {
    return cut_adjacent_ && promised <= s_.kink_tolerance * std::abs(best_cost_) &&
           problem_.switches_within(kKinkRadius) == 1;
  }

  void converge_at_kink() noexcept {
    info_.status = SolverStatus::kConverged;
    info_.kink = true;
  }

  // The stopping test on the true problem at best, in the metric of its model.
  bool converged_at_best() noexcept {
    D_ = best_H_.cwiseAbs().rowwise().sum();
    D_ = D_.cwiseMax(1e-300 + 1e-15 * D_.maxCoeff());
    const V move = (best_ - best_g_.cwiseQuotient(D_)).cwiseMax(lower_).cwiseMin(upper_) - best_;
    info_.projected_gradient_norm = move.cwiseProduct(D_).cwiseAbs().maxCoeff();
    if (move.cwiseAbs().maxCoeff() <= s_.tolerance) {
      info_.status = SolverStatus::kConverged;
      return true;
    }
    return false;
  }

  // The candidate of this linearization: the box QP's step of best's model, or the two-piece
  // step where that crosses the kink again. True when a stopping test of the models ends the
  // loop (converged).
  bool propose() noexcept {
    // Optionally active-set solves first (box_qp.hpp): on a 4- or 8-dimensional box they
    // find the active bounds of most steps, and the fast gradient iteration takes the rest.
    const BoxQpResult qp = solve_box_qp(best_H_, best_g_, lower_, upper_, best_, s_.tolerance, s_.max_qp_iterations,
                                        candidate_, D_, s_.active_set_solves);
    add_qp(qp);
    // The second stopping test: the model promises no decrease above the cost's rounding
    // level, so best is optimal to machine precision (the first test can fail there on
    // gradient noise in a flat coordinate).
    const V d = candidate_ - best_;
    const double promised = -(best_g_.dot(d) + 0.5 * d.dot(best_H_ * d));
    if (promised <= s_.cost_tolerance * std::abs(best_cost_)) {
      info_.status = SolverStatus::kConverged;
      return true;
    }
    // A step into the region where the far side's model lies above best's crosses the kink
    // again: take the two-piece step instead. The third stopping test: the two-piece model
    // promises at most kink_tolerance × |J| (best is stationary at the kink).
    kink_candidate_ = false;
    if (kink_steps_ && cut_usable() && cut_.at(candidate_) > piece_.at(candidate_)) {
      const double kink_promised = two_piece_candidate();
      if (kink_claim(kink_promised)) {
        converge_at_kink();
        return true;
      }
      if (std::isnan(kink_promised)) {
        candidate_ = best_ + d;
        kink_candidate_ = false;
      }
    }
    return false;
  }

  // Linearizes the problem at the candidate.
  Evaluation evaluate() noexcept {
    point_ = candidate_;
    Evaluation e{false, 0.0, best_g_, best_H_};
    const double before = now_;
    e.ok = problem_.gauss_newton(point_, e.c, g_out_, H_out_);
    // The finiteness checks on the fixed-size copies: on the runtime-sized DecisionVector
    // and DecisionMatrix they were loops, ~15 % of the solver's own instructions.
    if (e.ok) {
      e.g = g_out_;
      e.H = H_out_;
      e.ok = std::isfinite(e.c) && e.g.allFinite() && e.H.allFinite();
    }
    ++info_.linearizations;
    if (budget_) {
      now_ = clock_();
      pass_us_ = now_ - before;
    }
    return e;
  }

  // The candidate becomes best, and the models follow.
  void accept(const Evaluation& e) noexcept {
    const double previous_cost = best_cost_;
    best_ = candidate_;
    best_cost_ = e.c;
    best_g_ = e.g;
    best_H_ = e.H;
    if (truncated_) {
      // Across the first switch: the old model is the adjacent piece's.
      cut_ = piece_;
      have_cut_ = true;
      cut_adjacent_ = true;
    } else if (kink_candidate_) {
      const double modelled = std::max(piece_.at(best_), cut_.at(best_));
      if (previous_cost - e.c > 2.0 * (previous_cost - modelled)) {
        // The cost fell more than twice as far as the two-piece model said: it models no
        // kink here (a stale cut), and best's own model takes over.
        have_cut_ = false;
        cut_adjacent_ = false;
      } else if ((piece_.gradient(best_) - best_g_).squaredNorm() > (cut_.gradient(best_) - best_g_).squaredNorm()) {
        // A two-piece step lands on the kink: the new best's model is that of one side, so
        // the cut is whichever of the two old pieces models the other side, the one whose
        // gradient at best differs more from best's.
        cut_ = piece_;
      }
    }
    piece_ = QuadraticPiece<V, M>{best_, best_cost_, best_g_, best_H_};
  }

  // The model overpromised (a saturation switched, or the prediction left the domain): the
  // next candidate, or false when the loop must stop (the status says why).
  bool reject(const Evaluation& e) noexcept {
    double kink_promised = std::numeric_limits<double>::quiet_NaN();
    const bool rejected_kink_candidate = kink_candidate_;
    const bool rejected_plain = !kink_candidate_ && !truncated_ && first_switch_ < 1.0;
    const double past = std::min(1.0, first_switch_ * (1.0 + kSwitchMargin) + 1e-9);
    first_switch_ = 1.0;  // the switch was that of the plain step: halvings do not truncate
    kink_candidate_ = false;
    if (kink_steps_ && rejected_plain && past < 0.5 && e.ok) {
      // A plain step that switched saturations: the next candidate goes just past the first
      // switch, where the point is modelled by the adjacent piece, which either is better
      // (and becomes best, the old model the cut) or becomes the cut. (From halfway on,
      // halving does as well.)
      if (must_stop()) return false;
      candidate_ = best_ + past * (candidate_ - best_);
      truncated_ = true;
      return true;
    }
    if (kink_steps_ && e.ok) {
      // A rejected two-piece step keeps the adjacency of the cut it used; a plain one that
      // switched nothing models no kink.
      cut_adjacent_ = truncated_ || (rejected_kink_candidate && cut_adjacent_);
      cut_ = QuadraticPiece<V, M>{candidate_, e.c, e.g, e.H};
      have_cut_ = true;
      // One two-piece step per rejected step: when it fails too, halving takes over (it always
      // ends in a decrease, the model being exact to first order at best).
      if (!rejected_kink_candidate && cut_usable()) kink_promised = two_piece_candidate();
      // The kink test here sees the switches of the rejected point: it may run when that
      // point lies well inside best's neighbourhood.
      if (cut_adjacent_ && (cut_.x0 - best_).cwiseAbs().maxCoeff() <= 0.5 * kKinkRadius && kink_claim(kink_promised)) {
        converge_at_kink();
        return false;
      }
    }
    if (must_stop()) return false;
    truncated_ = false;
    // Without a two-piece step: halve the step towards best.
    if (std::isnan(kink_promised)) candidate_ = best_ + 0.5 * (candidate_ - best_);
    return true;
  }

  // Candidates until one is accepted (true) or the loop must stop (false).
  bool search() noexcept {
    for (;;) {
      const Evaluation e = evaluate();
      if (e.ok && e.c <= best_cost_) {
        accept(e);
        return true;
      }
      if (!reject(e)) return false;
    }
  }

  const FastGradientSettings& s_;
  MonotonicClock clock_;
  double start_;
  BoxProblem& problem_;
  const V& lower_;
  const V& upper_;
  V& best_;
  double& best_cost_;
  V best_g_;
  M best_H_;
  SolveInfo& info_;
  int n_;
  bool budget_;
  double now_ = 0.0;
  double pass_us_ = 0.0;  // duration of the last linearization
  DecisionVector point_, g_out_;
  DecisionMatrix H_out_;
  V candidate_, D_;
  bool kink_steps_;
  QuadraticPiece<V, M> piece_;  // best's model
  QuadraticPiece<V, M> cut_;    // the far side's model
  bool have_cut_ = false;
  // The cut models the piece adjacent to best's across one switch (it was evaluated just
  // across the first switch of a step, or is a model of that piece): only then may the kink
  // test declare convergence.
  bool cut_adjacent_ = false;
  bool truncated_ = false;       // the candidate is a step truncated just past its first switch
  bool kink_candidate_ = false;  // the candidate is a two-piece step
  double first_switch_ = 1.0;    // the fraction of the plain step at its first switch
};

template <class V, class M>
void gauss_newton_loop(const FastGradientSettings& s, MonotonicClock clock, double start, BoxProblem& problem,
                       const V& lower, const V& upper, V& best, double& best_cost, const V& best_g, const M& best_H,
                       SolveInfo& info) noexcept {
  GaussNewtonLoop<V, M>(s, clock, start, problem, lower, upper, best, best_cost, best_g, best_H, info).run();
}

}  // namespace

SolveInfo FastGradientSolver::solve_gauss_newton_from(BoxProblem& problem, DecisionVector& p,
                                                      const DecisionVector& lower, const DecisionVector& upper,
                                                      double cost, DecisionVector& gradient, DecisionMatrix& hessian,
                                                      double start_us) noexcept {
  SolveInfo info;
  info.cost = cost;
  info.linearizations = 1;
  const int n = static_cast<int>(p.size());
  if (n == 4) {
    const Vec4 g4 = gradient;
    const Mat4 H4 = hessian;  // the checks on fixed sizes (see gauss_newton_loop)
    if (!std::isfinite(cost) || !g4.allFinite() || !H4.allFinite()) {
      info.status = SolverStatus::kNotFinite;
      return info;
    }
    Vec4 best = p;
    gauss_newton_loop<Vec4, Mat4>(settings_, clock_, start_us, problem, Vec4(lower), Vec4(upper), best, info.cost,
                                  g4, H4, info);
    p = best;
  } else {
    if (!finite(cost, gradient) || !hessian.allFinite()) {
      info.status = SolverStatus::kNotFinite;
      return info;
    }
    DecisionVector best = p;
    gauss_newton_loop<DecisionVector, DecisionMatrix>(settings_, clock_, start_us, problem, lower, upper, best,
                                                      info.cost, gradient, hessian, info);
    p = best;
  }
  info.lipschitz = 1.0;  // the D-metric: L ≤ 1 (box_qp.hpp)
  return info;
}

SolveInfo FastGradientSolver::solve(BoxProblem& problem, DecisionVector& p) noexcept {
  SolveInfo info;
  const int n = problem.dimension();
  DecisionVector lower(n), upper(n);
  problem.bounds(lower, upper);
  project(p, lower, upper);
  if (settings_.gauss_newton) {
    const double start = settings_.time_budget_us > 0.0 ? clock_() : 0.0;
    DecisionMatrix H(n, n);
    double c = 0.0;
    DecisionVector g(n);
    // Probe whether the problem has the model; the evaluation is the first linearization.
    if (problem.gauss_newton(p, c, g, H)) return solve_gauss_newton_from(problem, p, lower, upper, c, g, H, start);
  }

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
    iterate<Vec4>(settings_, clock_, problem, lower, upper, step_scale, x, info);
    p = x;
  } else {
    iterate<DecisionVector>(settings_, clock_, problem, lower, upper, step_scale, p, info);
  }
  if (info.status == SolverStatus::kNotFinite) return info;
  DecisionVector gradient(n);
  info.cost = problem.evaluate(p, gradient);
  if (!finite(info.cost, gradient)) info.status = SolverStatus::kNotFinite;
  return info;
}

}  // namespace veloce
