#pragma once
//! The two-piece model of a cost with a kink (docs/controllers.md, "Steps across a kink").
//!
//! Where a saturation in the prediction switches, the cost is continuous but its gradient
//! jumps: on each side it is smooth, with a Gauss–Newton model that is exact on that side only.
//! A step whose cost rose although its model promised a decrease has crossed such a switch (or
//! left the model's region of validity). Its evaluation is a second model, exact on the far
//! side. Near a kink where the cost rises on both sides (the optimum sits on the switch, as when
//! the predicted torque is held at its limit), the cost is the larger of the two pieces,
//!
//!   J(x) ≈ M(x) = max(a(x), b(x)),   a, b quadratic pieces (x absolute),
//!
//! and the step is the minimizer of M, as a proximal bundle method takes it (Kiwiel 1990;
//! Lemaréchal, Nemirovskii and Nesterov 1995). By duality,
//!
//!   min_x max(a, b) = max_{θ ∈ [0, 1]} ψ(θ),   ψ(θ) = min_x θ a(x) + (1 − θ) b(x),
//!
//! ψ is concave and ψ'(θ) = a(x(θ)) − b(x(θ)) (Danskin) is decreasing, so θ* is a root of ψ'
//! in [0, 1] or an end point, found by a bounded safeguarded secant (Illinois) search. Each
//! evaluation of x(θ) is one Cholesky solve with θ H_a + (1 − θ) H_b, positive definite when
//! both are. The box is then taken into account by one box QP of the combined quadratic at θ*
//! (box_qp.hpp, with its certificate), the caller's.
//!
//! Everything is fixed-size (or fixed-capacity) Eigen: allocation-free and noexcept.

#include <cmath>

#include <Eigen/Cholesky>

namespace veloce {

//! A quadratic piece m(x) = c + gᵀ(x − x0) + ½ (x − x0)ᵀ H (x − x0).
template <class V, class M>
struct QuadraticPiece {
  V x0;
  double c = 0.0;
  V g;
  M H;

  double at(const V& x) const noexcept {
    const V d = x - x0;
    return c + g.dot(d) + 0.5 * d.dot(H * d);
  }
  V gradient(const V& x) const noexcept { return g + H * (x - x0); }
};

//! The combined quadratic θ a + (1 − θ) b at θ*, as gradient and Hessian at the point x
//! (the input of a box QP around x), and the dual search's outcome.
template <class V, class M>
struct TwoPieceStep {
  double theta = 1.0;   //!< θ* ∈ [0, 1]
  V gradient;           //!< ∇(θ* a + (1 − θ*) b)(x)
  M hessian;            //!< θ* H_a + (1 − θ*) H_b
  bool ok = false;      //!< false: a combined Hessian was not positive definite, or not finite
  int evaluations = 0;  //!< Cholesky solves spent on θ*
};

//! θ* of min_x max(a, b) without the box, and the combined quadratic there, around x.
//! max_evaluations bounds the dual search (≥ 2: the two end points).
template <class V, class M>
TwoPieceStep<V, M> two_piece_step(const QuadraticPiece<V, M>& a, const QuadraticPiece<V, M>& b, const V& x,
                                  int max_evaluations = 40) noexcept {
  TwoPieceStep<V, M> out;
  const V ga = a.gradient(x), gb = b.gradient(x);
  // ψ'(θ) = a(x(θ)) − b(x(θ)), x(θ) the unconstrained minimizer of the combination.
  const auto slope = [&](double theta, bool& ok) noexcept {
    out.hessian = theta * a.H + (1.0 - theta) * b.H;
    out.gradient = theta * ga + (1.0 - theta) * gb;
    Eigen::LLT<M> llt(out.hessian);
    ++out.evaluations;
    if (llt.info() != Eigen::Success) {
      ok = false;
      return 0.0;
    }
    const V z = x - llt.solve(out.gradient);
    const double s = a.at(z) - b.at(z);
    ok = std::isfinite(s);
    return s;
  };
  bool ok = true;
  const double s1 = slope(1.0, ok);
  if (!ok) return out;
  if (s1 >= 0.0) {  // a's own minimizer already has a ≥ b: θ* = 1
    out.theta = 1.0;
    out.ok = true;
    return out;
  }
  const double s0 = slope(0.0, ok);
  if (!ok) return out;
  if (s0 <= 0.0) {  // b's own minimizer has b ≥ a: θ* = 0
    out.theta = 0.0;
    out.ok = true;
    return out;
  }
  // Illinois: regula falsi on the bracket [lo, hi] with ψ'(lo) > 0 > ψ'(hi), halving the
  // weight of an end point kept twice, so the bracket shrinks superlinearly.
  double lo = 0.0, hi = 1.0, slo = s0, shi = s1;
  int side = 0;
  double theta = 0.5;
  while (out.evaluations < max_evaluations && hi - lo > 1e-12) {
    theta = (lo * shi - hi * slo) / (shi - slo);
    if (!(theta > lo && theta < hi)) theta = 0.5 * (lo + hi);
    const double s = slope(theta, ok);
    if (!ok) return out;
    if (s == 0.0) break;
    if (s > 0.0) {
      lo = theta;
      slo = s;
      if (side == -1) shi *= 0.5;
      side = -1;
    } else {
      hi = theta;
      shi = s;
      if (side == 1) slo *= 0.5;
      side = 1;
    }
  }
  out.theta = theta;
  out.hessian = theta * a.H + (1.0 - theta) * b.H;
  out.gradient = theta * ga + (1.0 - theta) * gb;
  out.ok = out.hessian.allFinite() && out.gradient.allFinite();
  return out;
}

}  // namespace veloce
