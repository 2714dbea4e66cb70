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

#include <veloce/detail/dense_linear_algebra.hpp>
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

//! The scaled Hessian S = D^{−1/2} H D^{−1/2} = LLᵀ and the inverse factor L⁻¹ (lower
//! triangular). false when the factorization fails (H not definite). Plain loops on the
//! fixed capacity: this runs once per box QP, on the real-time path.
template <class M, class V>
bool scaled_inverse_factor(const M& H, const V& s, M& Li) noexcept {
  const int n = static_cast<int>(H.rows());
  M L = M::Zero(n, n);
  Li = M::Zero(n, n);
  // L with the reciprocals of its diagonal (Li's diagonal): one division per column, products
  // elsewhere; the divisions' latency was most of this function's time.
  if (!detail::cholesky_factor<true, double>(n, [&](int i, int j) { return H(i, j) * s[i] * s[j]; }, L, &Li)) {
    return false;
  }
#pragma GCC unroll 8
  for (int j = 0; j < n; ++j) {
#pragma GCC unroll 8
    for (int i = j + 1; i < n; ++i) {
      double v = 0.0;
#pragma GCC unroll 8
      for (int k = j; k < i; ++k) v -= L(i, k) * Li(k, j);
      Li(i, j) = v * Li(i, i);
    }
  }
  return true;
}

//! Lower bound on λ_min(S) from L⁻¹: 1 / min(Gershgorin, Frobenius) of S⁻¹ = L⁻ᵀL⁻¹, both upper
//! bounds on λ_max(S⁻¹).
template <class M>
double mu_lower_bound_from_inverse_factor(const M& Li) noexcept {
  const int n = static_cast<int>(Li.rows());
  // S⁻¹ = L⁻ᵀ L⁻¹, (S⁻¹)_ij = Σ_{k ≥ max(i,j)} Li(k,i) Li(k,j): one triangle, mirrored. The
  // loops are unrolled for the fixed sizes (GCC leaves these triangular nests rolled, and
  // their control was half of this function's instructions); the sums keep their order.
  M inverse(n, n);
#pragma GCC unroll 8
  for (int i = 0; i < n; ++i) {
#pragma GCC unroll 8
    for (int j = i; j < n; ++j) {
      double v = 0.0;
#pragma GCC unroll 8
      for (int k = j; k < n; ++k) v += Li(k, i) * Li(k, j);
      inverse(i, j) = v;
      inverse(j, i) = v;
    }
  }
  double frobenius2 = 0.0, gershgorin = 0.0;
#pragma GCC unroll 8
  for (int i = 0; i < n; ++i) {
    double row = 0.0;
#pragma GCC unroll 8
    for (int j = 0; j < n; ++j) {
      const double v = inverse(i, j);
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

//! The Newton step of the active-set phase: solves H_FF d_F = r_F on the free coordinates
//! (state 0), with d = 0 on the held ones, by an LDLᵀ factorization of the free block gathered
//! into compact arrays on the stack: one division per free coordinate and no square root. (A
//! Cholesky of the n × n H with identity rows on the held coordinates cost 4 square roots and
//! 14 divisions per solve at n = 4, in dependency chains: it made a solve ≈ 3 fast gradient
//! iterations' instructions but far more of their time.) false when the block is not
//! numerically definite. d enters holding r.
template <class M, class V>
bool free_block_newton_step(const M& H, const V& state, V& d) noexcept {
  const int n = static_cast<int>(H.rows());
  int free[kMaxDecision];
  int m = 0;
  for (int i = 0; i < n; ++i) {
    if (state[i] == 0.0) free[m++] = i;
  }
  detail::Ldlt<kMaxDecision> f;
  if (!detail::ldlt_factor(m, [&](int i, int j) { return H(free[i], free[j]); }, f)) return false;
  double y[kMaxDecision];
  for (int i = 0; i < m; ++i) y[i] = d[free[i]];
  detail::ldlt_solve(f, y);
  d.setZero();
  for (int i = 0; i < m; ++i) d[free[i]] = y[i];
  return true;
}

//! Solves the box QP from x = p (p inside the box), H symmetric positive semi-definite.
//! D receives the diagonal majorizer (row sums of |H|, floored at a tiny positive value).
//! The stopping test is the one of the nonlinear solver: max |x − Proj(x − ∇m(x) ./ D)| ≤ tol.
//!
//! active_set_solves > 0 allows, when the unconstrained minimizer leaves the box and the first
//! projected step does not pass the stopping test (either is returned as the fast gradient
//! method would return it), up to that many exact solves of a primal active-set method before
//! the fast gradient iteration (the phase below; docs/controllers.md, "The box QP's active-set
//! phase"): each minimizes m with a working set of coordinates held at their bounds, and the
//! phase ends at the QP's solution, exact to rounding, after finitely many solves (on
//! closed-loop states at most 7, cpp/tests/test_box_qp_closed_loop.cpp). Each solve counts as one iteration (against
//! max_iterations too) and the certificate grows by their cap: iterations ≤ active_set_solves
//! + the fast gradient bound, a priori, since a phase that reaches its cap without the solution
//! hands over to the fast gradient method from the same first projected step as without it.
//! FastGradientSettings::active_set_solves sets the cap (10 by default).
template <class V, class M>
BoxQpResult solve_box_qp(const M& H, const V& g, const V& lower, const V& upper, const V& p, double tolerance,
                         int max_iterations, V& x, V& D, int active_set_solves = 0) noexcept {
  BoxQpResult out;
  D = H.cwiseAbs().rowwise().sum();
  const double floor = 1e-300 + 1e-15 * D.maxCoeff();
  D = D.cwiseMax(floor);
  const V sqrt_D = D.cwiseSqrt();
  const V s = sqrt_D.cwiseInverse();  // D^{−1/2}
  // D⁻¹ once: every gradient step below multiplies by it (a division's latency per
  // coordinate and iteration was a visible part of the N_p = 1 step).
  const V inv_D = D.cwiseInverse();
  M Li;
  const bool definite = scaled_inverse_factor(H, s, Li);

  // The first step: a projected gradient step from the warm start p, where ∇m(p) = g.
  x = (p - g.cwiseProduct(inv_D)).cwiseMax(lower).cwiseMin(upper);
  out.iterations = 1;
  // Initial distance ‖p − x*‖_D: the box diameter, or 2 ‖G(p)‖/μ (strong convexity; G the
  // gradient mapping in the scaled metric), whichever is smaller.
  const double diameter2 = (upper - lower).cwiseProduct(sqrt_D).squaredNorm();
  const double gmap = (p - x).cwiseProduct(sqrt_D).norm();
  const auto certify = [&](double mu) noexcept {
    out.mu = mu;
    const double distance2 = mu > 0.0 ? std::min(diameter2, 4.0 * gmap * gmap / (mu * mu)) : diameter2;
    const int fast_gradient_bound = box_qp_iteration_bound(mu, distance2, tolerance, D.minCoeff());
    out.bound = fast_gradient_bound < 0 ? -1 : fast_gradient_bound + active_set_solves;
  };

  // The unconstrained minimizer p − H⁻¹g (H⁻¹ = D^{−1/2} L⁻ᵀL⁻¹ D^{−1/2}) solves the QP when
  // it lies in the box, which it does on most steps; it replaces the first iterate then and
  // the stopping test confirms it. The certificate is then the one of the cheaper bound
  // μ ≥ 1 / trace(S⁻¹) = 1 / ‖L⁻¹‖²_F (still valid, and still a bound on this one iteration).
  const auto stationary = [&](const V& z) noexcept {
    const V grad_z = g + H * (z - p);
    return (z - (z - grad_z.cwiseProduct(inv_D)).cwiseMax(lower).cwiseMin(upper)).cwiseAbs().maxCoeff() <= tolerance;
  };
  const auto inside = [&](const V& z) noexcept {
    return (z.array() >= lower.array()).all() && (z.array() <= upper.array()).all();
  };
  const auto certify_by_trace = [&]() noexcept {
    const double trace = Li.squaredNorm();
    certify(trace > 0.0 && std::isfinite(trace) ? std::min(1.0, 1.0 / trace) : 0.0);
  };
  int solves = 0;  // active-set solves done
  if (definite) {
    const V w = Li * g.cwiseProduct(s);
    const V z = p - s.cwiseProduct(Li.transpose() * w);  // the unconstrained minimizer
    if (inside(z) && stationary(z)) {
      certify_by_trace();
      x = z;
      out.converged = true;
      return out;
    }
    // The first projected step often passes the stopping test already (a warm start that sits
    // on the bounds of its solution): it is returned then, as the fast gradient loop would
    // return it, so these steps cost one iteration and give what the method alone gives.
    if (active_set_solves > 0 && stationary(x)) {
      certify_by_trace();
      out.converged = true;
      return out;
    }
    // The primal active-set phase (Nocedal and Wright, Numerical Optimization, 2nd ed.,
    // Algorithm 16.3, on bounds): from a feasible point and a working set of bounds it lies
    // on (below), each solve minimizes m exactly with the working set's coordinates held at
    // their bounds; a step that would leave the box stops at the first bound it meets, which
    // joins the set; at the set's minimizer the bound whose
    // multiplier has the wrong sign (the gradient pulls it inside) most strongly leaves it,
    // and with none the point is the QP's solution. m is strictly convex (definite), so m
    // falls from one set's minimizer to the next and no set returns: the phase ends after
    // finitely many solves. (The primal-dual active-set step of Hintermüller, Ito and Kunisch
    // that was here before can cycle where H is no M-matrix: on fast closed-loop states it ran
    // into a cap of 64 solves.)
    const int n = static_cast<int>(g.size());
    const int solve_cap = std::min(active_set_solves, max_iterations - 1);
    // The first working set: the bounds the unconstrained minimizer crosses (on these QPs the
    // best guess of the three tried on closed-loop states: the bounds of the first projected
    // step, or none from p, took more solves), with the point p moved onto them (feasible:
    // p lies in the box).
    V state = V::Zero(n);  // 0 free, −1 held at the lower bound, +1 at the upper one
    V y = p;
    for (int i = 0; i < n; ++i) {
      if (z[i] < lower[i]) {
        state[i] = -1.0;
        y[i] = lower[i];
      } else if (z[i] > upper[i]) {
        state[i] = 1.0;
        y[i] = upper[i];
      }
    }
    while (solves < solve_cap) {
      // The Newton step on the free coordinates: H_FF d_F = −∇m(y)_F, d = 0 on the held ones.
      V d = -(g + H * (y - p));
      ++solves;
      if (!free_block_newton_step(H, state, d)) break;
      // The longest step along d within the box, at most the full one, and the bound it meets.
      double alpha = 1.0;
      int blocking = -1;
      for (int i = 0; i < n; ++i) {
        if (state[i] != 0.0) continue;
        if (d[i] < 0.0 && y[i] + d[i] < lower[i] && (lower[i] - y[i]) / d[i] < alpha) {
          alpha = (lower[i] - y[i]) / d[i];
          blocking = i;
        } else if (d[i] > 0.0 && y[i] + d[i] > upper[i] && (upper[i] - y[i]) / d[i] < alpha) {
          alpha = (upper[i] - y[i]) / d[i];
          blocking = i;
        }
      }
      alpha = std::max(alpha, 0.0);
      y += alpha * d;
      if (blocking >= 0) {
        state[blocking] = d[blocking] < 0.0 ? -1.0 : 1.0;
        y[blocking] = d[blocking] < 0.0 ? lower[blocking] : upper[blocking];
        continue;
      }
      // y minimizes m on the working set. A held coordinate whose gradient points into the
      // box (state · ∂m > 0) has a multiplier of the wrong sign: the most negative one, in
      // the scaled metric, is released.
      const V grad_y = g + H * (y - p);
      int release = -1;
      double worst = 0.0;
      for (int i = 0; i < n; ++i) {
        const double pull = state[i] * grad_y[i] * s[i];
        if (pull > worst) {
          worst = pull;
          release = i;
        }
      }
      if (release >= 0) {
        state[release] = 0.0;
        continue;
      }
      if (!stationary(y)) break;  // rounding beyond the tolerance: the fast gradient method decides
      certify_by_trace();
      x = y;
      out.iterations = 1 + solves;
      out.converged = true;
      return out;
    }
  }
  certify(definite ? mu_lower_bound_from_inverse_factor(Li) : 0.0);
  out.iterations += solves;  // the fast gradient loop has max_iterations − solves left

  V grad = g + H * (x - p);  // ∇m(x_k)
  V x_previous = x, grad_previous = grad;
  // Constant momentum for μ > 0; Nesterov's sequence (no certificate) otherwise.
  const double q = std::sqrt(out.mu);
  const double beta_constant = (1.0 - q) / (1.0 + q);
  double t = 1.0;
  for (;;) {
    const double step = (x - (x - grad.cwiseProduct(inv_D)).cwiseMax(lower).cwiseMin(upper)).cwiseAbs().maxCoeff();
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
    x = (y - grad_y.cwiseProduct(inv_D)).cwiseMax(lower).cwiseMin(upper);
    grad = g + H * (x - p);
    ++out.iterations;
  }
}

}  // namespace veloce
