#pragma once
//! Pieces every NMPC problem of veloce-rt shares (docs/controllers.md, docs/nlopt.md): the
//! filtered reference of eq. (5) on the prediction grid, the state a step is prepared at (the
//! input-affine acceleration at the measured state, the PD and feedforward torques of step 0),
//! the first prediction step from it, the box of the first move, and one later prediction step of
//! the Cartesian model under Sat(Γ_NMPC + Γ_PD) (eq. 13), generic in the scalar so that it runs on
//! doubles and on forward-mode automatic-differentiation scalars alike.
//!
//! Both problems (nmpc_problem.cpp, classical_nmpc_problem.cpp) prepare a step from here and
//! take the cost's weights and move suppression from cost.hpp; what differs between them is the
//! decision, its derivatives and the parameterized problem's N_p = 1 quadratic form.

#include <algorithm>
#include <array>
#include <cmath>

#include <veloce/controller.hpp>
#include <veloce/cost.hpp>
#include <veloce/detail/model_kernels.hpp>
#include <veloce/model.hpp>
#include <veloce/pd_controller.hpp>
#include <veloce/reference.hpp>
#include <veloce/types.hpp>

namespace veloce::detail {

//! e^{−3 h i / t_r} for i = 0..N_p: the decay of eq. (5) on the prediction grid. Fixed by the
//! settings, so each problem computes it once, at construction.
using FilterDecay = std::array<double, kMaxHorizon + 1>;

//! The FilterDecay of the settings' horizon, prediction step h and settling time t_r.
inline FilterDecay filter_decay(const NmpcCostSettings& cost, double h) noexcept {
  FilterDecay decay{};
  for (int i = 0; i <= cost.horizon; ++i) decay[i] = std::exp(-3.0 * i * h / cost.settling_time);
  return decay;
}

//! The reference over the horizon as the cost sees it (eq. 5), sampled once per step.
struct NmpcTargets {
  ReferenceSample now;                              //!< the reference at the step's time t
  std::array<Vec4, kMaxHorizon + 1> pose;           //!< Y_f(i) − X(k), i = 1..N_p (a displacement)
  Vec4 velocity;                                    //!< Ẏ_f(N_p)
  std::array<Vec4, kMaxHorizon> ref_q, ref_qd;      //!< joint reference at i = 1..N_p−1 (predicted PD)
  std::array<Vec4, kMaxHorizon> feedforward;        //!< Γ_ff(i), i = 0..N_p−1, when sampled (else zero)

  NmpcTargets() noexcept {  // Eigen leaves fixed-size vectors uninitialized
    for (Vec4& v : pose) v.setZero();
    for (int i = 0; i < kMaxHorizon; ++i) {
      ref_q[i].setZero();
      ref_qd[i].setZero();
      feedforward[i].setZero();
    }
    velocity.setZero();
  }
};

//! Eq. (5): Y_f(i) = Y_d(t + i h) + e^{−3 h i / t_r} (Y(k) − Y_d(k)) for the pose, and the same
//! filter on the velocity at N_p. The pose targets are stored relative to X(k): the prediction
//! moves the pose by ~h²Ẍ, far below the pose itself, so the cost works on displacements and
//! stays free of cancellation. The joint reference is sampled only where the predicted PD term
//! uses it (pd_in_prediction, i < N_p). With a feedforward model, Γ_ff(i) is its inverse dynamics
//! at Y_d(t + i h), i = 0..N_p−1 (reference_feedforward); a failure there is the step's status.
inline ModelStatus sample_targets(const NmpcCostSettings& cost, double h, const FilterDecay& decay, const Vec4& X,
                                  const Vec4& Xd, const Reference& reference, double t,
                                  const Model* feedforward_model, NmpcTargets& out) noexcept {
  out.now = reference.sample_without_qdd(t);  // the PD term needs q and q̇ only
  const ReferenceSample& now = out.now;
  if (feedforward_model != nullptr) {
    const ModelStatus s = feedforward_model->inverse_dynamics(now.X, now.Xd, now.Xdd, out.feedforward[0]);
    if (s != ModelStatus::kOk) return s;
  }
  const int n = cost.horizon;
  const Vec4 pose_error = X - now.X;
  const Vec4 velocity_error = Xd - now.Xd;
  for (int i = 1; i <= n; ++i) {
    const bool need_joint = cost.pd_in_prediction && i < n;
    const ReferenceSample r =
        need_joint ? reference.sample_without_qdd(t + i * h) : reference.sample_cartesian(t + i * h);
    if (need_joint) {
      out.ref_q[i] = r.q;
      out.ref_qd[i] = r.qd;
    }
    if (feedforward_model != nullptr && i < n) {
      const ModelStatus s = feedforward_model->inverse_dynamics(r.X, r.Xd, r.Xdd, out.feedforward[i]);
      if (s != ModelStatus::kOk) return s;
    }
    out.pose[i] = (r.X - X) + decay[i] * pose_error;
    if (i == n) out.velocity = r.Xd + decay[i] * velocity_error;
  }
  return ModelStatus::kOk;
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
  Eigen::Matrix<double, 4, 5> R;
  R.leftCols<4>() = terms.Jm.transpose();
  R.col(4) = terms.h;
  cholesky4_solve_columns(terms.L, R);
  B = R.leftCols<4>();
  a = R.col(4);
  qd = terms.qd;
  return ModelStatus::kOk;
}

//! What a problem's prepare() records of the step's state, before any evaluation.
struct PreparedState {
  Vec4 X = Vec4::Zero();       //!< X(k), the pose the prediction starts from
  Vec4 Xd = Vec4::Zero();      //!< Ẋ(k)
  Vec4 last = Vec4::Zero();    //!< Γ_NMPC(k−1)
  Vec4 offset = Vec4::Zero();  //!< the acceleration offset over the whole prediction (the observer's)
  Vec4 a = Vec4::Zero();       //!< the model's Ẍ at zero torque, M_c⁻¹ h (without the offset)
  Vec4 drift = Vec4::Zero();   //!< the predicted Ẍ at zero torque: a + offset
  Mat4 B = Mat4::Zero();       //!< ∂Ẍ/∂Γ = M_c⁻¹ J_mᵀ
  Vec4 state_qd = Vec4::Zero();  //!< J_m(X) Ẋ of the state
  Vec4 pd_qd = Vec4::Zero();   //!< the joint velocity of the PD term at step 0 (PdVelocity)
  //! Every torque added to Γ_NMPC at step 0 (step0_torque): Γ_PD(k) and Γ_ff(0).
  Vec4 added_torque = Vec4::Zero();
};

//! The state part of prepare(): the measured state, Γ(k−1) and the offset, checked finite (else
//! kNotFinite), and the input-affine acceleration there (else the model's status); the PD
//! term's velocity is the state's J_m Ẋ (pd_from_state) or the drive's.
inline ModelStatus prepare_state(const ModelConstants& mc, const Vec4& X, const Vec4& Xd,
                                 const Measurement& measurement, const Vec4& last_torque,
                                 const Vec4& acceleration_offset, bool pd_from_state, PreparedState& out) noexcept {
  if (!X.allFinite() || !Xd.allFinite() || !last_torque.allFinite() || !acceleration_offset.allFinite()) {
    return ModelStatus::kNotFinite;
  }
  const ModelStatus s = input_affine_acceleration(mc, X, Xd, out.a, out.B, out.state_qd);
  if (s != ModelStatus::kOk) return s;
  out.X = X;
  out.Xd = Xd;
  out.last = last_torque;
  out.offset = acceleration_offset;
  out.drift = out.a + out.offset;
  out.pd_qd = pd_from_state ? out.state_qd : measurement.qd;
  return ModelStatus::kOk;
}

//! Sets state.added_torque: Γ_PD(k) of the measured joints against the reference now (when
//! pd_in_prediction), plus the sampled Γ_ff(0) (with_feedforward).
inline void step0_torque(const NmpcCostSettings& cost, const PdSettings& pd, const Measurement& measurement,
                         const NmpcTargets& targets, bool with_feedforward, PreparedState& state) noexcept {
  state.added_torque.setZero();
  if (cost.pd_in_prediction) {
    state.added_torque = pd_law(pd, measurement.q, state.pd_qd, targets.now.q, targets.now.qd);
  }
  if (with_feedforward) state.added_torque += targets.feedforward[0];
}

//! Step 0 of the prediction, from the prepared state under the joint torque tau (saturated):
//! X(1) − X(k) = h Ẋ + ½h² Ẍ and V(1) = Ẋ + h Ẍ with Ẍ = drift + B tau.
inline void first_step(const PreparedState& state, double h, const Vec4& tau, Vec4& X1, Vec4& V1) noexcept {
  const Vec4 Xdd = state.drift + state.B * tau;
  X1 = h * state.Xd + (0.5 * h * h) * Xdd;
  V1 = state.Xd + h * Xdd;
}

//! The unit box [−1, 1]^d of a decision whose first four entries are the first move, each of
//! them narrowed to [lo_j, hi_j]. When Γ(k−1) lies outside the limit (a setting changed), the
//! box is the move towards it as fast as allowed.
template <class Vector>
void first_move_box(int d, const Vec4& lo, const Vec4& hi, Vector& lower, Vector& upper) noexcept {
  lower = Vector::Constant(d, -1.0);
  upper = Vector::Constant(d, 1.0);
  for (int j = 0; j < 4; ++j) {
    lower[j] = std::min(std::max(lower[j], lo[j]), 1.0);
    upper[j] = std::max(std::min(upper[j], hi[j]), -1.0);
    if (lower[j] > upper[j]) lower[j] = upper[j];
  }
}

//! Sat to [−limit, limit]; a saturated value carries no derivative (the one-sided derivative of
//! the active branch, zero where saturated).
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
    if (pd_in_prediction) total += pd_law(pd, geo.q[j], terms.qd[j], ref_q[j], ref_qd[j]);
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
