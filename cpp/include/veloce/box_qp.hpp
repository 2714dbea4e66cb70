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

#include <Eigen/Cholesky>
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

//! Lower bound on λ_min(D^{−1/2} H D^{−1/2}) for H symmetric positive definite: 1 / (upper
//! bound on λ_max of the inverse). 0 when the Cholesky factorization fails (H not definite).
template <class M, class V>
double scaled_mu_lower_bound(const M& H, const V& D) noexcept {
  M S = H;
  const int n = static_cast<int>(H.rows());
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) S(i, j) /= std::sqrt(D[i] * D[j]);
  }
  const Eigen::LLT<M> llt(S);
  if (llt.info() != Eigen::Success) return 0.0;
  M inverse = M::Identity(n, n);
  llt.solveInPlace(inverse);
  const double lam = symmetric_lambda_max_bound(inverse);
  if (!(std::isfinite(lam) && lam > 0.0)) return 0.0;
  // λ_min ≤ 1 always holds here (the diagonal of S is ≤ 1 since D ≥ |H| row sums).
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
  const int n = static_cast<int>(p.size());
  D = H.cwiseAbs().rowwise().sum();
  const double floor = 1e-300 + 1e-15 * D.maxCoeff();
  D = D.cwiseMax(floor);
  out.mu = scaled_mu_lower_bound(H, D);

  // The first step: a projected gradient step from the warm start p, where ∇m(p) = g.
  x = (p - g.cwiseQuotient(D)).cwiseMax(lower).cwiseMin(upper);
  out.iterations = 1;
  // Initial distance ‖p − x*‖_D: the box diameter, or 2 ‖G(p)‖/μ (strong convexity; G the
  // gradient mapping in the scaled metric), whichever is smaller.
  const V diameter = (upper - lower).cwiseProduct(D.cwiseSqrt());
  double distance2 = diameter.squaredNorm();
  if (out.mu > 0.0) {
    const double gmap = (p - x).cwiseProduct(D.cwiseSqrt()).norm();
    distance2 = std::min(distance2, 4.0 * gmap * gmap / (out.mu * out.mu));
  }
  out.bound = box_qp_iteration_bound(out.mu, distance2, tolerance, D.minCoeff());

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
  (void)n;
}

}  // namespace veloce
