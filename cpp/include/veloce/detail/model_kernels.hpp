#pragma once
//! Scalar-generic kernels of the VELOCE model (docs/model.md §2–3).
//!
//! Templated on the scalar so that the same code serves the double-precision model and
//! the NMPC predictor, which runs it on forward-mode automatic-differentiation scalars
//! (Eigen::AutoDiffScalar with a fixed-size derivative vector, so still no heap).
//! Status checks look at values only.

#include <array>
#include <cmath>
#include <limits>
#include <type_traits>

#include <Eigen/LU>

#include <veloce/detail/dense_linear_algebra.hpp>
#include <veloce/params.hpp>
#include <veloce/status.hpp>
#include <veloce/types.hpp>

namespace Eigen {
template <typename DerivativeType>
class AutoDiffScalar;
}  // namespace Eigen

namespace veloce {

//! Numbers derived once from Params; everything a kernel needs, in plain doubles.
struct ModelConstants {
  std::array<double, 4> cos_theta{};  //!< w_i x component
  std::array<double, 4> sin_theta{};  //!< w_i y component
  std::array<double, 4> delta{};      //!< 1 for chains driving the upper part, else 0
  double R = 0, La = 0, Lf = 0, r = 0;
  double k = 0;       //!< screw lead / 2π [m/rad]
  double h0 = 0;      //!< upper part offset [m]
  double m_sum = 0;   //!< total plate mass incl. forearm halves and payload [kg]
  double m_up = 0;    //!< mass that rides the screw [kg]
  double I_tot = 0;   //!< per-actuator inertia I_act + I_arm + La^2 Mf/2 [kg m^2]
  double I_tool = 0;  //!< tool inertia about z [kg m^2]
  double g = 0;       //!< gravity [m/s^2]
  double gq = 0;      //!< (La Mf/2 + m_arm r_G) g: G_q,i = -gq cos q_i [N m]
  Mat4 M_tot = Mat4::Zero();  //!< constant plate mass matrix in X coordinates
  Vec4 G_X = Vec4::Zero();    //!< constant gravity force on the plate in X coordinates

  static ModelConstants from(const Params& p);
};

//! Relative tolerances of the singularity tests (see docs/model.md).
constexpr double kSerialSingularityTol = 1e-6;    //!< |n_i . dB_i| / (La Lf)
constexpr double kParallelSingularityTol = 1e-9;  //!< |det A| / prod of row norms of A

namespace detail {

// atan2 for both scalars. Eigen's own AutoDiffScalar atan2 returns a heap-allocated
// dynamic derivative, so the AD overload here keeps the caller's fixed-capacity type.
inline double atan2_of(double y, double x) { return std::atan2(y, x); }
template <class Der>
Eigen::AutoDiffScalar<Der> atan2_of(const Eigen::AutoDiffScalar<Der>& y, const Eigen::AutoDiffScalar<Der>& x) {
  const double vy = y.value(), vx = x.value();
  const double inv = 1.0 / (vx * vx + vy * vy);
  return Eigen::AutoDiffScalar<Der>(std::atan2(vy, vx), (vx * inv) * y.derivatives() - (vy * inv) * x.derivatives());
}

//! Per-chain geometry at a pose X: joint angles, rows of A, diagonal of B, and the vectors
//! both the Jacobian and its derivative are built from.
template <class S>
struct ChainGeometry {
  Vec4T<S> q;                     //!< joint angles (inverse kinematics)
  Vec4T<S> cos_q, sin_q;          //!< cos q_i, sin q_i
  Mat4T<S> A;                     //!< A row i = n_i^T S_i
  Vec4T<S> b;                     //!< B_ii = n_i^T dB_i/dq_i
  std::array<Vec3T<S>, 4> n;      //!< n_i = C_i - B_i (forearm vector)
  std::array<Vec3T<S>, 4> dB;     //!< dB_i/dq_i
  std::array<Vec3T<S>, 4> ddB;    //!< d^2B_i/dq_i^2
};

//! The serial-singularity test of one chain: |B_ii| = |n_i . dB_i| >= kSerialSingularityTol La Lf.
inline bool serial_regular(const ModelConstants& c, double b_ii) noexcept {
  return !(std::abs(b_ii) < kSerialSingularityTol * c.La * c.Lf);
}

//! Inverse kinematics and the pieces of J_m = B^-1 A at pose X (docs/model.md §2). With
//! kJointAngles false the angles q themselves are not computed (out.q is left NaN): the
//! dynamics need only their cosines and sines, and the atan2 was a third of this function.
//! That variant (the controllers' dynamics, nmpc_prediction.hpp) also divides by ρ once per
//! chain and multiplies, where the angles' variant (the plant, the inverse kinematics) keeps
//! three divisions: the same values to rounding, a third of the divisions' latency.
template <class S, bool kJointAngles = true>
ModelStatus chain_geometry(const ModelConstants& c, const Vec4T<S>& X, ChainGeometry<S>& out) {
  using std::sqrt;
  for (int i = 0; i < 4; ++i) {
    if (!std::isfinite(value_of(X[i]))) return ModelStatus::kNotFinite;
  }
  for (int i = 0; i < 4; ++i) {
    const double cw = c.cos_theta[i], sw = c.sin_theta[i];
    // D_i = C_i - A_i, C_i = (x, y, z) + r w_i + δ_i (h0 + k α) e_z, A_i = R w_i
    Vec3T<S> D;
    D[0] = X[0] + (c.r - c.R) * cw;
    D[1] = X[1] + (c.r - c.R) * sw;
    D[2] = X[2] + c.delta[i] * (c.h0 + c.k * X[3]);
    const S Dw = D[0] * cw + D[1] * sw;
    const S E = -2.0 * c.La * Dw;
    const S F = 2.0 * c.La * D[2];
    const S G = D.squaredNorm() + c.La * c.La - c.Lf * c.Lf;
    const S rho = sqrt(E * E + F * F);
    const double rho_v = value_of(rho);
    if (!(rho_v > 0.0) || std::abs(value_of(G)) >= rho_v) return ModelStatus::kOutOfReach;
    // q = φ + ψ with φ = atan2(F, E), ψ = acos(−G/ρ). Its cosine and sine follow from the
    // angle-sum identities, and q itself from one atan2 of them: one transcendental call
    // per chain instead of four (atan2, acos, sin, cos). q ∈ (−π, π] holds on this branch.
    S cpsi, cphi, sphi;
    if constexpr (kJointAngles) {
      cpsi = -G / rho;
      cphi = E / rho;
      sphi = F / rho;
    } else {
      const S inv_rho = 1.0 / rho;
      cpsi = -G * inv_rho;
      cphi = E * inv_rho;
      sphi = F * inv_rho;
    }
    const S spsi = sqrt(1.0 - cpsi * cpsi);
    const S cq = cphi * cpsi - sphi * spsi;
    const S sq = sphi * cpsi + cphi * spsi;
    if constexpr (kJointAngles) {
      out.q[i] = atan2_of(sq, cq);
    } else {
      out.q[i] = S(std::numeric_limits<double>::quiet_NaN());
    }
    out.cos_q[i] = cq;
    out.sin_q[i] = sq;
    // B_i = A_i + La (cos q w - sin q e_z); n_i = C_i - B_i = D_i - La (cos q w - sin q e_z)
    Vec3T<S>& n = out.n[i];
    n[0] = D[0] - c.La * cq * cw;
    n[1] = D[1] - c.La * cq * sw;
    n[2] = D[2] + c.La * sq;
    Vec3T<S>& dB = out.dB[i];
    dB[0] = -c.La * sq * cw;
    dB[1] = -c.La * sq * sw;
    dB[2] = -c.La * cq;
    Vec3T<S>& ddB = out.ddB[i];
    ddB[0] = -c.La * cq * cw;
    ddB[1] = -c.La * cq * sw;
    ddB[2] = c.La * sq;
    out.A(i, 0) = n[0];
    out.A(i, 1) = n[1];
    out.A(i, 2) = n[2];
    out.A(i, 3) = c.delta[i] * c.k * n[2];
    out.b[i] = n.dot(dB);
    if (!serial_regular(c, value_of(out.b[i]))) return ModelStatus::kSerialSingularity;
  }
  return ModelStatus::kOk;
}

//! J_m = B^-1 A, q̇ = J_m Ẋ. kReciprocal: one division per row and four products (the
//! controllers' dynamics; the plant keeps the sixteen divisions, its rounding unchanged).
template <class S, bool kReciprocal = false>
void jacobian_from(const ChainGeometry<S>& geo, Mat4T<S>& Jm, Vec4T<S>* inv_b = nullptr) {
  for (int i = 0; i < 4; ++i) {
    if constexpr (kReciprocal) {
      const S r = 1.0 / geo.b[i];
      if (inv_b != nullptr) (*inv_b)[i] = r;
      for (int j = 0; j < 4; ++j) Jm(i, j) = geo.A(i, j) * r;
    } else {
      for (int j = 0; j < 4; ++j) Jm(i, j) = geo.A(i, j) / geo.b[i];
    }
  }
}

//! The parallel-singularity test, the one of the library (the model, its forward kinematics and
//! the plant): |det A| / prod ||A_i|| >= kParallelSingularityTol, compared squared (no square
//! roots); below it the plate loses a DOF. det is A's determinant, from whichever factors the
//! caller holds (forward kinematics: its LU).
inline bool parallel_regular(const Mat4& A, double det) noexcept {
  double norms2 = 1.0;
  for (int i = 0; i < 4; ++i) norms2 *= A.row(i).squaredNorm();
  return det * det >= kParallelSingularityTol * kParallelSingularityTol * norms2 && norms2 > 0.0;
}

inline bool parallel_regular(const Mat4& A) noexcept { return parallel_regular(A, A.determinant()); }

//! chain_geometry at a regular pose: both singularity tests (Model::geometry, the plant's
//! dynamics). Out of reach, singular or not finite: the status says which.
inline ModelStatus regular_chain_geometry(const ModelConstants& c, const Vec4& X, ChainGeometry<double>& geo) noexcept {
  const ModelStatus s = chain_geometry(c, X, geo);
  if (s != ModelStatus::kOk) return s;
  return parallel_regular(geo.A) ? ModelStatus::kOk : ModelStatus::kParallelSingularity;
}

//! J̇_m Ẋ = B^-1 (Ȧ Ẋ - Ḃ q̇) (docs/model.md §2), given q̇ = J_m Ẋ.
//! inv_b: the reciprocals of B's diagonal when the caller has them (products, not divisions).
template <class S>
void jdot_xdot_from(const ModelConstants& c, const ChainGeometry<S>& geo, const Vec4T<S>& Xd,
                    const Vec4T<S>& qd, Vec4T<S>& out, const Vec4T<S>* inv_b = nullptr) {
  for (int i = 0; i < 4; ++i) {
    Vec3T<S> SXd;  // S_i Ẋ: velocity of the plate joint C_i
    SXd[0] = Xd[0];
    SXd[1] = Xd[1];
    SXd[2] = Xd[2] + c.delta[i] * c.k * Xd[3];
    const Vec3T<S> ndot = SXd - geo.dB[i] * qd[i];
    const S AdotXd = ndot.dot(SXd);
    const S Bdot = ndot.dot(geo.dB[i]) + geo.n[i].dot(geo.ddB[i]) * qd[i];
    if (inv_b != nullptr) {
      out[i] = (AdotXd - Bdot * qd[i]) * (*inv_b)[i];
    } else {
      out[i] = (AdotXd - Bdot * qd[i]) / geo.b[i];
    }
  }
}

//! What Model's joint-space functions start from at a regular pose X moving with Ẋ.
struct VelocityKinematics {
  ChainGeometry<double> geo;  //!< regular_chain_geometry at X
  Mat4 Jm;                    //!< J_m = B⁻¹ A
  Vec4 qd;                    //!< q̇ = J_m Ẋ
  Vec4 jdot_xd;               //!< J̇_m Ẋ
};

//! The geometry at X (both singularity tests), J_m, q̇ and J̇_m Ẋ; Ẋ not finite: kNotFinite.
inline ModelStatus velocity_kinematics(const ModelConstants& c, const Vec4& X, const Vec4& Xd,
                                       VelocityKinematics& k) noexcept {
  if (!Xd.allFinite()) return ModelStatus::kNotFinite;
  const ModelStatus s = regular_chain_geometry(c, X, k.geo);
  if (s != ModelStatus::kOk) return s;
  jacobian_from(k.geo, k.Jm);
  k.qd.noalias() = k.Jm * Xd;
  jdot_xdot_from(c, k.geo, Xd, k.qd, k.jdot_xd);
  return ModelStatus::kOk;
}

//! Cartesian dynamics split as M_c Ẍ = J_m^T Γ + h (docs/model.md §3):
//! M_c = M_tot + I_tot J_m^T J_m,  h = -J_m^T (I_tot J̇_m Ẋ + G_q) - G_X.
template <class S>
struct CartesianTerms {
  Vec4T<S> qd;        //!< q̇ = J_m Ẋ
  Mat4T<S> Jm;        //!< inverse Jacobian
  Vec4T<S> jdot_xd;   //!< J̇_m Ẋ
  Mat4T<S> L;         //!< Cholesky factor of M_c
  Vec4T<S> h;         //!< drift force
};

//! kReciprocal: J_m by jacobian_from<S, true> (the controllers' dynamics).
template <class S, bool kReciprocal = false>
ModelStatus cartesian_terms(const ModelConstants& c, const ChainGeometry<S>& geo,
                            const Vec4T<S>& Xd, CartesianTerms<S>& t) {
  Vec4T<S> inv_b;
  jacobian_from<S, kReciprocal>(geo, t.Jm, kReciprocal ? &inv_b : nullptr);
  t.qd.noalias() = t.Jm * Xd;
  jdot_xdot_from(c, geo, Xd, t.qd, t.jdot_xd, kReciprocal ? &inv_b : nullptr);
  if constexpr (std::is_same_v<S, double>) {
    // On doubles Eigen's fixed-size products vectorize.
    Mat4 Mc = t.Jm.transpose() * t.Jm;
    Mc *= c.I_tot;
    Mc += c.M_tot;
    if (!cholesky4(Mc, t.L)) return ModelStatus::kParallelSingularity;
    Vec4 joint_bias;
    for (int i = 0; i < 4; ++i) joint_bias[i] = c.I_tot * t.jdot_xd[i] - c.gq * geo.cos_q[i];
    t.h.noalias() = -(t.Jm.transpose() * joint_bias);
    t.h -= c.G_X;
    return ModelStatus::kOk;
  }
  // Plain loops rather than Eigen products: on AD scalars the expression templates cost more
  // than the arithmetic, and M_c is symmetric (10 entries, not 16).
  Mat4T<S> Mc;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j <= i; ++j) {
      S v = t.Jm(0, i) * t.Jm(0, j);
      for (int k = 1; k < 4; ++k) v += t.Jm(k, i) * t.Jm(k, j);
      Mc(i, j) = c.I_tot * v + c.M_tot(i, j);
      if (j < i) Mc(j, i) = Mc(i, j);
    }
  }
  if (!cholesky4(Mc, t.L)) return ModelStatus::kParallelSingularity;
  Vec4T<S> joint_bias;
  for (int i = 0; i < 4; ++i) joint_bias[i] = c.I_tot * t.jdot_xd[i] - c.gq * geo.cos_q[i];
  for (int j = 0; j < 4; ++j) {
    S v = t.Jm(0, j) * joint_bias[0];
    for (int k = 1; k < 4; ++k) v += t.Jm(k, j) * joint_bias[k];
    t.h[j] = -v - c.G_X[j];
  }
  return ModelStatus::kOk;
}

//! Ẍ from the terms and a joint torque Γ.
template <class S, class TauVec>
void cartesian_acceleration(const CartesianTerms<S>& t, const TauVec& tau, Vec4T<S>& Xdd) {
  if constexpr (std::is_same_v<S, double>) {
    Xdd.noalias() = t.Jm.transpose() * tau;
    Xdd += t.h;
    cholesky4_solve(t.L, Xdd);
    return;
  }
  for (int j = 0; j < 4; ++j) {
    S v = t.h[j] + t.Jm(0, j) * tau[0];
    for (int k = 1; k < 4; ++k) v += t.Jm(k, j) * tau[k];
    Xdd[j] = v;
  }
  cholesky4_solve(t.L, Xdd);
}

}  // namespace detail
}  // namespace veloce
