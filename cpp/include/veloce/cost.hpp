#pragma once
//! The NMPC cost of seed eq. (4)–(5), shared by the parameterized and the classical problem
//! (docs/controllers.md, "The cost"): its settings, its weights per stage, and the scale of its
//! move suppression. The problems (nmpc_problem.hpp, classical_nmpc_problem.hpp) own the
//! prediction and the derivatives; what a cost is, and what its settings mean, lives here.
//!
//!   J = Σ_{i=1..N_p} ‖X̂(i) − Y_f(i)‖²_W + λ_J (‖X̂(N_p) − Y_f(N_p)‖²_{W_p} + ‖Ẋ̂(N_p) − Ẏ_f(N_p)‖²_{W_v})
//!       + ρ Σ (ΔΓ / δ)²      (the move suppression)
//!
//! ρ = move_weight × the mean Gauss–Newton curvature of the first move (δ_j² c_j over the
//! joints), so that move_weight is scale-free.

#include <string>

#include <veloce/field_list.hpp>
#include <veloce/types.hpp>

namespace veloce {

//! Prediction steps N_p at most: bounds every workspace of both problems (no heap in a step).
constexpr int kMaxHorizon = 64;

//! Cost and prediction settings. Weights are per coordinate (x, y, z, α); the α entries carry
//! a length scale so that radians weigh against metres (docs/controllers.md).
struct NmpcCostSettings {
  int horizon = 1;                   //!< N_p, prediction steps (Table II: 1)
  int prediction_step_periods = 1;   //!< h = this × T_e; > 1 makes long horizons cheaper
  double settling_time = 0.054;      //!< t_r of the reference filter, eq. (5) [s]
  Vec4 pose_weight = Vec4(1.0, 1.0, 1.0, 0.0025);             //!< W [1/m², 1/rad²]
  double terminal_weight = 1.0;                               //!< λ_J
  Vec4 terminal_pose_weight = Vec4(1.0, 1.0, 1.0, 0.0025);    //!< W_p
  Vec4 terminal_velocity_weight = Vec4(1e-7, 1e-7, 1e-7, 2.5e-10);  //!< W_v [s²/m², s²/rad²]
  double move_weight = 1e-3;         //!< move suppression, relative to the first move's curvature [-]
  bool pd_in_prediction = true;      //!< predict under Γ_NMPC + Γ_PD (eq. 13), or Γ_NMPC alone
  //! Add the reference's inverse-dynamics torque Γ_ff(i) (the controller's nominal model at
  //! Y_d(k+i)) to Γ_NMPC + Γ_PD, in the prediction and in the applied torque: the NMPC then
  //! optimizes the deviation from the computed torque (docs/controllers.md). Off: the paper's law.
  bool reference_feedforward = false;

  std::string validation_error() const;
};

//! The field list of NmpcCostSettings (field_list.hpp).
template <class S, class V, field_list_for<S, NmpcCostSettings> = 0>
void visit_fields(S& s, V&& v) {
  v("horizon", s.horizon, field_doc("N_p, prediction steps"));
  v("prediction_step_periods", s.prediction_step_periods, field_doc("prediction step h in control periods"));
  v("settling_time", s.settling_time, field_doc("t_r of the reference filter, eq. (5) [s]"));
  v("pose_weight", s.pose_weight, field_doc("stage weight W on the pose error (x, y, z, alpha) [1/m², 1/rad²]"));
  v("terminal_weight", s.terminal_weight, field_doc("λ_J, weight of the terminal term [-]"));
  v("terminal_pose_weight", s.terminal_pose_weight, field_doc("terminal weight W_p on the pose"));
  v("terminal_velocity_weight", s.terminal_velocity_weight,
    field_doc("terminal weight W_v on the velocity [s²/m², s²/rad²]"));
  v("move_weight", s.move_weight, field_doc("move suppression, relative to the first move's curvature [-]"));
  v("pd_in_prediction", s.pd_in_prediction, field_doc("predict under Γ_NMPC + Γ_PD (True) or Γ_NMPC alone"));
  v("reference_feedforward", s.reference_feedforward,
    field_doc("add the reference's inverse-dynamics torque to Γ_NMPC + Γ_PD (prediction and output)"));
}


//! The weights of stage i (1..N_p) of the cost. Every stage weighs its pose residual with W; the
//! last one (i = N_p) adds the terminal term: λ_J W_p on the same pose residual and λ_J W_v on the
//! velocity residual (zero before it). A prediction that accumulates the terms one by one (the
//! automatic-differentiation path) uses pose and terminal_pose apart; one that weighs each
//! residual once uses pose_total().
struct StageWeights {
  Vec4 pose;           //!< W
  Vec4 terminal_pose;  //!< λ_J W_p at the last stage, else 0
  Vec4 velocity;       //!< λ_J W_v at the last stage, else 0

  //! The pose residual's whole weight: W + λ_J W_p at the last stage, W before it.
  Vec4 pose_total() const noexcept { return pose + terminal_pose; }
};

//! The weights of stage i of a horizon of `horizon` stages (StageWeights).
inline StageWeights stage_weights(const NmpcCostSettings& cost, int i, int horizon) noexcept {
  const bool last = i == horizon;
  return StageWeights{cost.pose_weight,
                      last ? Vec4(cost.terminal_weight * cost.terminal_pose_weight) : Vec4(Vec4::Zero()),
                      last ? Vec4(cost.terminal_weight * cost.terminal_velocity_weight) : Vec4(Vec4::Zero())};
}

//! The Gauss–Newton curvature weights of the residuals of step 1 in its acceleration Ẍ:
//! X(1) = … + ½h² Ẍ and V(1) = … + h Ẍ, so (½h²)² on the pose weight and h² on the velocity's.
inline Vec4 first_step_curvature(double h, const Vec4& pose_weight, const Vec4& velocity_weight) noexcept {
  const double hh = 0.5 * h * h;
  return (hh * hh) * pose_weight + (h * h) * velocity_weight;
}

//! Curvature per joint of the step-1 cost in the first torque, c_j = Σ_r w_r B_rj², with the
//! Gauss–Newton weights of step 1 as if it were the last stage (N_p = 1): (½h²)² (W + λ_J W_p)
//! on the pose and h² λ_J W_v on the velocity; B = M_c⁻¹ J_mᵀ is the torque-to-acceleration map
//! at the measured state.
inline Vec4 first_move_curvature(const NmpcCostSettings& cost, double h, const Mat4& B) noexcept {
  const double hh = 0.5 * h * h;
  // Not first_step_curvature(): (h² λ_J) W_v, not h² (λ_J W_v), the rounding ρ has always had
  // (the two agree to the bit for λ_J = 1, the default).
  const Vec4 weights =
      (hh * hh) * stage_weights(cost, 1, 1).pose_total() + (h * h * cost.terminal_weight) * cost.terminal_velocity_weight;
  Vec4 c;
  for (int j = 0; j < 4; ++j) c[j] = weights.dot(B.col(j).cwiseAbs2());
  return c;
}

//! ρ of the move suppression ρ Σ_j (ΔΓ_j / δ_j)²: move_weight × the mean over the joints of
//! a² δ_j² c_j (first_move_curvature), so that the setting is scale-free. a is the share of
//! the decision's move δ_j that the first period applies: 1 for a torque sequence (the
//! classical problem), the basis coefficient a(T_e) for the exponential parameterization.
inline double move_suppression_scale(const NmpcCostSettings& cost, double h, const Mat4& B, const Vec4& delta,
                                     double first_move_fraction = 1.0) noexcept {
  const Vec4 c = first_move_curvature(cost, h, B);
  const double a = first_move_fraction;
  double trace = 0.0;
  for (int j = 0; j < 4; ++j) trace += a * a * delta[j] * delta[j] * c[j];
  return cost.move_weight * trace / 4.0;
}

}  // namespace veloce
