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

#include <string>

#include <veloce/box_solver.hpp>
#include <veloce/parameterization.hpp>

namespace veloce {

//! How β is chosen.
enum class MomentumRule {
  kNesterov,  //!< β_k = (t_k − 1) / t_{k+1}
  kConstant,  //!< β fixed, FastGradientSettings::beta
};

//! Settings of the fast gradient solver.
struct FastGradientSettings {
  int max_iterations = 20;      //!< hard cap: bounds the real-time cost
  double tolerance = 1e-6;      //!< on max |y − Proj(y − ∇J/L)| in decision units
  MomentumRule momentum = MomentumRule::kNesterov;
  double beta = 0.5;            //!< used with kConstant, in [0, 1)
  double lipschitz_safety = 1.0;  //!< multiplies the problem's L estimate (>= 1 is safe)
  bool restart = true;          //!< gradient restart: drop momentum when ∇J·(x − x_prev) > 0
  bool diagonal_scaling = true;  //!< step ∇J ./ D with the problem's diagonal majorizer when it has one

  std::string validation_error() const;
};

//! Stateless solver; warm starting is the caller's choice of the initial point.
class FastGradientSolver final : public BoxSolver {
 public:
  //! Throws InvalidArgument when the settings are invalid.
  explicit FastGradientSolver(const FastGradientSettings& settings = {});

  const FastGradientSettings& settings() const noexcept { return settings_; }

  //! Minimizes problem over its box from p (projected first); the solution replaces p.
  SolveInfo solve(BoxProblem& problem, DecisionVector& p) noexcept override;
  const char* name() const noexcept override { return "fast_gradient"; }

 private:
  FastGradientSettings settings_;
};

}  // namespace veloce
