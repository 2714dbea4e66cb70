#pragma once
//! The classical NMPC problem (docs/controllers.md, docs/nlopt.md): the decision is the whole torque
//! sequence over the horizon instead of the exponential parameterization,
//!
//!   u = (u(0), …, u(N_p−1)) ∈ [−1, 1]^{4 N_p},   Γ_NMPC(k+i) = Γ_max u(i)   [N m],
//!
//! u(i) the torque on prediction interval i in units of the bound Γ_max (8 N m): the box of
//! eq. (7) is the unit box, as for the parameterized decision. The cost is that of eq. (4)–(5)
//! with the same NmpcCostSettings, the same filtered reference, prediction model and predicted
//! PD term as ParameterizedNmpcProblem (detail/nmpc_prediction.hpp); its move suppression
//! covers every move of the sequence,
//!
//!   ρ Σ_{i=0..N_p−1} Σ_j ((Γ_j(k+i) − Γ_j(k+i−1)) / δ_j)²,   Γ(k−1) the last applied torque,
//!
//! with the ρ of the parameterized problem (move_weight × the mean first-move curvature), so that
//! for N_p = 1 and a rate bound δ the two problems coincide (a test checks it).
//!
//! Optional rate bounds |Γ(k+i) − Γ(k+i−1)| ≤ r_i: r_0 = rate_limit (one control period) is a box
//! bound on u(0); r_i = rate_limit × prediction_step_periods for i ≥ 1 are 8 (N_p − 1) linear
//! inequality constraints (for algorithms that support them).
//!
//! Gradients are exact, by an adjoint: the forward pass records the Jacobian of every prediction
//! step (forward-mode AD with a fixed 12-entry derivative vector: 8 states + 4 torques, no heap);
//! the backward pass accumulates ∂J/∂u in O(N_p). Step 0 (from the measured state) is affine in
//! u(0) and handled in closed form, as in the parameterized problem.

#include <array>
#include <limits>
#include <string>

#include <Eigen/Core>

#include <veloce/controller.hpp>
#include <veloce/detail/nmpc_prediction.hpp>
#include <veloce/model.hpp>
#include <veloce/nlopt_solver.hpp>
#include <veloce/nmpc_problem.hpp>
#include <veloce/parameterization.hpp>
#include <veloce/pd_controller.hpp>
#include <veloce/field_list.hpp>

namespace veloce {

constexpr int kMaxSequence = 4 * kMaxHorizon;  //!< decision size of the classical NMPC at N_p = kMaxHorizon

//! A torque sequence in units of Γ_max; fixed capacity, no heap.
using SequenceVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxSequence, 1>;

//! The decision of the classical NMPC beyond the cost settings.
struct TorqueSequenceSettings {
  double torque_limit = 8.0;   //!< Γ_max, box on every Γ_NMPC(k+i), eq. (7) [N m]
  double rate_limit = std::numeric_limits<double>::infinity();  //!< per control period [N m]; inf: none
  Vec4 move_scale = Vec4::Constant(0.05);  //!< δ of the move suppression [N m] (the parameterization's δ_max)

  std::string validation_error() const;
};

//! The field list of TorqueSequenceSettings (field_list.hpp).
template <class S, class V, field_list_for<S, TorqueSequenceSettings> = 0>
void visit_fields(S& s, V&& v) {
  v("torque_limit", s.torque_limit,
    field_doc("Γ_max: box on every NMPC torque of the sequence, eq. (7) [N m]").flat_name("nmpc_torque_limit"));
  v("rate_limit", s.rate_limit,
    field_doc("|Γ(k+i) − Γ(k+i−1)| per control period [N m]; None or inf: no rate bound").allow_infinity());
  v("move_scale", s.move_scale, field_doc("δ of the move suppression, scalar or (4,) [N m]"));
}

//! The problem a solver minimizes at one step of the classical NMPC. prepare() once per step;
//! evaluate()/cost() any number of times; both noexcept and allocation-free.
class ClassicalNmpcProblem final : public NloptObjective {
 public:
  //! T_e is the control period [s]. Throws InvalidArgument on invalid settings or period.
  ClassicalNmpcProblem(const Model& model, const NmpcCostSettings& cost, const TorqueSequenceSettings& sequence,
                       const PdSettings& pd, double period = kDefaultPeriod);
  //! Settings validated by the owner (error.hpp).
  ClassicalNmpcProblem(const Model& model, const NmpcCostSettings& cost, const TorqueSequenceSettings& sequence,
                       const PdSettings& pd, double period, Prevalidated);

  //! As ParameterizedNmpcProblem::prepare: measured state (X, Ẋ), joint measurement (PD term),
  //! reference from time t, the last NMPC torque Γ(k−1), the observer's acceleration offset and
  //! where the PD term's joint velocity comes from.
  ModelStatus prepare(const Vec4& X, const Vec4& Xd, const Measurement& measurement, const Reference& reference,
                      double t, const Vec4& last_torque, const Vec4& acceleration_offset = Vec4::Zero(),
                      PdVelocity pd_velocity = PdVelocity::kMeasured) noexcept;

  int horizon() const noexcept { return n_; }
  int dimension() const noexcept { return 4 * n_; }
  //! Number of inequality constraints: 8 (N_p − 1) with a finite rate limit, else 0.
  int constraint_count() const noexcept;

  //! [−1, 1]^{4 N_p}, with u(0) narrowed to the first-move rate bound when there is one.
  void bounds(SequenceVector& lower, SequenceVector& upper) const noexcept;

  //! J(u) and ∇J(u) [per unit of u]. Non-finite when the prediction leaves the model's domain.
  double evaluate(const SequenceVector& u, SequenceVector& gradient) noexcept;
  //! J(u) alone (double arithmetic, no derivatives).
  double cost(const SequenceVector& u) noexcept;

  //! NloptObjective: the same on raw arrays of dimension() entries.
  double evaluate(const double* u, double* gradient) noexcept override;
  //! NloptObjective: c(u) = ±(u(i) − u(i−1)) − r_i / Γ_max <= 0 for i = 1..N_p−1, and its Jacobian.
  void constraints(const double* u, double* c, double* jacobian) noexcept override;

  //! 1 / (an estimate of the largest curvature of J in u): the largest diagonal entry of the
  //! Gauss–Newton Hessian of the open-loop, constant-input-matrix linearization at the measured
  //! state, plus the move suppression. Only a scale for NLopt (NloptSettings::scale_cost).
  double cost_scale() const noexcept;

  //! Γ_NMPC(k) = Γ_max u(0) [N m].
  Vec4 first_torque(const SequenceVector& u) const noexcept { return torque_limit_ * u.head<4>(); }
  //! B = ∂Ẍ/∂Γ of the prepared state.
  const Mat4& input_gain() const noexcept { return state_.B; }

  //! Ẍ of the prepared state under a joint torque, without the acceleration offset.
  Vec4 acceleration(const Vec4& torque) const noexcept { return state_.a + state_.B * torque; }
  //! Γ_PD(k) of the measured state (zero when pd_in_prediction is off).
  const Vec4& pd_torque() const noexcept { return state_.added_torque; }
  //! The joint velocity the PD term uses at step 0 (see PdVelocity).
  const Vec4& pd_velocity() const noexcept { return state_.pd_qd; }
  const ReferenceSample& reference_now() const noexcept { return targets_.now; }
  //! No reference feedforward: the classical NMPC optimizes the whole torque, the feedforward
  //! included (ClassicalNmpcSettings rejects cost.reference_feedforward).
  Vec4 feedforward() const noexcept { return Vec4::Zero(); }
  const Vec4& last_torque() const noexcept { return state_.last; }
  const NmpcCostSettings& cost_settings() const noexcept { return cost_; }
  const TorqueSequenceSettings& sequence_settings() const noexcept { return sequence_; }
  double prediction_step() const noexcept { return h_; }
  //! ρ of the move suppression of the prepared step.
  double move_scale() const noexcept { return rho_; }

 private:
  using Jacobian = Eigen::Matrix<double, 8, 12>;  // ∂(X⁺, V⁺)/∂(X, V, Γ)
  double evaluate_impl(const double* u, double* gradient) noexcept;

  Model model_;
  NmpcCostSettings cost_;
  TorqueSequenceSettings sequence_;
  PdSettings pd_;
  double h_ = 0.0;
  int n_ = 1;
  double torque_limit_ = 8.0;
  detail::FilterDecay decay_{};  // e^{−3 h i / t_r}, fixed by the settings

  // Per step (prepare)
  detail::PreparedState state_;  // added_torque: Γ_PD(k) alone (no feedforward)
  detail::NmpcTargets targets_;
  double rho_ = 0.0;

  // Per evaluation (forward pass)
  std::array<Vec4, kMaxHorizon + 1> X_{}, V_{};  // X_: displacement from X(k)
  std::array<Jacobian, kMaxHorizon> jacobian_{};
  Vec4 active0_ = Vec4::Zero();  // 1 where Sat(Γ(k) + Γ_PD(k)) is not saturated
};

}  // namespace veloce
