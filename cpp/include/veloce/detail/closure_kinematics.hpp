#pragma once
//! Forward kinematics on the loop-closure equations (docs/model.md §2, docs/controllers.md
//! "One control step"). With the joint angles q measured, the elbows B_i(q_i) are fixed points
//! and the pose X solves four quadratics
//!
//!   f_i(X) = ‖C_i(X) − B_i(q_i)‖² − L_f² = 0,   ∂f_i/∂X = 2 n_iᵀ S_i = 2 A_i,
//!
//! with n_i = C_i − B_i the forearm and A the matrix of J_m = B⁻¹A. An iteration costs a few
//! products and one 4x4 solve: no inverse kinematics (atan2, acos, square roots) per step;
//! the trigonometry of q is computed once per call, from an anchor when q moved little.
//!
//! The convergence test is a certificate on the joint angles, not on f: closure_angle_bound()
//! bounds max_i |IK_i(X) − q_i| (the residual of the Newton iteration on IK(X) = q that this
//! replaces) from f, b and the chain's geometry, so the tolerance keeps its meaning in rad.

#include <cmath>
#include <limits>

#include <veloce/detail/model_kernels.hpp>

namespace veloce {
namespace detail {

//! The per-chain numbers of the closure equations at the measured q.
struct ClosureChains {
  Vec4 cos_q, sin_q;
  Vec4 px, py;  //!< (r − R − L_a cos q_i) (cos θ_i, sin θ_i): n_i = (x, y, ·) + (px, py, ·)
  Vec4 pz;      //!< δ_i h0 + L_a sin q_i: n_i,z = z + δ_i k α + pz
};

inline void closure_chains(const ModelConstants& c, const Vec4& cos_q, const Vec4& sin_q, ClosureChains& k) noexcept {
  k.cos_q = cos_q;
  k.sin_q = sin_q;
  for (int i = 0; i < 4; ++i) {
    const double u = (c.r - c.R) - c.La * cos_q[i];
    k.px[i] = u * c.cos_theta[i];
    k.py[i] = u * c.sin_theta[i];
    k.pz[i] = c.delta[i] * c.h0 + c.La * sin_q[i];
  }
}

//! The closure residual at a pose and the matrices of its Newton step.
struct ClosureResidual {
  Vec4 f;              //!< ‖n_i‖² − L_f² [m²]
  Mat4 A;              //!< row i = n_iᵀ S_i (½ ∂f/∂X)
  Vec4 b;              //!< B_ii = n_i · dB_i/dq_i (−½ ∂f_i/∂q_i)
  double merit = 0.0;  //!< max |f_i|, the backtracking test
};

inline void closure_residual(const ModelConstants& c, const ClosureChains& k, const Vec4& X,
                             ClosureResidual& r) noexcept {
  double merit = 0.0;
  for (int i = 0; i < 4; ++i) {
    const double nx = X[0] + k.px[i];
    const double ny = X[1] + k.py[i];
    const double nz = X[2] + c.delta[i] * c.k * X[3] + k.pz[i];
    r.f[i] = (nx * nx + ny * ny + nz * nz) - c.Lf * c.Lf;
    r.A(i, 0) = nx;
    r.A(i, 1) = ny;
    r.A(i, 2) = nz;
    r.A(i, 3) = c.delta[i] * c.k * nz;
    // dB_i = −L_a (sin q cos θ, sin q sin θ, cos q)
    r.b[i] = -c.La * (k.sin_q[i] * (nx * c.cos_theta[i] + ny * c.sin_theta[i]) + k.cos_q[i] * nz);
    merit = std::max(merit, std::abs(r.f[i]));
  }
  r.merit = merit;
}

//! An upper bound on max_i |IK_i(X) − q_i| [rad], +∞ when none follows from the residual.
//!
//! Per chain, with D = C_i − A_i, f(θ) = ‖D − L_a(cos θ w − sin θ e_z)‖² − L_f² = G + ρ cos(θ − φ)
//! is a sinusoid of amplitude ρ = 2 L_a ‖(D·w, D_z)‖, b = ρ sin(a)/2 with a = q − φ, and the
//! inverse kinematics (elbow-out) is the root with a* = acos(−G/ρ) ∈ [0, π]. If b > 0, a lies
//! in (0, π) too, where cos is monotone; for |a − a*| ≥ τ the mean value theorem with
//! |d sin| ≤ 1 gives |f| ≥ ρτ (sin a − τ) = τ (2b − ρτ). So τ = |f| / b with ρτ < b bounds
//! |a − a*|, and |q| < π − τ rules out the 2π wrap (IK returns angles in (−π, π]).
inline double closure_angle_bound(const ModelConstants& c, const ClosureChains& k, const Vec4& q,
                                  const ClosureResidual& r) noexcept {
  double worst = 0.0;
  for (int i = 0; i < 4; ++i) {
    const double b = r.b[i];
    if (!(b > 0.0)) return std::numeric_limits<double>::infinity();
    const double tau = std::abs(r.f[i]) / b;
    const double dw = r.A(i, 0) * c.cos_theta[i] + r.A(i, 1) * c.sin_theta[i] + c.La * k.cos_q[i];
    const double dz = r.A(i, 2) - c.La * k.sin_q[i];
    const double rho2 = 4.0 * c.La * c.La * (dw * dw + dz * dz);
    if (!(rho2 * tau * tau < b * b) || !(std::abs(q[i]) < M_PI - tau)) {
      return std::numeric_limits<double>::infinity();
    }
    worst = std::max(worst, tau);
  }
  return worst;
}

//! cos q and sin q of the measured joints, from the last exactly computed values (the anchor)
//! by the angle-sum identities when q moved by at most 1/32 rad since: the Taylor series of
//! the small angle to its 7th (sin) and 8th (cos) order are exact to rounding there, and a
//! joint moves ~1e-3 rad per 10 kHz period at speed, so most calls need no libm call. Each
//! value is one angle sum from an exact anchor: the error stays at a few ulp, it does not
//! accumulate over calls.
struct JointTrigAnchor {
  Vec4 q = Vec4::Constant(std::numeric_limits<double>::quiet_NaN());  //!< NaN: none yet
  Vec4 cos_q = Vec4::Zero(), sin_q = Vec4::Zero();
};

inline void joint_trig(const Vec4& q, JointTrigAnchor& anchor, Vec4& cos_q, Vec4& sin_q) noexcept {
  for (int i = 0; i < 4; ++i) {
    const double d = q[i] - anchor.q[i];
    if (std::abs(d) <= 1.0 / 32.0) {  // false for the NaN of no anchor
      const double d2 = d * d;
      const double sd = d * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0 * (1.0 - d2 / 42.0)));
      const double cd_minus_1 = -0.5 * d2 * (1.0 - d2 / 12.0 * (1.0 - d2 / 30.0 * (1.0 - d2 / 56.0)));
      const double ca = anchor.cos_q[i], sa = anchor.sin_q[i];
      cos_q[i] = ca + (ca * cd_minus_1 - sa * sd);
      sin_q[i] = sa + (sa * cd_minus_1 + ca * sd);
    } else {
      cos_q[i] = std::cos(q[i]);
      sin_q[i] = std::sin(q[i]);
      anchor.q[i] = q[i];
      anchor.cos_q[i] = cos_q[i];
      anchor.sin_q[i] = sin_q[i];
    }
  }
}

}  // namespace detail
}  // namespace veloce
