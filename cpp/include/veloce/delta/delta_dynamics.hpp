#pragma once
//! Simplified rigid-body dynamics of the Delta robot (docs/delta.md §3), under VELOCE's
//! assumptions (docs/model.md §3): forearm rotational inertia neglected, each forearm pair's
//! mass split half to its elbow and half to the platform, no friction. Two bodies remain:
//! three motor-and-arm rotors of inertia I_tot and a translating point mass m_p.
//!
//!   Cartesian: (m_p I₃ + J_mᵀ I_tot J_m) Ẍ = J_mᵀ (Γ − I_tot J̇_m Ẋ − G_q) − G_X
//!   joint:     M(q) q̈ + N q̇ + G = Γ,  M = I_tot I₃ + J_m⁻ᵀ m_p J_m⁻¹,
//!              N q̇ = −J_m⁻ᵀ m_p J_m⁻¹ J̇_m Ẋ,  G = G_q + J_m⁻ᵀ G_X
//!   G_q,i = −(L_a m_f/2 + m_a L_a/2) g cos q_i,  G_X = (0, 0, m_p g)
//!
//! Every function is evaluated at the Cartesian state (P, Ẋ), as VELOCE's model: the
//! plant integrates it, and forward kinematics (closed form here) gives it from joints.
//! Scalar-generic, no allocation, no exceptions; outputs written only on kOk.

#include <veloce/delta/delta_kinematics.hpp>

namespace veloce::delta {

//! The joint-space terms at one state: M q̈ + coriolis + gravity = Γ.
template <class T>
struct DeltaJointDynamics {
  Mat3T<T> M;          //!< joint-space mass matrix, symmetric positive definite
  Vec3T<T> coriolis;   //!< N(q, q̇) q̇
  Vec3T<T> gravity;    //!< G(q)
};

//! Kinetic and potential energy; the potential's zero is every mass in the motors' plane.
template <class T>
struct DeltaEnergy {
  T kinetic{0.0};
  T potential{0.0};
  T total() const noexcept { return kinetic + potential; }
};

namespace detail {

//! G_q: the arm's centre of mass (L_a/2) and the elbow's forearm halves (L_a) sit at
//! heights −r sin q_i, so U_i = −(m_a L_a/2 + L_a m_f/2) g sin q_i and ∂U_i/∂q_i is this.
template <class T>
Vec3T<T> arm_gravity(const DeltaParams& p, const DeltaGeometry<T>& g) noexcept {
  const double moment = p.arm_gravity_moment();
  return Vec3T<T>(-moment * g.cos_q[0], -moment * g.cos_q[1], -moment * g.cos_q[2]);
}

template <class T>
Vec3T<T> platform_gravity(const DeltaParams& p) noexcept {
  return Vec3T<T>(T(0.0), T(0.0), T(p.platform_point_mass() * p.gravity));
}

//! Solves S x = r for a symmetric 3×3 S by an unrolled Cholesky factorization; false
//! (x untouched) when S is not positive definite. Scalar-generic, unlike Eigen's LLT on AD.
template <class T>
bool cholesky_solve3(const Mat3T<T>& S, const Vec3T<T>& r, Vec3T<T>& x) noexcept {
  using std::sqrt;
  const T d0 = S(0, 0);
  if (!(value_of(d0) > 0.0)) return false;
  const T l00 = sqrt(d0);
  const T l10 = S(1, 0) / l00, l20 = S(2, 0) / l00;
  const T d1 = S(1, 1) - l10 * l10;
  if (!(value_of(d1) > 0.0)) return false;
  const T l11 = sqrt(d1);
  const T l21 = (S(2, 1) - l20 * l10) / l11;
  const T d2 = S(2, 2) - l20 * l20 - l21 * l21;
  if (!(value_of(d2) > 0.0)) return false;
  const T l22 = sqrt(d2);
  const T y0 = r[0] / l00;
  const T y1 = (r[1] - l10 * y0) / l11;
  const T y2 = (r[2] - l20 * y0 - l21 * y1) / l22;
  const T x2 = y2 / l22;
  const T x1 = (y1 - l21 * x2) / l11;
  const T x0 = (y0 - l10 * x1 - l20 * x2) / l00;
  x = Vec3T<T>(x0, x1, x2);
  return true;
}

//! J_m⁻¹ = A⁻¹ B (B diagonal): Ẋ = J_m⁻¹ q̇.
template <class T>
Mat3T<T> jacobian_inverse_from(const DeltaGeometry<T>& g) noexcept {
  Mat3T<T> inv = inverse3(g.A);
  for (int j = 0; j < 3; ++j) inv.col(j) *= g.b[j];
  return inv;
}

}  // namespace detail

//! Ẍ from the Cartesian form for torques Γ. kNotFinite (inputs, or an overflow), the
//! statuses of geometry(), or kParallelSingularity if the Cartesian mass matrix fails to factor.
template <class T>
DeltaStatus forward_dynamics(const DeltaParams& p, const Vec3T<T>& P, const Vec3T<T>& Xd, const Vec3T<T>& tau,
                             Vec3T<T>& Xdd) noexcept {
  if (!detail::all_finite(Xd) || !detail::all_finite(tau)) return DeltaStatus::kNotFinite;
  DeltaGeometry<T> g;
  const DeltaStatus st = geometry(p, P, g);
  if (st != DeltaStatus::kOk) return st;
  const double I_tot = p.motor_inertia();
  const Mat3T<T> Jm = jacobian_from(g);
  const Vec3T<T> qd = Jm * Xd;
  const Vec3T<T> jdxd = jdot_xdot_from(g, Xd, qd);
  const Mat3T<T> S = Mat3T<T>::Identity() * T(p.platform_point_mass()) + (Jm.transpose() * Jm) * T(I_tot);
  const Vec3T<T> rhs = Jm.transpose() * (tau - jdxd * T(I_tot) - detail::arm_gravity(p, g)) -
                       detail::platform_gravity<T>(p);
  Vec3T<T> out;
  if (!detail::cholesky_solve3(S, rhs, out)) return DeltaStatus::kParallelSingularity;
  if (!detail::all_finite(out)) return DeltaStatus::kNotFinite;
  Xdd = out;
  return DeltaStatus::kOk;
}

//! Γ for the motion (P, Ẋ, Ẍ): Γ = I_tot q̈ + G_q + J_m⁻ᵀ (m_p Ẍ + G_X), q̈ = J_m Ẍ + J̇_m Ẋ.
template <class T>
DeltaStatus inverse_dynamics(const DeltaParams& p, const Vec3T<T>& P, const Vec3T<T>& Xd, const Vec3T<T>& Xdd,
                             Vec3T<T>& tau) noexcept {
  if (!detail::all_finite(Xd) || !detail::all_finite(Xdd)) return DeltaStatus::kNotFinite;
  DeltaGeometry<T> g;
  const DeltaStatus st = geometry(p, P, g);
  if (st != DeltaStatus::kOk) return st;
  const Mat3T<T> Jm = jacobian_from(g);
  const Vec3T<T> qd = Jm * Xd;
  const Vec3T<T> qdd = Jm * Xdd + jdot_xdot_from(g, Xd, qd);
  const Mat3T<T> Jinv = detail::jacobian_inverse_from(g);
  const Vec3T<T> result = qdd * T(p.motor_inertia()) + detail::arm_gravity(p, g) +
                          Jinv.transpose() * (Xdd * T(p.platform_point_mass()) + detail::platform_gravity<T>(p));
  if (!detail::all_finite(result)) return DeltaStatus::kNotFinite;
  tau = result;
  return DeltaStatus::kOk;
}

//! M, N q̇ and G at (P, Ẋ) in one geometry. kNotFinite or the statuses of geometry().
template <class T>
DeltaStatus joint_dynamics(const DeltaParams& p, const Vec3T<T>& P, const Vec3T<T>& Xd,
                           DeltaJointDynamics<T>& out) noexcept {
  if (!detail::all_finite(Xd)) return DeltaStatus::kNotFinite;
  DeltaGeometry<T> g;
  const DeltaStatus st = geometry(p, P, g);
  if (st != DeltaStatus::kOk) return st;
  const Mat3T<T> Jinv = detail::jacobian_inverse_from(g);
  const Mat3T<T> platform = (Jinv.transpose() * Jinv) * T(p.platform_point_mass());
  const Vec3T<T> qd = jacobian_from(g) * Xd;
  const Vec3T<T> coriolis = -(platform * jdot_xdot_from(g, Xd, qd));
  if (!detail::all_finite(coriolis)) return DeltaStatus::kNotFinite;
  out.M = platform + Mat3T<T>::Identity() * T(p.motor_inertia());
  out.coriolis = coriolis;
  out.gravity = detail::arm_gravity(p, g) + Jinv.transpose() * detail::platform_gravity<T>(p);
  return DeltaStatus::kOk;
}

//! M(q) = I_tot I₃ + J_m⁻ᵀ m_p J_m⁻¹ at pose P.
template <class T>
DeltaStatus joint_mass_matrix(const DeltaParams& p, const Vec3T<T>& P, Mat3T<T>& M) noexcept {
  DeltaJointDynamics<T> d;
  const DeltaStatus st = joint_dynamics(p, P, Vec3T<T>::Zero().eval(), d);
  if (st == DeltaStatus::kOk) M = d.M;
  return st;
}

//! N(q, q̇) q̇ = −J_m⁻ᵀ m_p J_m⁻¹ J̇_m Ẋ at (P, Ẋ), Ẋ = J_m⁻¹ q̇.
template <class T>
DeltaStatus joint_coriolis(const DeltaParams& p, const Vec3T<T>& P, const Vec3T<T>& Xd, Vec3T<T>& coriolis) noexcept {
  DeltaJointDynamics<T> d;
  const DeltaStatus st = joint_dynamics(p, P, Xd, d);
  if (st == DeltaStatus::kOk) coriolis = d.coriolis;
  return st;
}

//! G(q) = G_q + J_m⁻ᵀ G_X at pose P: the torques that hold the robot still.
template <class T>
DeltaStatus joint_gravity(const DeltaParams& p, const Vec3T<T>& P, Vec3T<T>& gravity) noexcept {
  DeltaJointDynamics<T> d;
  const DeltaStatus st = joint_dynamics(p, P, Vec3T<T>::Zero().eval(), d);
  if (st == DeltaStatus::kOk) gravity = d.gravity;
  return st;
}

//! E = ½ m_p ‖Ẋ‖² + ½ I_tot ‖J_m Ẋ‖² + m_p g z − Σ (L_a m_f/2 + m_a L_a/2) g sin q_i.
template <class T>
DeltaStatus energy(const DeltaParams& p, const Vec3T<T>& P, const Vec3T<T>& Xd, DeltaEnergy<T>& e) noexcept {
  if (!detail::all_finite(Xd)) return DeltaStatus::kNotFinite;
  DeltaGeometry<T> g;
  const DeltaStatus st = geometry(p, P, g);
  if (st != DeltaStatus::kOk) return st;
  const Vec3T<T> qd = jacobian_from(g) * Xd;
  const T kinetic = 0.5 * p.platform_point_mass() * Xd.squaredNorm() + 0.5 * p.motor_inertia() * qd.squaredNorm();
  if (!std::isfinite(detail::value_of(kinetic))) return DeltaStatus::kNotFinite;
  e.kinetic = kinetic;
  e.potential = p.platform_point_mass() * p.gravity * P[2] -
                p.arm_gravity_moment() * (g.sin_q[0] + g.sin_q[1] + g.sin_q[2]);
  return DeltaStatus::kOk;
}

//! U(P) alone (the gravity test's potential, and the energy at rest).
template <class T>
DeltaStatus potential_energy(const DeltaParams& p, const Vec3T<T>& P, T& U) noexcept {
  DeltaEnergy<T> e;
  const DeltaStatus st = energy(p, P, Vec3T<T>::Zero().eval(), e);
  if (st == DeltaStatus::kOk) U = e.potential;
  return st;
}

}  // namespace veloce::delta
