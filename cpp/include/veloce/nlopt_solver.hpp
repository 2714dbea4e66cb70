#pragma once
//! NLopt (Debian's libnlopt-cxx, 2.7) as a solver of the NMPC problems: the paper's
//! general-purpose alternative to the fast gradient solver (docs/controllers.md, docs/nlopt.md).
//!
//! NloptOptimizer drives one nlopt::opt on raw arrays (any dimension, optional inequality
//! constraints); NloptBoxSolver is the BoxSolver built on it, so that the parameterized NMPC
//! runs with NLopt exactly as with the fast gradient solver. nlopt.hpp stays out of this header.
//!
//! Outcomes map to SolverStatus: SUCCESS/STOPVAL/FTOL/XTOL_REACHED → kConverged,
//! MAXEVAL_REACHED → kMaxIterations, MAXTIME_REACHED → kTimeLimit, a non-finite cost or
//! gradient (the solve is stopped) → kNotFinite, ROUNDOFF_LIMITED, FAILURE, INVALID_ARGS,
//! OUT_OF_MEMORY and any exception → kFailure. No exception leaves minimize() or solve().
//! Whatever the outcome, the point returned is the lowest-cost feasible point NLopt evaluated
//! (or the projected warm start when it evaluated none).
//!
//! Allocation: the nlopt::opt objects and buffers are created at construction (or at the first
//! solve of a new dimension); NLopt itself allocates its work arrays inside every optimize call,
//! so, unlike the fast gradient solver, these solvers are not allocation-free.

#include <memory>
#include <string>
#include <vector>

#include <veloce/box_solver.hpp>
#include <veloce/parameterization.hpp>
#include <veloce/field_list.hpp>

namespace veloce {

//! Settings of an NLopt solve. Tolerances apply to the decision in its own (normalized) units and
//! to the cost NLopt sees (the scaled cost, see scale_cost); 0 switches a criterion off.
struct NloptSettings {
  std::string algorithm = "LD_SLSQP";  //!< see nlopt_algorithm_names()
  double xtol_rel = 1e-6;   //!< relative change of the decision [-]
  double xtol_abs = 1e-7;   //!< absolute change of the decision [decision units]
  double ftol_rel = 1e-12;  //!< relative change of the cost [-]
  double ftol_abs = 0.0;    //!< absolute change of the scaled cost
  int maxeval = 5000;       //!< cost evaluations per solve; 0: no cap
  double maxtime = 0.0;     //!< wall-time budget per solve [s]; 0: none
  double initial_step = 0.0;  //!< first step of derivative-free algorithms [decision units]; 0: NLopt's default
  double constraint_tolerance = 1e-9;  //!< on inequality constraints c(x) <= 0 [decision units]
  //! Minimize J / L with L the problem's curvature estimate at the warm start (BoxProblem::lipschitz),
  //! so that quasi-Newton starts (identity Hessian) and absolute tolerances see a unit-curvature cost.
  bool scale_cost = true;

  //! Empty when valid, otherwise a message naming the field; an unknown algorithm lists the valid ones.
  std::string validation_error() const;
};

std::string nlopt_algorithm_list();  // below: the valid algorithm names, for messages

//! The field list of NloptSettings (field_list.hpp).
template <class S, class V, field_list_for<S, NloptSettings> = 0>
void visit_fields(S& s, V&& v) {
  v("algorithm", s.algorithm,
    field_doc("NLopt algorithm, e.g. 'LD_SLSQP', 'LD_MMA', 'LD_LBFGS', 'LN_COBYLA', 'LN_BOBYQA'")
        .valid_values(&nlopt_algorithm_list));
  v("xtol_rel", s.xtol_rel, field_doc("relative tolerance on the decision (0: off) [-]"));
  v("xtol_abs", s.xtol_abs, field_doc("absolute tolerance on the decision, in its normalized units (0: off)"));
  v("ftol_rel", s.ftol_rel, field_doc("relative tolerance on the cost (0: off) [-]"));
  v("ftol_abs", s.ftol_abs, field_doc("absolute tolerance on the scaled cost (0: off)"));
  v("maxeval", s.maxeval, field_doc("cost evaluations per solve (0: no cap)"));
  v("maxtime", s.maxtime, field_doc("wall-time budget per solve [s] (0: none)"));
  v("initial_step", s.initial_step, field_doc("first step of derivative-free algorithms (0: NLopt's default)"));
  v("constraint_tolerance", s.constraint_tolerance, field_doc("tolerance on inequality (rate) constraints"));
  v("scale_cost", s.scale_cost, field_doc("minimize J / L (unit curvature) instead of J"));
}

//! The algorithms offered, e.g. "LD_SLSQP", "LD_MMA", "LD_LBFGS", "LN_COBYLA", "LN_BOBYQA".
const std::vector<std::string>& nlopt_algorithm_names();
//! The names joined by ", " (for messages).
std::string nlopt_algorithm_list();
//! True for a known name.
bool nlopt_algorithm_known(const std::string& name) noexcept;
//! True when the algorithm uses the gradient (the LD_ family).
bool nlopt_algorithm_uses_gradient(const std::string& name) noexcept;
//! True when the algorithm accepts inequality constraints (LD_SLSQP, LD_MMA, LD_CCSAQ, LN_COBYLA).
bool nlopt_algorithm_supports_constraints(const std::string& name) noexcept;

//! A cost on raw arrays of a fixed dimension n, with optional inequality constraints c(x) <= 0.
class NloptObjective {
 public:
  virtual ~NloptObjective() = default;
  //! J(x); writes ∇J(x) into gradient (n entries) unless it is null. Non-finite: the evaluation failed.
  virtual double evaluate(const double* x, double* gradient) noexcept = 0;
  //! c(x) (m entries, m fixed at NloptOptimizer construction) and, unless null, the m×n Jacobian
  //! row-major. The default has no constraints.
  virtual void constraints(const double* x, double* c, double* jacobian) noexcept {
    (void)x;
    (void)c;
    (void)jacobian;
  }
};

//! Outcome of one NloptOptimizer::minimize.
struct NloptResult {
  SolverStatus status = SolverStatus::kFailure;
  int evaluations = 0;        //!< cost evaluations
  double cost = 0.0;          //!< J at the returned point (unscaled); NaN when none was finite
  double projected_gradient_norm = 0.0;  //!< L max |x − Proj(x − ∇J/L)|, L = 1/scale (gradient algorithms)
  int nlopt_code = 0;         //!< NLopt's nlopt_result (negative: failure), for diagnostics
  double max_violation = 0.0; //!< max(0, max_i c_i) at the returned point
};

//! NloptResult's field list (field_list.hpp).
template <class S, class V, result_list_for<S, NloptResult> = 0>
void visit_fields(S& s, V&& v) {
  v("status", s.status, field_doc("the solve's SolverStatus"));
  v("evaluations", s.evaluations, field_doc("cost evaluations"));
  v("cost", s.cost, field_doc("J at the returned point (unscaled); NaN when none was finite"));
  v("projected_gradient_norm", s.projected_gradient_norm, field_doc("L max |x - Proj(x - grad J/L)|, L = 1/scale"));
  v("nlopt_code", s.nlopt_code, field_doc("NLopt's nlopt_result (negative: failure)"));
  v("max_violation", s.max_violation, field_doc("max(0, max_i c_i) at the returned point"));
}

//! One NLopt algorithm on a fixed dimension; the nlopt::opt is created once, at construction.
class NloptOptimizer {
 public:
  //! Throws InvalidArgument for invalid settings, a dimension outside [1, 100000], constraints the
  //! algorithm does not support, or when NLopt rejects the setup.
  NloptOptimizer(const NloptSettings& settings, int dimension, int inequality_constraints = 0);
  //! Settings validated by the owner (error.hpp); the dimension is still checked.
  NloptOptimizer(const NloptSettings& settings, int dimension, int inequality_constraints, Prevalidated);
  ~NloptOptimizer();
  NloptOptimizer(NloptOptimizer&&) noexcept;
  NloptOptimizer& operator=(NloptOptimizer&&) noexcept;
  NloptOptimizer(const NloptOptimizer&) = delete;
  NloptOptimizer& operator=(const NloptOptimizer&) = delete;

  //! Minimizes cost_scale × J over the box [lower, upper] (and c(x) <= 0) from x, which is
  //! projected onto the box first and replaced by the solution. cost_scale <= 0 or non-finite
  //! means 1. noexcept: every NLopt error becomes a status.
  NloptResult minimize(NloptObjective& objective, double* x, const double* lower, const double* upper,
                       double cost_scale = 1.0) noexcept;

  int dimension() const noexcept;
  int constraint_count() const noexcept;
  const NloptSettings& settings() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

//! The BoxSolver on NLopt. Derivative-free algorithms evaluate the cost alone where the problem
//! offers it (BoxProblem::cost), the gradient-based ones call evaluate().
class NloptBoxSolver final : public BoxSolver {
 public:
  //! Throws InvalidArgument for invalid settings; dimension > 0 creates the NLopt object now.
  explicit NloptBoxSolver(const NloptSettings& settings = {}, int dimension = 0);
  //! Settings validated by the owner (error.hpp).
  NloptBoxSolver(const NloptSettings& settings, int dimension, Prevalidated);
  ~NloptBoxSolver() override;
  NloptBoxSolver(NloptBoxSolver&&) noexcept;
  NloptBoxSolver& operator=(NloptBoxSolver&&) noexcept;

  //! Creates the NLopt object for a dimension (throws InvalidArgument); solve() does it itself,
  //! inside the step, when it meets a dimension it was not prepared for.
  void prepare(int dimension);

  //! Minimizes problem over its box from p; the solution replaces p. iterations = evaluations.
  SolveInfo solve(BoxProblem& problem, DecisionVector& p) noexcept override;
  const char* name() const noexcept override { return settings_.algorithm.c_str(); }
  const NloptSettings& settings() const noexcept { return settings_; }
  //! NLopt's code of the last solve (diagnostics).
  int last_nlopt_code() const noexcept { return last_code_; }

 private:
  NloptSettings settings_;
  std::unique_ptr<NloptOptimizer> optimizer_;
  bool uses_gradient_ = true;
  int last_code_ = 0;
};

}  // namespace veloce
