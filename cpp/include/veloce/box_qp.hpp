#pragma once
//! The fast gradient method on a strongly convex quadratic over a box, with its a-priori
//! iteration certificate (docs/controllers.md, "The certificate"):
//!
//!   minimize m(x) = gᵀ(x − p) + ½ (x − p)ᵀ H (x − p)   subject to  l ≤ x ≤ u,
//!
//! in the metric of the diagonal majorizer D = row sums of |H| (H ≼ diag(D), so in the scaled
//! variable z = D^{1/2} x the Lipschitz constant is L ≤ 1 and the box stays a box), with the
//! constant momentum β = (1 − √μ)/(1 + √μ) of Nesterov's scheme for strongly convex problems,
//! μ a lower bound on λ_min(D^{−1/2} H D^{−1/2}). This is the setting of Richter, Jones and
//! Morari (IEEE TAC 57(6), 2012): the number of iterations to reach the stopping test is
//! bounded a priori by μ, the box, the tolerance and the first gradient step.
//!
//! Everything is fixed-size (V = Vec4, or DecisionVector with its fixed capacity): no heap.

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

#include <veloce/parameterization.hpp>

namespace veloce {

//! Square matrices on the decision space, fixed capacity (no heap).
using DecisionMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxDecision, kMaxDecision>;

//! Outcome of one box QP solve.
struct BoxQpResult {
  int iterations = 0;      //!< fast gradient iterations, the first projected step included
  int bound = -1;          //!< the certificate: iterations ≤ bound (−1: none, μ = 0)
  bool converged = false;  //!< the stopping test was met within the iteration cap
  double mu = 0.0;         //!< the lower bound on λ_min of the scaled Hessian used [-]
};

//! Upper bound on λ_max of a symmetric matrix: min of Gershgorin and Frobenius, both valid.
template <class M>
double symmetric_lambda_max_bound(const M& A) noexcept {
  return std::min(A.cwiseAbs().rowwise().sum().maxCoeff(), A.norm());
}

//! The scaled Hessian S = D^{−1/2} H D^{−1/2} = LLᵀ and the inverse factor L⁻¹ (lower
//! triangular). false when the factorization fails (H not definite). Plain loops on the
//! fixed capacity: this runs once per box QP, on the real-time path.
template <class M, class V>
bool scaled_inverse_factor(const M& H, const V& s, M& Li) noexcept {
  const int n = static_cast<int>(H.rows());
  M L = M::Zero(n, n);
  for (int j = 0; j < n; ++j) {
    double d = H(j, j) * s[j] * s[j];
    for (int k = 0; k < j; ++k) d -= L(j, k) * L(j, k);
    if (!(d > 0.0)) return false;
    L(j, j) = std::sqrt(d);
    for (int i = j + 1; i < n; ++i) {
      double v = H(i, j) * s[i] * s[j];
      for (int k = 0; k < j; ++k) v -= L(i, k) * L(j, k);
      L(i, j) = v / L(j, j);
    }
  }
  Li = M::Zero(n, n);
  for (int j = 0; j < n; ++j) {
    Li(j, j) = 1.0 / L(j, j);
    for (int i = j + 1; i < n; ++i) {
      double v = 0.0;
      for (int k = j; k < i; ++k) v -= L(i, k) * Li(k, j);
      Li(i, j) = v / L(i, i);
    }
  }
  return true;
}

//! Lower bound on λ_min(S) from L⁻¹: 1 / min(Gershgorin, Frobenius) of S⁻¹ = L⁻ᵀL⁻¹, both upper
//! bounds on λ_max(S⁻¹).
template <class M>
double mu_lower_bound_from_inverse_factor(const M& Li) noexcept {
  const int n = static_cast<int>(Li.rows());
  double frobenius2 = 0.0, gershgorin = 0.0;
  for (int i = 0; i < n; ++i) {
    double row = 0.0;
    for (int j = 0; j < n; ++j) {
      double v = 0.0;  // (L⁻ᵀ L⁻¹)_ij = Σ_{k ≥ max(i,j)} Li(k,i) Li(k,j)
      for (int k = std::max(i, j); k < n; ++k) v += Li(k, i) * Li(k, j);
      frobenius2 += v * v;
      row += std::abs(v);
    }
    gershgorin = std::max(gershgorin, row);
  }
  const double lam = std::min(gershgorin, std::sqrt(frobenius2));
  if (!(std::isfinite(lam) && lam > 0.0)) return 0.0;
  // λ_min ≤ 1 always holds here (the diagonal of S is ≤ 1 since D ≥ the row sums of |H|).
  return std::min(1.0, 1.0 / lam);
}

//! The certificate (docs/controllers.md): with q = √μ, Δ² the squared initial distance bound in
//! the scaled metric and ε = tol² min(D) / 2, the stopping test holds after
//!   1 + ⌈ ln(2ε / Δ²) / ln(1 − q) ⌉
//! iterations (1 for the first projected step). −1 means no certificate (μ = 0 or tol = 0).
inline int box_qp_iteration_bound(double mu, double distance2, double tolerance, double min_diagonal) noexcept {
  if (!(mu > 0.0)) return -1;
  const double eps = 0.5 * tolerance * tolerance * min_diagonal;
  const double gap = 0.5 * distance2;  // ≥ m(x₀) − m* + μ/2 ‖x₀ − x*‖² (L ≤ 1)
  if (!(gap > eps)) return 1;
  if (!(eps > 0.0)) return -1;  // tolerance 0: no finite bound
  const double q = std::sqrt(std::min(mu, 1.0));
  if (q >= 1.0) return 2;
  const double k = std::ceil(std::log(eps / gap) / std::log1p(-q));
  return k < 1e8 ? 1 + static_cast<int>(k) : -1;
}

//! Solves the box QP from x = p (p inside the box), H symmetric positive semi-definite.
//! D receives the diagonal majorizer (row sums of |H|, floored at a tiny positive value).
//! The stopping test is the one of the nonlinear solver: max |x − Proj(x − ∇m(x) ./ D)| ≤ tol.
template <class V, class M>
BoxQpResult solve_box_qp(const M& H, const V& g, const V& lower, const V& upper, const V& p, double tolerance,
                         int max_iterations, V& x, V& D) noexcept {
  BoxQpResult out;
  D = H.cwiseAbs().rowwise().sum();
  const double floor = 1e-300 + 1e-15 * D.maxCoeff();
  D = D.cwiseMax(floor);
  const V s = D.cwiseSqrt().cwiseInverse();  // D^{−1/2}
  M Li;
  const bool definite = scaled_inverse_factor(H, s, Li);

  // The first step: a projected gradient step from the warm start p, where ∇m(p) = g.
  x = (p - g.cwiseQuotient(D)).cwiseMax(lower).cwiseMin(upper);
  out.iterations = 1;
  // Initial distance ‖p − x*‖_D: the box diameter, or 2 ‖G(p)‖/μ (strong convexity; G the
  // gradient mapping in the scaled metric), whichever is smaller.
  const double diameter2 = (upper - lower).cwiseProduct(D.cwiseSqrt()).squaredNorm();
  const double gmap = (p - x).cwiseProduct(D.cwiseSqrt()).norm();
  const auto certify = [&](double mu) noexcept {
    out.mu = mu;
    const double distance2 = mu > 0.0 ? std::min(diameter2, 4.0 * gmap * gmap / (mu * mu)) : diameter2;
    out.bound = box_qp_iteration_bound(mu, distance2, tolerance, D.minCoeff());
  };

  // The unconstrained minimizer p − H⁻¹g (H⁻¹ = D^{−1/2} L⁻ᵀL⁻¹ D^{−1/2}) solves the QP when
  // it lies in the box, which it does on most steps; it replaces the first iterate then and
  // the stopping test confirms it. The certificate is then the one of the cheaper bound
  // μ ≥ 1 / trace(S⁻¹) = 1 / ‖L⁻¹‖²_F (still valid, and still a bound on this one iteration).
  if (definite) {
    const V w = Li * g.cwiseProduct(s);
    const V newton = p - s.cwiseProduct(Li.transpose() * w);
    if ((newton.array() >= lower.array()).all() && (newton.array() <= upper.array()).all()) {
      const V grad_newton = g + H * (newton - p);
      const double step =
          (newton - (newton - grad_newton.cwiseQuotient(D)).cwiseMax(lower).cwiseMin(upper)).cwiseAbs().maxCoeff();
      if (step <= tolerance) {
        const double trace = Li.squaredNorm();
        certify(trace > 0.0 && std::isfinite(trace) ? std::min(1.0, 1.0 / trace) : 0.0);
        x = newton;
        out.converged = true;
        return out;
      }
    }
  }
  certify(definite ? mu_lower_bound_from_inverse_factor(Li) : 0.0);

  V grad = g + H * (x - p);  // ∇m(x_k)
  V x_previous = x, grad_previous = grad;
  // Constant momentum for μ > 0; Nesterov's sequence (no certificate) otherwise.
  const double q = std::sqrt(out.mu);
  const double beta_constant = (1.0 - q) / (1.0 + q);
  double t = 1.0;
  for (;;) {
    const double step = (x - (x - grad.cwiseQuotient(D)).cwiseMax(lower).cwiseMin(upper)).cwiseAbs().maxCoeff();
    if (step <= tolerance) {
      out.converged = true;
      return out;
    }
    if (out.iterations >= max_iterations) return out;
    double beta = beta_constant;
    if (!(out.mu > 0.0)) {
      const double t_next = 0.5 * (1.0 + std::sqrt(1.0 + 4.0 * t * t));
      beta = (t - 1.0) / t_next;
      t = t_next;
    }
    // y = x + β (x − x_prev); ∇m is affine, so ∇m(y) = (1 + β) ∇m(x) − β ∇m(x_prev).
    const V y = x + beta * (x - x_previous);
    const V grad_y = (1.0 + beta) * grad - beta * grad_previous;
    x_previous = x;
    grad_previous = grad;
    x = (y - grad_y.cwiseQuotient(D)).cwiseMax(lower).cwiseMin(upper);
    grad = g + H * (x - p);
    ++out.iterations;
  }
}

}  // namespace veloce
