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
  decay_ = detail::filter_decay(cost_, h_);
  inv_delta_max_ = parameterization_.settings().delta_max.cwiseInverse();
}

ModelStatus ParameterizedNmpcProblem::prepare(const Vec4& X, const Vec4& Xd, const Measurement& measurement,
                                              const Reference& reference, double t,
                                              const Vec4& last_torque, const Vec4& acceleration_offset,
                                              PdVelocity pd_velocity) noexcept {
  ModelStatus s = detail::prepare_state(model_.constants(), X, Xd, measurement, last_torque, acceleration_offset,
                                        pd_velocity == PdVelocity::kFromState, state_);
  if (s != ModelStatus::kOk) return s;
  // Eq. (5), and the reference's inverse dynamics where the feedforward is on.
  const bool feedforward = cost_.reference_feedforward;
  s = detail::sample_targets(cost_, h_, decay_, X, Xd, reference, t, feedforward ? &model_ : nullptr, targets_);
  if (s != ModelStatus::kOk) return s;
  detail::step0_torque(cost_, pd_, measurement, targets_, feedforward, state_);
  // Move suppression, scale-free (cost.hpp): the first move p δ_max applies a(T_e) of itself.
  move_scale_ = move_suppression_scale(cost_, h_, state_.B, parameterization_.settings().delta_max, basis_[0].a);
  form_quadratic();
  return ModelStatus::kOk;
}

void ParameterizedNmpcProblem::bounds(DecisionVector& lower, DecisionVector& upper) const noexcept {
  const double limit = parameterization_.settings().torque_limit;
  Vec4 lo, hi;
  for (int j = 0; j < 4; ++j) {
    lo[j] = (-limit - state_.last[j]) * inv_delta_max_[j];
    hi[j] = (limit - state_.last[j]) * inv_delta_max_[j];
  }
  detail::first_move_box(dimension(), lo, hi, lower, upper);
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
  return parameterization_.saturate(parameterization_.torque(p, state_.last, basis_[0]));
}

void ParameterizedNmpcProblem::form_quadratic() noexcept {
  quadratic_ = n_ == 1 && dimension() == 4;
  if (!quadratic_) return;
  const ExponentialBasis& b0 = basis_[0];
  const Vec4& delta = parameterization_.settings().delta_max;
  quad_tau_base_ = b0.base_scale * state_.last + state_.added_torque;
  quad_slope_ = b0.a * delta;
  const Mat4 G = state_.B * quad_slope_.asDiagonal();  // ∂Ẍ/∂p
  // Step 1 at p = 0, c = (X(1) − Y_f(1), V(1) − Ẏ_f(1)), and its change with p through G.
  Vec4 X1, V1;
  detail::first_step(state_, h_, quad_tau_base_, X1, V1);
  const Vec4 cX = X1 - targets_.pose[1];
  const Vec4 cV = V1 - targets_.velocity;
  const double h = h_, hh = 0.5 * h_ * h_;
  const StageWeights w = stage_weights(cost_, 1, 1);
  const Vec4 wx = w.pose_total(), wv = w.velocity;
  const Vec4 curvature = first_step_curvature(h, wx, wv);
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
  if (quadratic_) return detail::symmetric_lambda_max_bound(HessianMatrix(quad_H_));
  HessianMatrix H = HessianMatrix::Zero(dimension(), dimension());
  const double c = evaluate_impl(p, nullptr, &H, n_ == 1);
  if (!std::isfinite(c)) return std::numeric_limits<double>::quiet_NaN();
  return detail::symmetric_lambda_max_bound(H);
}

double ParameterizedNmpcProblem::evaluate_impl(const DecisionVector& p, DecisionVector* gradient,
                                               HessianMatrix* hessian, bool force_unsaturated) noexcept {
  const int d = dimension();
  const ParameterizationSettings& ps = parameterization_.settings();
  const double lim_nmpc = ps.torque_limit, lim_total = pd_.torque_limit;
  const double h = h_, half_h2 = 0.5 * h_ * h_;

  // --- Step 0, from the measured state: affine in the decision, in closed form. ---
  const ExponentialBasis& b0 = basis_[0];
  const Vec4 gamma = parameterization_.torque(p, state_.last, b0);
  JacobianRows dtau = JacobianRows::Zero(4, d);  // ∂Γ_total(k)/∂p, diagonal blocks
  Vec4 tau;
  for (int j = 0; j < 4; ++j) {
    const double gn = std::clamp(gamma[j], -lim_nmpc, lim_nmpc);
    const double total = gn + state_.added_torque[j];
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
  const JacobianRows dXdd = state_.B * dtau;
  Vec4 X1, V1;  // X1: displacement from X(k)
  detail::first_step(state_, h, tau, X1, V1);

  if (n_ == 1) {
    // Stage and terminal terms both sit on step 1: a masked quadratic in the decision.
    const StageWeights w = stage_weights(cost_, 1, 1);
    const Vec4 wx = w.pose_total(), wv = w.velocity;
    const Vec4 rX = X1 - targets_.pose[1], rV = V1 - targets_.velocity;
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
      const Vec4 curvature = first_step_curvature(h, wx, wv);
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
  // Every stage weighs the pose with W; the terminal terms are added apart, after the last stage.
  const StageWeights final_stage = stage_weights(cost_, n_, n_);
  const Vec4& W = final_stage.pose;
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
  for (int r = 0; r < 4; ++r) add_residual(Xs[r] - targets_.pose[1][r], W[r], cost, H);

  const ModelConstants& mc = model_.constants();
  Vec4T<Ad> gamma;
  for (int i = 1; i < n_; ++i) {
    const ExponentialBasis& bi = basis_[i];
    for (int j = 0; j < 4; ++j) {
      Der dg = Der::Zero();
      dg[j] = bi.a * ps.delta_max[j];
      if constexpr (Der::RowsAtCompileTime == 8) dg[4 + j] = bi.b * ps.torque_limit;
      const double value = bi.base_scale * state_.last[j] + dg.dot(p.head(d));
      if (record_switches_) record_switch(value, dg, lim_nmpc);
      gamma[j] = detail::saturate_scalar(Ad(value, dg), lim_nmpc);
    }
    Vec4T<Ad> unsaturated;
    if (detail::predict_step(mc, pd_, cost_.pd_in_prediction, targets_.ref_q[i], targets_.ref_qd[i], state_.offset, h,
                             state_.X, gamma, Xs, Vs, cost_.reference_feedforward ? &targets_.feedforward[i] : nullptr,
                             record_switches_ ? &unsaturated : nullptr) != ModelStatus::kOk) {
      return std::numeric_limits<double>::quiet_NaN();
    }
    if (record_switches_) {
      for (int j = 0; j < 4; ++j) record_switch(unsaturated[j].value(), unsaturated[j].derivatives(), pd_.torque_limit);
    }
    for (int r = 0; r < 4; ++r) add_residual(Xs[r] - targets_.pose[i + 1][r], W[r], cost, H);
  }
  for (int r = 0; r < 4; ++r) {
    add_residual(Xs[r] - targets_.pose[n_][r], final_stage.terminal_pose[r], cost, H);
    add_residual(Vs[r] - targets_.velocity[r], final_stage.velocity[r], cost, H);
  }
  if (gradient != nullptr) {
    gradient->resize(d);
    *gradient = cost.derivatives();
  }
  if (hessian != nullptr) *hessian += fixed_hessian;
  return cost.value();
}

}  // namespace veloce
