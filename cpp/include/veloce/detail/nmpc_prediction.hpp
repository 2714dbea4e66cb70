#pragma once
//! Pieces every NMPC problem of veloce-rt shares (docs/controllers.md, docs/nlopt.md): the filtered
//! reference of eq. (5) on the prediction grid, the input-affine acceleration at the measured
//! state, and one prediction step of the Cartesian model
//! under Sat(Γ_NMPC + Γ_PD) (eq. 13), generic in the scalar so that it runs on doubles and on
//! forward-mode automatic-differentiation scalars alike.
//!
//! Both problems (nmpc_problem.cpp, classical_nmpc_problem.cpp) take the input-affine
//! acceleration and the prediction step from here, and the cost's weights and move suppression
//! from cost.hpp. The parameterized problem samples its targets itself: it evaluates the
//! reference feedforward at the same points and keeps its N_p = 1 quadratic form beside them.

#include <algorithm>
#include <array>
#include <cmath>

#include <veloce/cost.hpp>
#include <veloce/detail/model_kernels.hpp>
#include <veloce/nmpc_problem.hpp>
#include <veloce/parameterization.hpp>
#include <veloce/pd_controller.hpp>
#include <veloce/reference.hpp>
#include <veloce/types.hpp>

namespace veloce::detail {

//! The reference over the horizon as the cost sees it (eq. 5), sampled once per step.
struct NmpcTargets {
  ReferenceSample now;                              //!< the reference at the step's time t
  std::array<Vec4, kMaxHorizon + 1> pose{};         //!< Y_f(i) − X(k), i = 1..N_p (a displacement)
  Vec4 velocity = Vec4::Zero();                     //!< Ẏ_f(N_p)
  std::array<Vec4, kMaxHorizon> ref_q{}, ref_qd{};  //!< joint reference at i = 1..N_p−1 (predicted PD)
};

//! Eq. (5): Y_f(i) = Y_d(t + i h) + e^{−3 h i / t_r} (Y(k) − Y_d(k)) for the pose, and the same
//! filter on the velocity at N_p. The pose targets are stored relative to X(k): the prediction
//! moves the pose by ~h²Ẍ, far below the pose itself, so the cost works on displacements and
//! stays free of cancellation (as nmpc_problem.cpp does). The joint reference is sampled only
//! where the predicted PD term uses it (pd_in_prediction, i < N_p).
inline void sample_targets(const NmpcCostSettings& cost, double h, const Vec4& X, const Vec4& Xd,
                           const Reference& reference, double t, NmpcTargets& out) noexcept {
  out.now = reference.sample_without_qdd(t);  // the PD term needs q and q̇ only
  const int n = cost.horizon;
  const Vec4 pose_error = X - out.now.X;
  const Vec4 velocity_error = Xd - out.now.Xd;
  for (int i = 1; i <= n; ++i) {
    const double decay = std::exp(-3.0 * i * h / cost.settling_time);
    const bool need_joint = cost.pd_in_prediction && i < n;
    const ReferenceSample r =
        need_joint ? reference.sample_without_qdd(t + i * h) : reference.sample_cartesian(t + i * h);
    if (need_joint) {
      out.ref_q[i] = r.q;
      out.ref_qd[i] = r.qd;
    }
    out.pose[i] = (r.X - X) + decay * pose_error;
    if (i == n) out.velocity = r.Xd + decay * velocity_error;
  }
}

//! Ẍ = a + B Γ at (X, Ẋ): a = M_c⁻¹ h (drift, without any offset), B = M_c⁻¹ J_mᵀ; and the joint
//! velocity q̇ = J_m Ẋ of the state.
inline ModelStatus input_affine_acceleration(const ModelConstants& mc, const Vec4& X, const Vec4& Xd, Vec4& a,
                                             Mat4& B, Vec4& qd) noexcept {
  ChainGeometry<double> geo;
  ModelStatus s = chain_geometry<double, false>(mc, X, geo);  // cos q, sin q suffice: no atan2
  if (s != ModelStatus::kOk) return s;
  CartesianTerms<double> terms;
  s = cartesian_terms<double, true>(mc, geo, Xd, terms);
  if (s != ModelStatus::kOk) return s;
  // M_c [B a] = [J_mᵀ h]: the five right-hand sides in one forward and one backward
  // substitution, with the reciprocals of L's diagonal (4 divisions instead of 40: on the
  // N_p = 1 step the divisions' latency, not their count, was the cost).
  const Mat4& L = terms.L;
  const Vec4 inv = L.diagonal().cwiseInverse();
  Eigen::Matrix<double, 4, 5> R;
  R.leftCols<4>() = terms.Jm.transpose();
  R.col(4) = terms.h;
#pragma GCC unroll 4
  for (int i = 0; i < 4; ++i) {
#pragma GCC unroll 4
    for (int k = 0; k < i; ++k) R.row(i) -= L(i, k) * R.row(k);
    R.row(i) *= inv[i];
  }
#pragma GCC unroll 4
  for (int i = 3; i >= 0; --i) {
#pragma GCC unroll 4
    for (int k = i + 1; k < 4; ++k) R.row(i) -= L(k, i) * R.row(k);
    R.row(i) *= inv[i];
  }
  B = R.leftCols<4>();
  a = R.col(4);
  qd = terms.qd;
  return ModelStatus::kOk;
}

//! Sat to [−limit, limit]; a saturated value carries no derivative (the one-sided derivative of
//! the active branch, as in nmpc_problem.cpp).
template <class S>
S saturate_scalar(const S& x, double limit) {
  if (value_of(x) > limit) return S(limit);
  if (value_of(x) < -limit) return S(-limit);
  return x;
}

//! One prediction step of length h from (X(k) + D, V) under the NMPC torque gamma (within its own
//! bound), D the displacement from the pose X(k) the prediction starts at: the joint torque is
//! Sat(Γ_NMPC + Γ_PD(predicted joint state) [+ Γ_ff]) (eq. 13; Γ_PD only when pd_in_prediction,
//! Γ_ff only when a feedforward is given; unsaturated, when given, receives the argument of Sat),
//! Ẍ = M_c⁻¹ (J_mᵀ Γ + h) + offset, and
//!   D⁺ = D + h V + ½h² Ẍ,   V⁺ = V + h Ẍ   (exact for a constant acceleration over the step).
template <class S>
ModelStatus predict_step(const ModelConstants& mc, const PdSettings& pd, bool pd_in_prediction, const Vec4& ref_q,
                         const Vec4& ref_qd, const Vec4& offset, double h, const Vec4& origin,
                         const Vec4T<S>& gamma, Vec4T<S>& D, Vec4T<S>& V, const Vec4* feedforward = nullptr,
                         Vec4T<S>* unsaturated = nullptr) {
  Vec4T<S> X;
  for (int r = 0; r < 4; ++r) X[r] = D[r] + origin[r];
  ChainGeometry<S> geo;
  ModelStatus s = chain_geometry(mc, X, geo);
  if (s != ModelStatus::kOk) return s;
  CartesianTerms<S> terms;
  s = cartesian_terms(mc, geo, V, terms);
  if (s != ModelStatus::kOk) return s;
  Vec4T<S> tau;
  for (int j = 0; j < 4; ++j) {
    S total = gamma[j];
    if (pd_in_prediction) total += pd.kp * (ref_q[j] - geo.q[j]) + pd.kd * (ref_qd[j] - terms.qd[j]);
    if (feedforward != nullptr) total += (*feedforward)[j];
    if (unsaturated != nullptr) (*unsaturated)[j] = total;
    tau[j] = saturate_scalar(total, pd.torque_limit);
  }
  Vec4T<S> acc;
  cartesian_acceleration(terms, tau, acc);
  const double half_h2 = 0.5 * h * h;
  for (int r = 0; r < 4; ++r) {
    acc[r] += offset[r];
    D[r] += h * V[r] + half_h2 * acc[r];
    V[r] += h * acc[r];
  }
  return ModelStatus::kOk;
}

}  // namespace veloce::detail
