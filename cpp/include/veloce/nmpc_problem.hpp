#pragma once
//! The parameterized NMPC problem of seed eq. (3)–(5) (docs/controllers.md):
//!
//!   J(p) = Σ_{i=1..N_p} ‖X̂(i) − Y_f(i)‖²_W + λ_J (‖X̂(N_p) − Y_f(N_p)‖²_{W_p} + ‖Ẋ̂(N_p) − Ẏ_f(N_p)‖²_{W_v})
//!   Y_f(i) = Y_d(k+i) + e^{−3 h i / t_r} (Y(k) − Y_d(k))                       (eq. 5)
//!
//! plus the move suppression ρ ‖p‖² (ρ = move_weight × the mean Gauss–Newton curvature of the
//! first move, so the setting is scale-free), which keeps the decision at "hold" wherever the
//! torque has no effect on the prediction (saturation), so the NMPC torque cannot wind up.
//!
//! The prediction integrates the Cartesian model from the measured state with step h = m T_e,
//! exact for a constant acceleration over the step (X⁺ = X + hẊ + ½h²Ẍ, Ẋ⁺ = Ẋ + hẌ), under
//! the torque Sat(Γ_NMPC(k+i) + Γ_PD(i)) of eq. (13). Γ_PD is evaluated on the predicted joint
//! state (closed-loop prediction) unless pd_in_prediction is off; Sat is the PD settings' limit.
//!
//! Gradients are exact: the first step (from the measured state) is affine in the decision and
//! handled in closed form; later steps use forward-mode automatic differentiation with a
//! fixed-capacity derivative vector. Through saturation the derivative is the one-sided one of
//! the active branch (zero when saturated).

#include <array>
#include <string>

#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

#include <veloce/controller.hpp>
#include <veloce/cost.hpp>
#include <veloce/detail/nmpc_prediction.hpp>
#include <veloce/model.hpp>
#include <veloce/parameterization.hpp>
#include <veloce/fast_gradient_solver.hpp>
#include <veloce/pd_controller.hpp>
#include <veloce/field_list.hpp>

namespace veloce {

//! Where the PD term's joint velocity comes from.
enum class PdVelocity {
  kMeasured,   //!< the drive's q̇ of the measurement
  kFromState,  //!< J_m(X) Ẋ of the state the prediction starts from (e.g. the observer's)
};

//! The problem a solver minimizes at one control step. prepare() once per step, then any
//! number of evaluate() calls; both are noexcept and allocation-free.
class ParameterizedNmpcProblem final : public BoxProblem {
 public:
  //! ∂(·)/∂p of a 4-vector, one row per coordinate.
  using JacobianRows = Eigen::Matrix<double, 4, Eigen::Dynamic, 0, 4, kMaxDecision>;

  //! Throws InvalidArgument on invalid settings.
  ParameterizedNmpcProblem(const Model& model, const ExponentialParameterization& parameterization,
                           const NmpcCostSettings& cost, const PdSettings& pd);
  //! Settings validated by the owner (error.hpp).
  ParameterizedNmpcProblem(const Model& model, const ExponentialParameterization& parameterization,
                           const NmpcCostSettings& cost, const PdSettings& pd, Prevalidated);

  //! Sets the measured state (X, Ẋ) [from forward kinematics] and joint measurement, samples
  //! the reference over the horizon from time t, and records the last NMPC torque Γ(k−1).
  //! acceleration_offset is added to the model's Ẍ over the whole prediction (the observer's
  //! disturbance estimate: offset-free prediction).
  ModelStatus prepare(const Vec4& X, const Vec4& Xd, const Measurement& measurement,
                      const Reference& reference, double t, const Vec4& last_torque,
                      const Vec4& acceleration_offset = Vec4::Zero(),
                      PdVelocity pd_velocity = PdVelocity::kMeasured) noexcept;

  int dimension() const noexcept override { return parameterization_.dimension(); }
  //! p ∈ [−1, 1] narrowed so that the first move keeps |Γ(k)| within the limit of eq. (7):
  //! Γ(k) = Γ(k−1) + p δ_max makes that bound a box on p, so the first torque never has to be
  //! clipped (a clipped first torque has no gradient and would stick at the limit).
  void bounds(DecisionVector& lower, DecisionVector& upper) const noexcept override;
  double evaluate(const DecisionVector& p, DecisionVector& gradient) noexcept override;
  //! λ_max bound of the Gauss–Newton Hessian: for N_p = 1 a bound over the whole box
  //! (the problem is a masked quadratic); for N_p > 1 its value at p.
  double lipschitz(const DecisionVector& p) noexcept override;
  //! Row sums of |H| of the same Gauss–Newton Hessian: diag(row sums) ≽ H (diagonal
  //! dominance), a bound over the whole box for N_p = 1 like lipschitz().
  bool curvature_diagonal(const DecisionVector& p, DecisionVector& D) noexcept override;

  //! Cost, gradient and the Gauss–Newton Hessian 2 Σ w ∇r ∇rᵀ (+ the move suppression's 2ρI)
  //! at p: one evaluation with sensitivities. Saturated torques contribute no curvature.
  bool gauss_newton(const DecisionVector& p, double& cost, DecisionVector& gradient,
                    DecisionMatrix& hessian) noexcept override;

  //! The largest t ∈ [0, 1] for which no saturation in the prediction (the NMPC term at its
  //! bound, the total torque at the PD limit) switches along p + t·step, each saturated
  //! argument linearized at the last gauss_newton() point (docs/controllers.md, "Steps across
  //! a kink"). Recorded by gauss_newton() on the general path (N_p > 1); 1 otherwise.
  double switching_fraction(const DecisionVector& step) const noexcept override;
  //! The saturated arguments within radius of their limit at the same point (linearized).
  int switches_within(double radius) const noexcept override;
  //! The saturated arguments recorded (0 at N_p = 1: its steps stay as they were).
  int switch_count() const noexcept override { return switch_count_; }

  //! Cost alone (derivative-free solvers, tests), by the general evaluation path.
  double cost(const DecisionVector& p) noexcept override;

  //! Γ_NMPC(k) = Sat(Γ(T_e)) for a decision: the torque the controller applies at k.
  Vec4 first_torque(const DecisionVector& p) const noexcept;

  //! Ẍ of the prepared state under a joint torque: the model the observer propagates with.
  //! Without the acceleration offset: the observer adds its own. (drift − offset, not the model's
  //! a: the rounding this problem's observer model has always had.)
  Vec4 acceleration(const Vec4& torque) const noexcept { return state_.drift - state_.offset + state_.B * torque; }

  //! B = ∂Ẍ/∂Γ of the prepared state.
  const Mat4& input_gain() const noexcept { return state_.B; }

  //! Γ_ff(0): the reference feedforward torque of this step (zero unless reference_feedforward).
  const Vec4& feedforward() const noexcept { return targets_.feedforward[0]; }

  //! The joint velocity the PD term uses at step 0 (see PdVelocity).
  const Vec4& pd_velocity() const noexcept { return state_.pd_qd; }

  //! The reference sampled at the step's time t (joint and Cartesian parts).
  const ReferenceSample& reference_now() const noexcept { return targets_.now; }

  const NmpcCostSettings& cost_settings() const noexcept { return cost_; }
  const ExponentialParameterization& parameterization() const noexcept { return parameterization_; }
  const Model& model() const noexcept { return model_; }
  double prediction_step() const noexcept { return h_; }

 private:
  // Shared body of evaluate/cost/lipschitz. hessian, when given, receives the Gauss–Newton
  // Hessian; force_unsaturated evaluates the step-0 Jacobian as if no bound were active.
  using HessianMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxDecision, kMaxDecision>;
  double evaluate_impl(const DecisionVector& p, DecisionVector* gradient, HessianMatrix* hessian,
                       bool force_unsaturated) noexcept;
  // Steps 1..N−1 by forward-mode AD with a derivative of fixed size (4 or 8), seeded with
  // step 1's closed-form sensitivities; cost without the move term, gradient of it.
  template <class Der>
  double predict_later_steps(const DecisionVector& p, const JacobianRows& dXdd, const Vec4& X1, const Vec4& V1,
                             DecisionVector* gradient, HessianMatrix* hessian) noexcept;
  double move_cost(const DecisionVector& p) const noexcept;
  void add_move_gradient(const DecisionVector& p, DecisionVector& gradient) const noexcept;
  void add_move_hessian(HessianMatrix& hessian) const noexcept;

  // The saturated arguments of the last gauss_newton() on the general path: value, gradient
  // and limit, for switching_fraction(). Two per joint and prediction step.
  // The gradients are stored contiguously with the decision's dimension as stride.
  static constexpr int kMaxSwitches = 8 * kMaxHorizon;
  std::array<double, kMaxSwitches> switch_value_{}, switch_limit_{};
  std::array<double, kMaxSwitches * kMaxDecision> switch_gradient_{};
  int switch_count_ = 0;
  bool record_switches_ = false;
  template <class Der>
  void record_switch(double value, const Der& gradient, double limit) noexcept;

  Model model_;
  ExponentialParameterization parameterization_;
  NmpcCostSettings cost_;
  PdSettings pd_;
  double h_ = 0.0;
  int n_ = 1;

  detail::FilterDecay decay_{};  // e^{−3 h i / t_r}, fixed by the settings
  Vec4 inv_delta_max_ = Vec4::Ones();  // 1 / δ_max: bounds() multiplies (no divisions per step)
  std::array<ExponentialBasis, kMaxHorizon> basis_{};  // the torque basis at each prediction interval

  // Per step (prepare)
  detail::PreparedState state_;
  detail::NmpcTargets targets_;
  double move_scale_ = 0.0;  // ρ

  // N_p = 1, q = 1: while no bound is active the cost is the quadratic
  // J(p) = c + gᵀp + ½ pᵀHp, formed once per step in prepare() (the fast path).
  void form_quadratic() noexcept;
  // The fast path's cost and gradient at p; false where it does not apply (N_p > 1, or a
  // torque bound active at p), and then the general path must be taken.
  bool evaluate_quadratic(const DecisionVector& p, double& cost, DecisionVector& gradient) const noexcept;
  bool quadratic_ = false;
  Mat4 quad_H_ = Mat4::Zero();
  Vec4 quad_g_ = Vec4::Zero(), quad_tau_base_ = Vec4::Zero(), quad_slope_ = Vec4::Zero();
  double quad_c_ = 0.0;
};

}  // namespace veloce
