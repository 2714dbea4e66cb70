#pragma once
//! Box-constrained problems on the decision vector and the solvers that minimize them: the
//! fast gradient solver (the paper's) and the NLopt backends share this interface, so the
//! same parameterized NMPC runs with either.

#include <array>

#include <veloce/box_qp.hpp>
#include <veloce/field_list.hpp>
#include <veloce/parameterization.hpp>

namespace veloce {

//! A smooth cost on a box inside [−1, 1]^n, with its gradient and a Lipschitz estimate.
class BoxProblem {
 public:
  virtual ~BoxProblem() = default;
  virtual int dimension() const noexcept = 0;
  //! The box; the default is [−1, 1]^n. lower <= upper holds componentwise.
  virtual void bounds(DecisionVector& lower, DecisionVector& upper) const noexcept {
    lower = DecisionVector::Constant(dimension(), -1.0);
    upper = DecisionVector::Constant(dimension(), 1.0);
  }
  //! Cost at p; writes ∇J(p) into gradient. A non-finite result means the prediction failed.
  virtual double evaluate(const DecisionVector& p, DecisionVector& gradient) noexcept = 0;
  //! The cost alone, for derivative-free solvers; by default evaluate() with the gradient
  //! discarded (override where the cost is cheaper alone).
  virtual double cost(const DecisionVector& p) noexcept {
    DecisionVector gradient(dimension());
    return evaluate(p, gradient);
  }
  //! An upper estimate of the Lipschitz constant of ∇J near p (> 0).
  virtual double lipschitz(const DecisionVector& p) noexcept = 0;
  //! Optionally a diagonal majorizer D of the Hessian near p (∇²J ≼ diag(D), D > 0), for a
  //! diagonally scaled gradient step. false: not available, use lipschitz().
  virtual bool curvature_diagonal(const DecisionVector& p, DecisionVector& D) noexcept {
    (void)p;
    (void)D;
    return false;
  }
  //! Optionally the Gauss–Newton model at p: the cost, its gradient and a positive
  //! semi-definite Hessian approximation H (for a least-squares cost, 2 JᵀWJ plus the exact
  //! Hessian of any quadratic terms). Solvers that use it minimize the model
  //! J(p) + ∇J(p)ᵀd + ½ dᵀHd on the box and re-linearize. false: not available.
  virtual bool gauss_newton(const DecisionVector& p, double& cost, DecisionVector& gradient,
                            DecisionMatrix& hessian) noexcept {
    (void)p;
    (void)cost;
    (void)gradient;
    (void)hessian;
    return false;
  }
  //! Optionally, for a cost with saturations (kinks where a saturated quantity reaches its
  //! limit): the largest t ∈ [0, 1] such that, linearized at the point of the last
  //! gauss_newton() call, no saturation switches along p + t·step. 1: none switches (the
  //! default, for smooth problems).
  virtual double switching_fraction(const DecisionVector& step) const noexcept {
    (void)step;
    return 1.0;
  }
  //! With switching_fraction: how many saturated quantities lie within radius (decision units,
  //! Euclidean, linearized at the point of the last gauss_newton() call) of their switch. 0 by
  //! default (no saturations).
  virtual int switches_within(double radius) const noexcept {
    (void)radius;
    return 0;
  }
  //! How many saturated quantities the last gauss_newton() call recorded; 0 (the default): the
  //! problem records none, and solvers treat it as smooth.
  virtual int switch_count() const noexcept { return 0; }
};

//! Outcome of a solve.
enum class SolverStatus {
  kConverged = 0,   //!< tolerance met
  kMaxIterations,   //!< iteration or evaluation cap reached; the iterate is feasible
  kTimeLimit,       //!< time budget reached; the iterate is feasible
  kNotFinite,       //!< the problem returned a non-finite cost or gradient
  kFailure,         //!< the solver itself failed (e.g. an NLopt error or roundoff)
};

//! The one spelling of each SolverStatus (to_string, result dicts and reports).
constexpr std::array<EnumName<SolverStatus>, 5> enum_names(SolverStatus) {
  return {{{"converged", SolverStatus::kConverged},
           {"max_iterations", SolverStatus::kMaxIterations},
           {"time_limit", SolverStatus::kTimeLimit},
           {"not_finite", SolverStatus::kNotFinite},
           {"failure", SolverStatus::kFailure}}};
}

//! enum_name(status): "converged", "max_iterations", ...
const char* to_string(SolverStatus status) noexcept;

//! Per-solve information record.
struct SolveInfo {
  SolverStatus status = SolverStatus::kMaxIterations;
  int iterations = 0;                   //!< gradient steps taken
  double cost = 0.0;                    //!< J at the returned point
  double projected_gradient_norm = 0;   //!< L max |p − Proj(p − ∇J/L)| at the last step
  double lipschitz = 0.0;               //!< L used (gradient methods), else 0
  int iteration_bound = -1;             //!< a-priori bound on iterations (−1: no certificate)
  int linearizations = 0;               //!< Gauss–Newton models formed (problem evaluations with H)
  bool kink = false;                    //!< converged by the two-piece (kink) test (fast_gradient_solver.hpp)
};

//! SolveInfo's field list (field_list.hpp).
template <class S, class V, result_list_for<S, SolveInfo> = 0>
void visit_fields(S& s, V&& v) {
  v("status", s.status, field_doc("the solve's SolverStatus"));
  v("iterations", s.iterations, field_doc("gradient steps taken"));
  v("cost", s.cost, field_doc("J at the returned point"));
  v("projected_gradient_norm", s.projected_gradient_norm, field_doc("L max |p - Proj(p - grad J/L)| at the last step"));
  v("lipschitz", s.lipschitz, field_doc("L used (gradient methods), else 0"));
  v("iteration_bound", s.iteration_bound, field_doc("a-priori bound on iterations (-1: no certificate)"));
  v("linearizations", s.linearizations, field_doc("Gauss-Newton models formed"));
  v("kink", s.kink, field_doc("converged by the two-piece (kink) test"));
}

//! A solver of BoxProblems. solve() is on the real-time path of the controllers that use it:
//! noexcept and bounded; whether it allocates is the implementation's promise (the fast
//! gradient solver does not).
class BoxSolver {
 public:
  virtual ~BoxSolver() = default;
  //! Minimizes problem over its box from p (a warm start); the solution replaces p.
  virtual SolveInfo solve(BoxProblem& problem, DecisionVector& p) noexcept = 0;
  //! A short identifier, e.g. "fast_gradient", "LD_SLSQP".
  virtual const char* name() const noexcept = 0;
};

}  // namespace veloce
