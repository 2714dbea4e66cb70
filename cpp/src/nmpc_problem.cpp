#include <veloce/nmpc_problem.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <veloce/detail/nmpc_prediction.hpp>
#include <veloce/error.hpp>

namespace veloce {

namespace {

using HessianMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxDecision, kMaxDecision>;
using JacobianRows = ParameterizedNmpcProblem::JacobianRows;

// Upper bound on λ_max of a symmetric positive semi-definite matrix: min of the
// Gershgorin bound and the Frobenius norm, both valid, both cheap.
double lambda_max_bound(const HessianMatrix& H) {
  const double gershgorin = H.cwiseAbs().rowwise().sum().maxCoeff();
  return std::min(gershgorin, H.norm());
}

// Adds w r² to the cost and, when asked, 2 w ∇r ∇rᵀ to the Gauss–Newton Hessian.
template <class T>
struct Identity {
  using type = T;
};

// r is not deduced: it is usually an expression (e.g. AutoDiffScalar<const Der&>). The Hessian
// is a fixed-size matrix of the derivative's size (a rank-one update of 16 or 64 products;
// the dynamic-size HessianMatrix made this 9 % of an N_p = 20 step).
template <class Ad, class FixedHessian>
void add_residual(const typename Identity<Ad>::type& r, double w, Ad& cost, FixedHessian* hessian) {
  if (w == 0.0) return;
  cost += w * r * r;
  if (hessian != nullptr) {
    const typename Ad::DerType d = r.derivatives();
    hessian->noalias() += (2.0 * w) * d * d.transpose();
  }
}

template <class Ad>
Ad saturate(const Ad& x, double limit) {
  if (x.value() > limit) return Ad(limit);
  if (x.value() < -limit) return Ad(-limit);
  return x;
}

}  // namespace

ParameterizedNmpcProblem::ParameterizedNmpcProblem(const Model& model,
                                                   const ExponentialParameterization& parameterization,
                                                   const NmpcCostSettings& cost, const PdSettings& pd)
    : ParameterizedNmpcProblem(model, parameterization,
                               (require_valid(cost.validation_error(), "nmpc cost"), cost),
                               (require_valid(pd.validation_error(), "pd settings"), pd), Prevalidated{}) {}

ParameterizedNmpcProblem::ParameterizedNmpcProblem(const Model& model,
                                                   const ExponentialParameterization& parameterization,
                                                   const NmpcCostSettings& cost, const PdSettings& pd, Prevalidated)
    : model_(model), parameterization_(parameterization), cost_(cost), pd_(pd) {
  n_ = cost_.horizon;
  const double Te = parameterization_.period();
  h_ = cost_.prediction_step_periods * Te;
  // Torque on prediction interval i is Γ(τ) at its start, τ = T_e + i h after k−1.
  for (int i = 0; i < n_; ++i) basis_[i] = parameterization_.basis(Te + i * h_);
  for (int i = 0; i <= n_; ++i) decay_[i] = std::exp(-3.0 * i * h_ / cost_.settling_time);
  X0_.setZero();
  Xd0_.setZero();
  last_.setZero();
  pd0_.setZero();
  a0_.setZero();
  B0_.setZero();
  for (Vec4& f : ff_) f.setZero();  // Eigen leaves fixed-size vectors uninitialized
  inv_delta_max_ = parameterization_.settings().delta_max.cwiseInverse();
}

ModelStatus ParameterizedNmpcProblem::prepare(const Vec4& X, const Vec4& Xd, const Measurement& measurement,
                                              const Reference& reference, double t,
                                              const Vec4& last_torque, const Vec4& acceleration_offset,
                                              PdVelocity pd_velocity) noexcept {
  if (!X.allFinite() || !Xd.allFinite() || !last_torque.allFinite() || !acceleration_offset.allFinite()) {
    return ModelStatus::kNotFinite;
  }
  offset_ = acceleration_offset;
  X0_ = X;
  Xd0_ = Xd;
  last_ = last_torque;

  // Ẍ = M_c^-1 (J_m^T Γ + h): keep the drift and the input matrix of the measured state.
  Vec4 state_qd;
  ModelStatus s = detail::input_affine_acceleration(model_.constants(), X, Xd, a0_, B0_, state_qd);
  if (s != ModelStatus::kOk) return s;
  a0_ += offset_;

  reference_now_ = reference.sample_without_qdd(t);  // the PD term needs q and q̇ only
  const ReferenceSample& now = reference_now_;

  // Move suppression, scale-free (cost.hpp): the first move p δ_max applies a(T_e) of itself.
  move_scale_ = move_suppression_scale(cost_, h_, B0_, parameterization_.settings().delta_max, basis_[0].a);
  pd_qd_ = pd_velocity == PdVelocity::kFromState ? state_qd : measurement.qd;
  // pd0_: every torque added to Γ_NMPC at step 0, the PD term and the reference feedforward.
  pd0_.setZero();
  if (cost_.pd_in_prediction) pd0_ = pd_law(pd_, measurement.q, pd_qd_, now.q, now.qd);
  if (cost_.reference_feedforward) {
    s = model_.inverse_dynamics(now.X, now.Xd, now.Xdd, ff_[0]);
    if (s != ModelStatus::kOk) return s;
    pd0_ += ff_[0];
  }
  // Eq. (5): the filtered reference starts at the measured pose and joins Y_d at rate 3/t_r.
  const Vec4 pose_error = X - now.X;
  const Vec4 velocity_error = Xd - now.Xd;
  for (int i = 1; i <= n_; ++i) {
    const double decay = decay_[i];
    // The joint part is only needed where the predicted PD term uses it.
    const bool need_joint = cost_.pd_in_prediction && i < n_;
    const ReferenceSample r =
        need_joint ? reference.sample_without_qdd(t + i * h_) : reference.sample_cartesian(t + i * h_);
    if (need_joint) {
      ref_q_[i] = r.q;
      ref_qd_[i] = r.qd;
    }
    if (cost_.reference_feedforward && i < n_) {
      s = model_.inverse_dynamics(r.X, r.Xd, r.Xdd, ff_[i]);
      if (s != ModelStatus::kOk) return s;
    }
    // Stored relative to X(k): the prediction moves the pose by ~h²Ẍ, far below the pose
    // itself, so working with displacements keeps the cost free of cancellation.
    pose_target_[i] = (r.X - X) + decay * pose_error;
    if (i == n_) velocity_target_ = r.Xd + decay * velocity_error;
  }
  form_quadratic();
  return ModelStatus::kOk;
}

void ParameterizedNmpcProblem::bounds(DecisionVector& lower, DecisionVector& upper) const noexcept {
  const int d = dimension();
  lower = DecisionVector::Constant(d, -1.0);
  upper = DecisionVector::Constant(d, 1.0);
  const ParameterizationSettings& ps = parameterization_.settings();
  for (int j = 0; j < 4; ++j) {
    const double lo = (-ps.torque_limit - last_[j]) * inv_delta_max_[j];
    const double hi = (ps.torque_limit - last_[j]) * inv_delta_max_[j];
    // If Γ(k−1) lies outside the limit (a setting changed), move towards it as fast as allowed.
    lower[j] = std::min(std::max(lower[j], lo), 1.0);
    upper[j] = std::max(std::min(upper[j], hi), -1.0);
    if (lower[j] > upper[j]) lower[j] = upper[j];
  }
}

double ParameterizedNmpcProblem::move_cost(const DecisionVector& p) const noexcept {
  return move_scale_ * p.head<4>().squaredNorm();
}

void ParameterizedNmpcProblem::add_move_gradient(const DecisionVector& p, DecisionVector& gradient) const noexcept {
  gradient.head<4>() += (2.0 * move_scale_) * p.head<4>();
}

void ParameterizedNmpcProblem::add_move_hessian(HessianMatrix& hessian) const noexcept {
  for (int j = 0; j < 4; ++j) hessian(j, j) += 2.0 * move_scale_;
}

Vec4 ParameterizedNmpcProblem::first_torque(const DecisionVector& p) const noexcept {
  return parameterization_.saturate(parameterization_.torque(p, last_, basis_[0]));
}

void ParameterizedNmpcProblem::form_quadratic() noexcept {
  quadratic_ = n_ == 1 && dimension() == 4;
  if (!quadratic_) return;
  const ExponentialBasis& b0 = basis_[0];
  const Vec4& delta = parameterization_.settings().delta_max;
  quad_tau_base_ = b0.base_scale * last_ + pd0_;
  quad_slope_ = b0.a * delta;
  const Mat4 G = B0_ * quad_slope_.asDiagonal();  // ∂Ẍ/∂p
  const Vec4 acc = a0_ + B0_ * quad_tau_base_;
  const double h = h_, hh = 0.5 * h_ * h_;
  const Vec4 cX = h * Xd0_ + hh * acc - pose_target_[1];
  const Vec4 cV = Xd0_ + h * acc - velocity_target_;
  const Vec4 wx = last_stage_pose_weight(cost_);
  const Vec4 wv = terminal_velocity_weight(cost_);
  const Vec4 curvature = (hh * hh) * wx + (h * h) * wv;
  quad_H_.noalias() = 2.0 * G.transpose() * curvature.asDiagonal() * G;
  quad_H_.diagonal().array() += 2.0 * move_scale_;
  quad_g_.noalias() = 2.0 * G.transpose() * (hh * wx.cwiseProduct(cX) + h * wv.cwiseProduct(cV));
  quad_c_ = (wx.array() * cX.array().square()).sum() + (wv.array() * cV.array().square()).sum();
}

bool ParameterizedNmpcProblem::curvature_diagonal(const DecisionVector& p, DecisionVector& D) noexcept {
  if (quadratic_) {
    D = quad_H_.cwiseAbs().rowwise().sum();
    return true;
  }
  HessianMatrix H = HessianMatrix::Zero(dimension(), dimension());
  if (!std::isfinite(evaluate_impl(p, nullptr, &H, n_ == 1))) return false;
  D = H.cwiseAbs().rowwise().sum();
  return true;
}

bool ParameterizedNmpcProblem::evaluate_quadratic(const DecisionVector& p, double& cost,
                                                   DecisionVector& gradient) const noexcept {
  if (!quadratic_) return false;
  const Vec4 x = p.head<4>();
  const Vec4 tau = quad_tau_base_ + quad_slope_.cwiseProduct(x);
  if (!(tau.cwiseAbs().maxCoeff() < pd_.torque_limit)) return false;  // a bound is active: not the quadratic
  const Vec4 Hx = quad_H_ * x;
  gradient.resize(4);
  gradient = quad_g_ + Hx;
  cost = quad_c_ + quad_g_.dot(x) + 0.5 * x.dot(Hx);
  return true;
}

double ParameterizedNmpcProblem::evaluate(const DecisionVector& p, DecisionVector& gradient) noexcept {
  double J = 0.0;
  if (evaluate_quadratic(p, J, gradient)) return J;
  return evaluate_impl(p, &gradient, nullptr, false);
}

bool ParameterizedNmpcProblem::gauss_newton(const DecisionVector& p, double& cost, DecisionVector& gradient,
                                            DecisionMatrix& hessian) noexcept {
  switch_count_ = 0;
  if (evaluate_quadratic(p, cost, gradient)) {
    hessian = quad_H_;
    return true;
  }
  hessian.setZero(dimension(), dimension());
  record_switches_ = true;
  cost = evaluate_impl(p, &gradient, &hessian, false);
  record_switches_ = false;
  return true;
}

template <class Der>
void ParameterizedNmpcProblem::record_switch(double value, const Der& gradient, double limit) noexcept {
  if (switch_count_ >= kMaxSwitches) return;
  switch_value_[switch_count_] = value;
  switch_limit_[switch_count_] = limit;
  double* const out = switch_gradient_.data() + static_cast<std::ptrdiff_t>(switch_count_) * gradient.size();
  for (Eigen::Index i = 0; i < gradient.size(); ++i) out[i] = gradient[i];
  ++switch_count_;
}

int ParameterizedNmpcProblem::switches_within(double radius) const noexcept {
  const int d = dimension();
  int count = 0;
  for (int k = 0; k < switch_count_; ++k) {
    const double distance = std::abs(std::abs(switch_value_[k]) - switch_limit_[k]);
    const Eigen::Map<const DecisionVector> gradient(switch_gradient_.data() + static_cast<std::ptrdiff_t>(k) * d, d);
    if (distance <= radius * gradient.norm()) ++count;
  }
  return count;
}

double ParameterizedNmpcProblem::switching_fraction(const DecisionVector& step) const noexcept {
  const int d = dimension();
  if (step.size() != d) return 1.0;
  double t = 1.0;
  for (int k = 0; k < switch_count_; ++k) {
    const double u = switch_value_[k], L = switch_limit_[k];
    const Eigen::Map<const DecisionVector> gradient(switch_gradient_.data() + static_cast<std::ptrdiff_t>(k) * d, d);
    const double rate = gradient.dot(step);
    // Linearized, u + t·rate reaches +L or −L at the first t > 0 it crosses one of them.
    double crossing = 1.0;
    if (rate > 0.0 && u < L) crossing = (L - u) / rate;
    if (rate < 0.0 && u > -L) crossing = (-L - u) / rate;
    if (rate > 0.0 && u < -L) crossing = (-L - u) / rate;  // a saturated value leaving −L
    if (rate < 0.0 && u > L) crossing = (L - u) / rate;    // a saturated value leaving +L
    if (crossing >= 0.0 && crossing < t) t = crossing;
  }
  return t;
}

double ParameterizedNmpcProblem::cost(const DecisionVector& p) noexcept {
  return evaluate_impl(p, nullptr, nullptr, false);
}

double ParameterizedNmpcProblem::lipschitz(const DecisionVector& p) noexcept {
  if (quadratic_) return lambda_max_bound(HessianMatrix(quad_H_));
  HessianMatrix H = HessianMatrix::Zero(dimension(), dimension());
  const double c = evaluate_impl(p, nullptr, &H, n_ == 1);
  if (!std::isfinite(c)) return std::numeric_limits<double>::quiet_NaN();
  return lambda_max_bound(H);
}

double ParameterizedNmpcProblem::evaluate_impl(const DecisionVector& p, DecisionVector* gradient,
                                               HessianMatrix* hessian, bool force_unsaturated) noexcept {
  const int d = dimension();
  const ParameterizationSettings& ps = parameterization_.settings();
  const double lim_nmpc = ps.torque_limit, lim_total = pd_.torque_limit;
  const double h = h_, half_h2 = 0.5 * h_ * h_;

  // --- Step 0, from the measured state: affine in the decision, in closed form. ---
  const ExponentialBasis& b0 = basis_[0];
  const Vec4 gamma = parameterization_.torque(p, last_, b0);
  JacobianRows dtau = JacobianRows::Zero(4, d);  // ∂Γ_total(k)/∂p, diagonal blocks
  Vec4 tau;
  for (int j = 0; j < 4; ++j) {
    const double gn = std::clamp(gamma[j], -lim_nmpc, lim_nmpc);
    const double total = gn + pd0_[j];
    tau[j] = std::clamp(total, -lim_total, lim_total);
    if (record_switches_ && n_ > 1) {
      DecisionVector slope = DecisionVector::Zero(d);
      slope[j] = b0.a * ps.delta_max[j];
      if (d == 8) slope[4 + j] = b0.b * ps.torque_limit;
      record_switch(total, slope, lim_total);
    }
    const bool active = force_unsaturated || (std::abs(gamma[j]) < lim_nmpc && std::abs(total) < lim_total);
    if (active) {
      dtau(j, j) = b0.a * ps.delta_max[j];
      if (d == 8) dtau(j, 4 + j) = b0.b * ps.torque_limit;
    }
  }
  const Vec4 Xdd = a0_ + B0_ * tau;
  const JacobianRows dXdd = B0_ * dtau;
  const Vec4 X1 = h * Xd0_ + half_h2 * Xdd;  // displacement from X(k)
  const Vec4 V1 = Xd0_ + h * Xdd;

  const Vec4& W = cost_.pose_weight;
  const double lam = cost_.terminal_weight;
  const Vec4& Wp = cost_.terminal_pose_weight;
  const Vec4& Wv = cost_.terminal_velocity_weight;

  if (n_ == 1) {
    // Stage and terminal terms both sit on step 1: a masked quadratic in the decision.
    const Vec4 wx = W + lam * Wp, wv = lam * Wv;
    const Vec4 rX = X1 - pose_target_[1], rV = V1 - velocity_target_;
    const double c = (wx.array() * rX.array().square()).sum() + (wv.array() * rV.array().square()).sum() +
                     move_cost(p);
    if (gradient != nullptr) {
      // ∇J = 2 (∂Ẍ/∂p)ᵀ (½h² W_x r_X + h W_v r_V) + ∇(move suppression)
      const Vec4 force = half_h2 * wx.cwiseProduct(rX) + h * wv.cwiseProduct(rV);
      gradient->resize(d);
      gradient->noalias() = 2.0 * dXdd.transpose() * force;
      add_move_gradient(p, *gradient);
    }
    if (hessian != nullptr) {
      Vec4 curvature = (half_h2 * half_h2) * wx + (h * h) * wv;
      hessian->noalias() = 2.0 * dXdd.transpose() * curvature.asDiagonal() * dXdd;
      add_move_hessian(*hessian);
    }
    return c;
  }

  // --- Steps 1..N−1: forward-mode AD with a fixed-size derivative (4 or 8 entries). ---
  const double c = d == 4 ? predict_later_steps<Eigen::Matrix<double, 4, 1>>(p, dXdd, X1, V1, gradient, hessian)
                          : predict_later_steps<Eigen::Matrix<double, 8, 1>>(p, dXdd, X1, V1, gradient, hessian);
  if (!std::isfinite(c)) return c;
  if (gradient != nullptr) add_move_gradient(p, *gradient);
  if (hessian != nullptr) add_move_hessian(*hessian);
  return c + move_cost(p);
}

template <class Der>
double ParameterizedNmpcProblem::predict_later_steps(const DecisionVector& p, const JacobianRows& dXdd,
                                                     const Vec4& X1, const Vec4& V1, DecisionVector* gradient,
                                                     HessianMatrix* hessian) noexcept {
  using Ad = Eigen::AutoDiffScalar<Der>;
  const int d = dimension();
  const ParameterizationSettings& ps = parameterization_.settings();
  const double lim_nmpc = ps.torque_limit;
  const double h = h_, half_h2 = 0.5 * h_ * h_;
  const Vec4& W = cost_.pose_weight;
  const double lam = cost_.terminal_weight;
  const Vec4& Wp = cost_.terminal_pose_weight;
  const Vec4& Wv = cost_.terminal_velocity_weight;
  // Seeded with the closed-form sensitivities of step 1.
  Vec4T<Ad> Xs, Vs;  // Xs: displacement from X(k)
  for (int r = 0; r < 4; ++r) {
    const Der row = dXdd.row(r).transpose();
    Xs[r] = Ad(X1[r], half_h2 * row);
    Vs[r] = Ad(V1[r], h * row);
  }
  Ad cost(0.0, Der::Zero());
  using FixedHessian = Eigen::Matrix<double, Der::RowsAtCompileTime, Der::RowsAtCompileTime>;
  FixedHessian fixed_hessian = FixedHessian::Zero();
  FixedHessian* const H = hessian != nullptr ? &fixed_hessian : nullptr;
  for (int r = 0; r < 4; ++r) add_residual(Xs[r] - pose_target_[1][r], W[r], cost, H);

  const ModelConstants& mc = model_.constants();
  Vec4T<Ad> gamma;
  for (int i = 1; i < n_; ++i) {
    const ExponentialBasis& bi = basis_[i];
    for (int j = 0; j < 4; ++j) {
      Der dg = Der::Zero();
      dg[j] = bi.a * ps.delta_max[j];
      if constexpr (Der::RowsAtCompileTime == 8) dg[4 + j] = bi.b * ps.torque_limit;
      const double value = bi.base_scale * last_[j] + dg.dot(p.head(d));
      if (record_switches_) record_switch(value, dg, lim_nmpc);
      gamma[j] = saturate(Ad(value, dg), lim_nmpc);
    }
    Vec4T<Ad> unsaturated;
    if (detail::predict_step(mc, pd_, cost_.pd_in_prediction, ref_q_[i], ref_qd_[i], offset_, h, X0_, gamma, Xs, Vs,
                             cost_.reference_feedforward ? &ff_[i] : nullptr,
                             record_switches_ ? &unsaturated : nullptr) != ModelStatus::kOk) {
      return std::numeric_limits<double>::quiet_NaN();
    }
    if (record_switches_) {
      for (int j = 0; j < 4; ++j) record_switch(unsaturated[j].value(), unsaturated[j].derivatives(), pd_.torque_limit);
    }
    for (int r = 0; r < 4; ++r) add_residual(Xs[r] - pose_target_[i + 1][r], W[r], cost, H);
  }
  for (int r = 0; r < 4; ++r) {
    add_residual(Xs[r] - pose_target_[n_][r], lam * Wp[r], cost, H);
    add_residual(Vs[r] - velocity_target_[r], lam * Wv[r], cost, H);
  }
  if (gradient != nullptr) {
    gradient->resize(d);
    *gradient = cost.derivatives();
  }
  if (hessian != nullptr) *hessian += fixed_hessian;
  return cost.value();
}

}  // namespace veloce
