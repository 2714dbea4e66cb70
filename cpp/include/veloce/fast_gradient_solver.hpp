#pragma once
//! The fast gradient solver of the seed's Algorithm 1: Nesterov's accelerated projected
//! gradient on a box, with a bounded iteration count (docs/controllers.md).
//!
//!   p̃⁺ = Proj(y − ∇J(y) / L),   y⁺ = p̃⁺ + β (p̃⁺ − p̃)
//!
//! β follows Nesterov's sequence t⁺ = (1 + √(1 + 4t²)) / 2, β = (t − 1) / t⁺ by default
//! (no strong-convexity estimate needed), or is a constant in [0, 1). An optional
//! gradient restart (O'Donoghue & Candès, 2015) drops the momentum when it points uphill.

#include <string>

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
  //! An upper estimate of the Lipschitz constant of ∇J near p (> 0).
  virtual double lipschitz(const DecisionVector& p) noexcept = 0;
};

//! How β is chosen.
enum class MomentumRule {
  kNesterov,  //!< β_k = (t_k − 1) / t_{k+1}
  kConstant,  //!< β fixed, FastGradientSettings::beta
};

//! Settings of the fast gradient solver.
struct FastGradientSettings {
  int max_iterations = 10;      //!< hard cap: bounds the real-time cost
  double tolerance = 1e-6;      //!< on max |y − Proj(y − ∇J/L)| in decision units
  MomentumRule momentum = MomentumRule::kNesterov;
  double beta = 0.5;            //!< used with kConstant, in [0, 1)
  double lipschitz_safety = 1.0;  //!< multiplies the problem's L estimate (>= 1 is safe)
  bool restart = true;          //!< gradient restart: drop momentum when ∇J·(x − x_prev) > 0

  std::string validation_error() const;
};

//! Outcome of a solve.
enum class SolverStatus {
  kConverged = 0,   //!< tolerance met
  kMaxIterations,   //!< cap reached; the iterate is feasible and no worse than the start
  kNotFinite,       //!< the problem returned a non-finite cost or gradient
};

const char* to_string(SolverStatus status) noexcept;

//! Per-solve information record.
struct FastGradientInfo {
  SolverStatus status = SolverStatus::kMaxIterations;
  int iterations = 0;                   //!< gradient steps taken
  double cost = 0.0;                    //!< J at the returned point
  double projected_gradient_norm = 0;   //!< L max |p − Proj(p − ∇J/L)| at the last step
  double lipschitz = 0.0;               //!< L used
};

//! Stateless solver; warm starting is the caller's choice of the initial point.
class FastGradientSolver {
 public:
  //! Throws InvalidArgument when the settings are invalid.
  explicit FastGradientSolver(const FastGradientSettings& settings = {});

  const FastGradientSettings& settings() const noexcept { return settings_; }

  //! Minimizes problem over its box from p (projected first); the solution replaces p.
  FastGradientInfo solve(BoxProblem& problem, DecisionVector& p) const noexcept;

 private:
  FastGradientSettings settings_;
};

}  // namespace veloce
