#pragma once
//! The fast gradient solver of the seed's Algorithm 1: Nesterov's accelerated projected
//! gradient on a box, with a bounded iteration count (docs/controllers.md).
//!
//!   p̃⁺ = Proj(y − ∇J(y) / L),   y⁺ = p̃⁺ + β (p̃⁺ − p̃)
//!
//! β follows Nesterov's sequence t⁺ = (1 + √(1 + 4t²)) / 2, β = (t − 1) / t⁺ by default
//! (no strong-convexity estimate needed), or is a constant in [0, 1). An optional
//! gradient restart (O'Donoghue & Candès, 2015) drops the momentum when it points uphill.
//! When the problem provides a diagonal majorizer D of its Hessian (∇²J ≼ diag(D)), the step
//! is ∇J ./ D instead of ∇J / L: the same method in the D-norm, where the box stays a box, and
//! far better conditioned when the decision's coordinates have different curvatures.
//!
//! When the problem offers its Gauss–Newton model (BoxProblem::gauss_newton, the NMPC problem
//! does) and gauss_newton is on (the default), the solver is a projected Gauss–Newton method
//! whose subproblems are solved by the same fast gradient iteration: each linearization costs
//! one evaluation with sensitivities, the box QP around it is solved by the constant-momentum
//! fast gradient method in the D-metric (box_qp.hpp) to the tolerance, with an a-priori
//! iteration certificate (Richter, Jones, Morari 2012), and the next linearization at the
//! result checks the stopping test on the true problem. The returned point is the evaluated
//! point of least cost, so it is never worse than the (projected) warm start.
//!
//! Where the cost has kinks (saturations in the NMPC prediction), kink_steps (on by default)
//! replaces the halving of a rejected step: first a step just past the first switch of the
//! plain step (BoxProblem::switching_fraction), then the minimizer of the larger of the two
//! one-sided models (two_piece_model.hpp), with a third stopping test on the decrease that
//! two-piece model promises (docs/controllers.md, "Steps across a kink").

#include <string>

#include <veloce/box_solver.hpp>
#include <veloce/clock.hpp>
#include <veloce/parameterization.hpp>
#include <veloce/field_list.hpp>

namespace veloce {

//! How β is chosen.
enum class MomentumRule {
  kNesterov,  //!< β_k = (t_k − 1) / t_{k+1}
  kConstant,  //!< β fixed, FastGradientSettings::beta
};

//! Settings of the fast gradient solver.
struct FastGradientSettings {
  //! Hard cap on gradient evaluations without the Gauss–Newton model (bounds the real-time
  //! cost); with it, max_linearizations and max_qp_iterations are the caps.
  int max_iterations = 20;
  double tolerance = 1e-6;      //!< on max |y − Proj(y − ∇J/L)| in decision units
  MomentumRule momentum = MomentumRule::kNesterov;
  double beta = 0.5;            //!< used with kConstant, in [0, 1)
  double lipschitz_safety = 1.0;  //!< multiplies the problem's L estimate (>= 1 is safe)
  bool restart = true;          //!< gradient restart: drop momentum when ∇J·(x − x_prev) > 0
  bool diagonal_scaling = true;  //!< step ∇J ./ D with the problem's diagonal majorizer when it has one
  bool gauss_newton = true;     //!< use the problem's Gauss–Newton model when it offers one
  int max_linearizations = 4;   //!< cap on Gauss–Newton models (evaluations with sensitivities)
  int max_qp_iterations = 500;  //!< cap on fast gradient iterations per box QP (Gauss–Newton mode)
  //! Gauss–Newton mode, second stopping test: the model's promised decrease is at most this
  //! times |J| (the cost is optimal to its rounding level) [-]
  double cost_tolerance = 1e-13;
  double time_budget_us = 0.0;  //!< solver time per solve [µs]; 0: no budget (status TIME_LIMIT when hit)
  //! Gauss–Newton mode: cap on the exact solves of the box QP's primal active-set phase before
  //! the fast gradient iteration (box_qp.hpp), in [0, 64]; 0: the fast gradient method alone.
  //! On closed-loop states the phase ends at the exact solution within 7 solves where the fast
  //! gradient method took up to 66 iterations (the real-time tail); 10 leaves a margin, and a
  //! QP that needs more still ends within the certificate (docs/controllers.md, "The box QP's
  //! active-set phase"). Where the method alone stops at its first iteration the result is the
  //! same point; elsewhere it is the exact solution, which differs from the method's within its
  //! tolerance, and the closed loop amplifies that through the encoder quantization (Table III's
  //! movement is measured there).
  int active_set_solves = 10;
  //! Gauss–Newton mode: a candidate whose cost rose becomes the model of the far side of a
  //! kink, and the next candidate minimizes the larger of the two models (two_piece_model.hpp)
  //! instead of halving the step (docs/controllers.md, "Steps across a kink").
  bool kink_steps = true;
  //! Third stopping test (kink_steps): the two-piece model promises a decrease of at most this
  //! times |J| [-], in [0, 1)
  double kink_tolerance = 1e-6;

  std::string validation_error() const;
};

//! The spellings of MomentumRule (field_list.hpp).
constexpr std::array<EnumName<MomentumRule>, 2> enum_names(MomentumRule) {
  return {{{"nesterov", MomentumRule::kNesterov}, {"constant", MomentumRule::kConstant}}};
}

//! The field list of FastGradientSettings (field_list.hpp).
template <class S, class V, field_list_for<S, FastGradientSettings> = 0>
void visit_fields(S& s, V&& v) {
  v("max_iterations", s.max_iterations, field_doc("fast gradient iteration cap"));
  v("tolerance", s.tolerance, field_doc("fast gradient tolerance on the projected step [decision units]"));
  v("momentum", s.momentum, field_doc("'nesterov' (default) or 'constant' (uses beta)"));
  v("beta", s.beta, field_doc("constant momentum β in [0, 1) (momentum='constant')"));
  v("lipschitz_safety", s.lipschitz_safety, field_doc("factor on the Lipschitz estimate [-]"));
  v("restart", s.restart, field_doc("gradient restart of the momentum"));
  v("diagonal_scaling", s.diagonal_scaling,
    field_doc("step along the gradient divided by the problem's diagonal majorizer when it has one"));
  v("gauss_newton", s.gauss_newton,
    field_doc("projected Gauss-Newton with fast-gradient box QPs (True) or Algorithm 1 on the cost"));
  v("max_linearizations", s.max_linearizations,
    field_doc("cap on Gauss-Newton models (evaluations with sensitivities) per step"));
  v("max_qp_iterations", s.max_qp_iterations, field_doc("cap on fast gradient iterations per box QP"));
  v("cost_tolerance", s.cost_tolerance, field_doc("second stopping test: model decrease at most this times |J| [-]"));
  v("time_budget_us", s.time_budget_us,
    field_doc("solver time budget per step [us]; 0: none (status TIME_LIMIT when hit)"));
  v("active_set_solves", s.active_set_solves,
    field_doc("cap on the active-set solves per box QP before the fast gradient iteration, 0..64; 0: none"));
  v("kink_steps", s.kink_steps,
    field_doc("after a rejected step, minimize the larger of the two one-sided models (a kink) instead of halving"));
  v("kink_tolerance", s.kink_tolerance,
    field_doc("third stopping test: two-piece model decrease at most this times |J| [-]"));
}

//! Stateless solver; warm starting is the caller's choice of the initial point.
class FastGradientSolver final : public BoxSolver {
 public:
  //! Throws InvalidArgument when the settings are invalid.
  explicit FastGradientSolver(const FastGradientSettings& settings = {});
  //! Settings validated by the owner (error.hpp).
  FastGradientSolver(const FastGradientSettings& settings, Prevalidated);

  const FastGradientSettings& settings() const noexcept { return settings_; }

  //! Replaces the clock of the time budget (default: monotonic_us). Not null.
  void set_clock(MonotonicClock clock) noexcept {
    if (clock != nullptr) clock_ = clock;
  }

  //! Minimizes problem over its box from p (projected first); the solution replaces p.
  SolveInfo solve(BoxProblem& problem, DecisionVector& p) noexcept override;
  const char* name() const noexcept override { return "fast_gradient"; }

 private:
  // The projected Gauss–Newton loop from the first linearization (cost, gradient, hessian at p).
  SolveInfo solve_gauss_newton_from(BoxProblem& problem, DecisionVector& p, const DecisionVector& lower,
                                    const DecisionVector& upper, double cost, DecisionVector& gradient,
                                    DecisionMatrix& hessian, double start_us) noexcept;
  FastGradientSettings settings_;
  MonotonicClock clock_;
};

}  // namespace veloce
