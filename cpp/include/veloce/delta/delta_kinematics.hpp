#pragma once
//! Kinematics of the 3-DOF Delta robot (docs/delta.md §1–2): closed-form inverse and
//! forward kinematics, the inverse Jacobian J_m (q̇ = J_m Ẋ), J̇_m Ẋ and the singularity
//! measures.
//!
//! Header-only and scalar-generic: every function is a template on T so that the same code
//! runs on double and on forward-mode automatic-differentiation scalars (Eigen's
//! AutoDiffScalar with a fixed-size derivative, or any type with ADL sqrt/sin/cos/atan2).
//! Fixed-size Eigen objects only: no allocation, no exceptions. Status tests look at values
//! only; outputs are written only when the status is kOk, so no NaN is ever passed on.

#include <array>
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products (trilateration, A⁻¹)
#include <Eigen/LU>        // 3×3 determinant (parallel conditioning)

#include <veloce/delta/delta_params.hpp>
#include <veloce/delta/delta_status.hpp>

namespace Eigen {
template <typename DerivativeType>
class AutoDiffScalar;
}  // namespace Eigen

namespace veloce::delta {

template <class T>
using Vec3T = Eigen::Matrix<T, 3, 1>;
template <class T>
using Mat3T = Eigen::Matrix<T, 3, 3>;
using Vec3d = Vec3T<double>;
using Mat3d = Mat3T<double>;

//! Chain azimuths φ_i = 0°, 120°, 240°: u_i = (cos φ_i, sin φ_i, 0). Literals, not
//! std::cos(2π/3), so that the symmetry of the home pose holds to the last bit.
inline constexpr std::array<double, 3> kChainCos{1.0, -0.5, -0.5};
inline constexpr std::array<double, 3> kChainSin{0.0, 0.86602540378443864676, -0.86602540378443864676};

//! |B_ii| / (L_a L_b) below this: arm and forearm aligned, q̇ no longer follows from Ẋ.
inline constexpr double kSerialSingularityTol = 1e-6;
//! |det A| / prod ||A_i|| below this: the forearms lose rank, the platform gains a DOF.
inline constexpr double kParallelSingularityTol = 1e-9;
//! Forward kinematics: the sphere centres count as collinear when the third one lies within
//! this fraction of the centres' spread from the line through the first two.
inline constexpr double kCollinearTol = 1e-9;
//! Forward kinematics: the two assembly modes (±h about the centres' plane) count as merged,
//! a parallel singularity, when h < this · L_b. The |det A| test cannot see it: h comes from
//! √(h²), so rounding in h² alone leaves h ≈ 1e-8 L_b and |det A| / ∏‖A_i‖ ≈ h / L_b, above
//! kParallelSingularityTol. Above 1e-6 L_b the pose's rounding error, ε L_b² / h, stays
//! below 1e-10 L_b.
inline constexpr double kAssemblyModeTol = 1e-6;

namespace detail {

inline double value_of(double x) noexcept { return x; }
template <class T>
double value_of(const T& x) noexcept {
  return value_of(x.value());
}

template <class T>
bool all_finite(const Vec3T<T>& v) noexcept {
  return std::isfinite(value_of(v[0])) && std::isfinite(value_of(v[1])) && std::isfinite(value_of(v[2]));
}

// Eigen's atan2 on AutoDiffScalar returns a heap-allocated dynamic derivative; this overload
// keeps the caller's fixed-size derivative type. Other scalar types find theirs by ADL.
inline double atan2_of(double y, double x) noexcept { return std::atan2(y, x); }
template <class Der>
Eigen::AutoDiffScalar<Der> atan2_of(const Eigen::AutoDiffScalar<Der>& y, const Eigen::AutoDiffScalar<Der>& x) noexcept {
  const double vy = y.value(), vx = x.value();
  const double inv = 1.0 / (vx * vx + vy * vy);
  return Eigen::AutoDiffScalar<Der>(std::atan2(vy, vx), (vx * inv) * y.derivatives() - (vy * inv) * x.derivatives());
}
template <class T>
T atan2_of(const T& y, const T& x) noexcept {
  return atan2(y, x);
}

//! The unit vector u_i of chain i.
template <class T>
Vec3T<T> chain_direction(int i) noexcept {
  return Vec3T<T>(T(kChainCos[i]), T(kChainSin[i]), T(0.0));
}

}  // namespace detail

//! The home pose, q = 0: every elbow at R_b + L_a out, every platform joint R_e out, so
//! P = (0, 0, −√(L_b² − (R_b + L_a − R_e)²)) (−0.661438 m for the defaults).
inline Vec3d home_pose(const DeltaParams& p) noexcept {
  const double reach = p.base_radius + p.arm_length - p.platform_radius;
  return Vec3d(0.0, 0.0, -std::sqrt(p.forearm_length * p.forearm_length - reach * reach));
}

//! Everything the Jacobian, its derivative and the dynamics are built from, at one pose.
template <class T>
struct DeltaGeometry {
  Vec3T<T> q;                   //!< joint angles, elbow-out branch, in (−π, π]
  Vec3T<T> cos_q, sin_q;        //!< their cosines and sines
  Mat3T<T> A;                   //!< row i = n_iᵀ
  Vec3T<T> b;                   //!< B_ii = n_iᵀ ∂B_i/∂q_i
  std::array<Vec3T<T>, 3> n;    //!< n_i = P + R_e u_i − B_i, the forearm vector (length L_b)
  std::array<Vec3T<T>, 3> dB;   //!< ∂B_i/∂q_i = −L_a (sin q_i u_i + cos q_i e_z)
  std::array<Vec3T<T>, 3> ddB;  //!< ∂²B_i/∂q_i² = −L_a (cos q_i u_i − sin q_i e_z)
};

namespace detail {

//! Inverse kinematics of chain i by the tangent half angle (docs/delta.md §2.1). With
//! D = P − (R_b − R_e) u_i the closure ‖D − L_a (cos q u_i − sin q e_z)‖² = L_b² reads
//! E cos q + F sin q + G = 0; t = tan(q/2) turns it into (G − E) t² + 2F t + (G + E) = 0,
//! whose elbow-out root is t = (−F − √Δ)/(G − E) = (G + E)/(√Δ − F), Δ = E² + F² − G².
//! Each form is 0/0 somewhere, never both (that needs Δ = 0): the first where G = E and
//! −F = √Δ (the other root at q = π; F < 0, so inside the usual workspace), the second where
//! G = −E and F = √Δ (F > 0, the platform above the motors). The pair (numerator,
//! denominator) with the larger norm is used. cos q and sin q follow from t without
//! trigonometry, and are the same for either sign of the pair.
template <class T>
DeltaStatus chain_inverse(const DeltaParams& p, const Vec3T<T>& P, int i, T& q, T& cq, T& sq) noexcept {
  using std::sqrt;
  const double cu = kChainCos[i], su = kChainSin[i];
  const double offset = p.base_radius - p.platform_radius;
  const T Dx = P[0] - offset * cu;
  const T Dy = P[1] - offset * su;
  const T& Dz = P[2];
  const T E = -2.0 * p.arm_length * (Dx * cu + Dy * su);
  const T F = 2.0 * p.arm_length * Dz;
  const T G = Dx * Dx + Dy * Dy + Dz * Dz + p.arm_length * p.arm_length - p.forearm_length * p.forearm_length;
  const T disc = E * E + F * F - G * G;
  // Δ = 0 is arm and forearm aligned (the reach boundary): rejected with the outside.
  if (!(value_of(disc) > 0.0)) return DeltaStatus::kOutOfReach;
  const T root = sqrt(disc);
  T y = G + E, x = root - F;  // tan(q/2) = y / x
  const T y2 = -F - root, x2 = G - E;
  if (value_of(y2 * y2 + x2 * x2) > value_of(y * y + x * x)) {
    y = y2;
    x = x2;
  }
  const T r2 = x * x + y * y;
  cq = (x * x - y * y) / r2;
  sq = 2.0 * x * y / r2;
  // q = 2 atan2(y, x) lies in (−2π, 2π]; the atan2 of (cos q, sin q) is the same angle
  // wrapped into (−π, π], and as accurate.
  q = atan2_of(sq, cq);
  return DeltaStatus::kOk;
}

}  // namespace detail

//! q = IK(P), elbow-out branch (q = 0 at home). Checks reachability only: the inverse
//! kinematics exists at singular poses. kNotFinite, kOutOfReach, else kOk.
template <class T>
DeltaStatus inverse_kinematics(const DeltaParams& p, const Vec3T<T>& P, Vec3T<T>& q) noexcept {
  if (!detail::all_finite(P)) return DeltaStatus::kNotFinite;
  Vec3T<T> out, c, s;
  for (int i = 0; i < 3; ++i) {
    const DeltaStatus st = detail::chain_inverse(p, P, i, out[i], c[i], s[i]);
    if (st != DeltaStatus::kOk) return st;
  }
  q = out;
  return DeltaStatus::kOk;
}

//! |det A| / ∏ ‖A_i‖ ∈ [0, 1]: 1 with the forearms orthogonal, 0 at a parallel singularity.
template <class T>
double parallel_conditioning(const Mat3T<T>& A) noexcept {
  Mat3d Av;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) Av(r, c) = detail::value_of(A(r, c));
  const double norms = Av.row(0).norm() * Av.row(1).norm() * Av.row(2).norm();
  return norms > 0.0 ? std::abs(Av.determinant()) / norms : 0.0;
}

namespace detail {

//! Rows of A and B at a pose whose joint angles (and their cos, sin) are known; then the
//! serial and parallel tests. Shared by geometry() (q from IK) and forward kinematics
//! (q given).
template <class T>
DeltaStatus fill_geometry(const DeltaParams& p, const Vec3T<T>& P, DeltaGeometry<T>& g) noexcept {
  const double La = p.arm_length;
  for (int i = 0; i < 3; ++i) {
    const double cu = kChainCos[i], su = kChainSin[i];
    const T& cq = g.cos_q[i];
    const T& sq = g.sin_q[i];
    // B_i = (R_b + L_a cos q) u_i − L_a sin q e_z, so n_i = P + R_e u_i − B_i:
    const T radial = p.platform_radius - p.base_radius - La * cq;
    Vec3T<T>& n = g.n[i];
    n[0] = P[0] + radial * cu;
    n[1] = P[1] + radial * su;
    n[2] = P[2] + La * sq;
    Vec3T<T>& dB = g.dB[i];
    dB[0] = -La * sq * cu;
    dB[1] = -La * sq * su;
    dB[2] = -La * cq;
    Vec3T<T>& ddB = g.ddB[i];
    ddB[0] = -La * cq * cu;
    ddB[1] = -La * cq * su;
    ddB[2] = La * sq;
    g.A.row(i) = n.transpose();
    g.b[i] = n.dot(dB);
    if (std::abs(value_of(g.b[i])) < kSerialSingularityTol * La * p.forearm_length) {
      return DeltaStatus::kSerialSingularity;
    }
  }
  if (!(parallel_conditioning(g.A) >= kParallelSingularityTol)) return DeltaStatus::kParallelSingularity;
  return DeltaStatus::kOk;
}

}  // namespace detail

//! Inverse kinematics and the pieces of J_m = B⁻¹ A at pose P, with the singularity tests.
//! kNotFinite, kOutOfReach, kSerialSingularity, kParallelSingularity, else kOk. g is a
//! workspace: on any other status than kOk its contents are partial and must not be used.
template <class T>
DeltaStatus geometry(const DeltaParams& p, const Vec3T<T>& P, DeltaGeometry<T>& g) noexcept {
  if (!detail::all_finite(P)) return DeltaStatus::kNotFinite;
  for (int i = 0; i < 3; ++i) {
    const DeltaStatus st = detail::chain_inverse(p, P, i, g.q[i], g.cos_q[i], g.sin_q[i]);
    if (st != DeltaStatus::kOk) return st;
  }
  return detail::fill_geometry(p, P, g);
}

//! P = FK(q), the lower (z < 0 side) intersection of the three spheres of radius L_b about
//! c_i = B_i(q_i) − R_e u_i (docs/delta.md §2.2), in closed form by trilateration in the
//! frame of the centres. kNotFinite; kCollinearCentres (no plane through the centres);
//! kNoIntersection (the joint angles admit no pose); kParallelSingularity when the two
//! intersections merge (h < kAssemblyModeTol · L_b) or at the pose found, as kSerialSingularity.
template <class T>
DeltaStatus forward_kinematics(const DeltaParams& p, const Vec3T<T>& q, Vec3T<T>& P) noexcept {
  using std::cos;
  using std::sin;
  using std::sqrt;
  if (!detail::all_finite(q)) return DeltaStatus::kNotFinite;
  DeltaGeometry<T> g;
  std::array<Vec3T<T>, 3> c;
  for (int i = 0; i < 3; ++i) {
    g.q[i] = q[i];
    g.cos_q[i] = cos(q[i]);
    g.sin_q[i] = sin(q[i]);
    const T radial = p.base_radius - p.platform_radius + p.arm_length * g.cos_q[i];
    c[i] = Vec3T<T>(radial * kChainCos[i], radial * kChainSin[i], -p.arm_length * g.sin_q[i]);
  }
  // Frame: e_x along c_1 − c_0, e_y in the centres' plane, e_z normal to it. Equal radii put
  // the solution at x = d/2, and y from the third sphere; ±h along e_z are the two poses.
  Vec3T<T> ex = c[1] - c[0];
  const T d = sqrt(ex.squaredNorm());
  const Vec3T<T> v = c[2] - c[0];
  const double spread = detail::value_of(d) + std::sqrt(detail::value_of(v.squaredNorm()));
  if (!(detail::value_of(d) > kCollinearTol * spread)) return DeltaStatus::kCollinearCentres;
  ex /= d;
  const T i_ = ex.dot(v);
  Vec3T<T> ey = v - i_ * ex;
  const T j = sqrt(ey.squaredNorm());
  if (!(detail::value_of(j) > kCollinearTol * spread)) return DeltaStatus::kCollinearCentres;
  ey /= j;
  const Vec3T<T> ez = ex.cross(ey);
  const T x = 0.5 * d;
  const T y = (i_ * i_ + j * j - i_ * d) / (2.0 * j);
  const T h2 = p.forearm_length * p.forearm_length - x * x - y * y;
  if (detail::value_of(h2) < 0.0) return DeltaStatus::kNoIntersection;
  // h → 0: the two poses merge, a parallel singularity (and √ has no derivative at 0).
  const double h_min = kAssemblyModeTol * p.forearm_length;
  if (!(detail::value_of(h2) > h_min * h_min)) return DeltaStatus::kParallelSingularity;
  const T h = sqrt(h2);
  const double side = detail::value_of(ez[2]) > 0.0 ? -1.0 : 1.0;  // the lower of the two
  const Vec3T<T> out = c[0] + x * ex + y * ey + (side * h) * ez;
  const DeltaStatus st = detail::fill_geometry(p, out, g);
  if (st != DeltaStatus::kOk) return st;
  if (!detail::all_finite(out)) return DeltaStatus::kNotFinite;
  P = out;
  return DeltaStatus::kOk;
}

//! J_m = B⁻¹ A from a geometry that passed its tests (B_ii bounded away from 0).
template <class T>
Mat3T<T> jacobian_from(const DeltaGeometry<T>& g) noexcept {
  Mat3T<T> Jm;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Jm(i, j) = g.A(i, j) / g.b[i];
  return Jm;
}

//! J̇_m Ẋ = B⁻¹ (Ȧ Ẋ − Ḃ q̇) with q̇ = J_m Ẋ: from d/dt of A Ẋ = B q̇, with ṅ_i = Ẋ − ∂B_i q̇_i,
//! (Ȧ Ẋ)_i = ṅ_i·Ẋ and Ḃ_ii = ṅ_i·∂B_i + n_i·∂²B_i q̇_i. Then q̈ = J_m Ẍ + J̇_m Ẋ.
template <class T>
Vec3T<T> jdot_xdot_from(const DeltaGeometry<T>& g, const Vec3T<T>& Xd, const Vec3T<T>& qd) noexcept {
  Vec3T<T> out;
  for (int i = 0; i < 3; ++i) {
    const Vec3T<T> ndot = Xd - g.dB[i] * qd[i];
    const T AdotXd = ndot.dot(Xd);
    const T Bdot = ndot.dot(g.dB[i]) + g.n[i].dot(g.ddB[i]) * qd[i];
    out[i] = (AdotXd - Bdot * qd[i]) / g.b[i];
  }
  return out;
}

//! The inverse Jacobian J_m (q̇ = J_m Ẋ) at pose P; the statuses of geometry().
template <class T>
DeltaStatus inverse_jacobian(const DeltaParams& p, const Vec3T<T>& P, Mat3T<T>& Jm) noexcept {
  DeltaGeometry<T> g;
  const DeltaStatus st = geometry(p, P, g);
  if (st != DeltaStatus::kOk) return st;
  Jm = jacobian_from(g);
  return DeltaStatus::kOk;
}

//! J̇_m Ẋ at (P, Ẋ); the statuses of geometry(), or kNotFinite for Ẋ.
template <class T>
DeltaStatus jdot_xdot(const DeltaParams& p, const Vec3T<T>& P, const Vec3T<T>& Xd, Vec3T<T>& out) noexcept {
  if (!detail::all_finite(Xd)) return DeltaStatus::kNotFinite;
  DeltaGeometry<T> g;
  const DeltaStatus st = geometry(p, P, g);
  if (st != DeltaStatus::kOk) return st;
  const Vec3T<T> qd = jacobian_from(g) * Xd;
  const Vec3T<T> result = jdot_xdot_from(g, Xd, qd);
  if (!detail::all_finite(result)) return DeltaStatus::kNotFinite;
  out = result;
  return DeltaStatus::kOk;
}

namespace detail {

//! A⁻¹ by the cross products of A's rows (columns a₁×a₂, a₂×a₀, a₀×a₁ over det A): exact
//! for AD scalars, and fine here because the parallel test has bounded det A away from 0.
template <class T>
Mat3T<T> inverse3(const Mat3T<T>& A) noexcept {
  const Vec3T<T> a0 = A.row(0).transpose(), a1 = A.row(1).transpose(), a2 = A.row(2).transpose();
  const Vec3T<T> c0 = a1.cross(a2), c1 = a2.cross(a0), c2 = a0.cross(a1);
  const T det = a0.dot(c0);
  Mat3T<T> inv;
  inv.col(0) = c0 / det;
  inv.col(1) = c1 / det;
  inv.col(2) = c2 / det;
  return inv;
}

}  // namespace detail

//! Ẋ from the joint rates at pose P: A Ẋ = B q̇ solved for Ẋ (what a measured state needs).
template <class T>
DeltaStatus cartesian_velocity(const DeltaParams& p, const Vec3T<T>& P, const Vec3T<T>& qd, Vec3T<T>& Xd) noexcept {
  if (!detail::all_finite(qd)) return DeltaStatus::kNotFinite;
  DeltaGeometry<T> g;
  const DeltaStatus st = geometry(p, P, g);
  if (st != DeltaStatus::kOk) return st;
  const Vec3T<T> result = detail::inverse3(g.A) * g.b.cwiseProduct(qd);
  if (!detail::all_finite(result)) return DeltaStatus::kNotFinite;
  Xd = result;
  return DeltaStatus::kOk;
}

}  // namespace veloce::delta
