#pragma once
//! Exponential parameterization of the future torque sequence (seed eq. 6–12, docs/controllers.md).
//!
//! Read consistently, the sequence starts at the last applied NMPC torque Γ(k−1):
//!   Γ(τ) = Γ* + α₁ e^{−λτ} + α₂ e^{−qλτ},   τ = time since k−1,
//! with continuity (8) Γ(0) = Γ(k−1) and the first move (9) Γ(T_e) − Γ(k−1) = p δ_max.
//! q = 1 (Table II): the exponentials coincide, the 2×2 system (11) is singular and the
//! consistent reading is one exponential with Γ* fixed by p; the decision is p ∈ [−1, 1]⁴.
//! q ≥ 2: the decision is (p, s) ∈ [−1, 1]⁸ with Γ* = s Γ_max, and (α₁, α₂) solve (11).
//! Either way Γ(τ) is affine in the decision, per joint:  Γ_j(τ) = base_j(τ) + a(τ) p_j + b(τ) s_j.

#include <array>
#include <string>

#include <Eigen/Core>

#include <veloce/types.hpp>
#include <veloce/error.hpp>
#include <veloce/field_list.hpp>

namespace veloce {

constexpr int kMaxDecision = 8;   //!< (p, s) for q ≥ 2

//! The decision vector, normalized to the box [−1, 1]^n; fixed capacity, no heap.
using DecisionVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxDecision, 1>;

//! Settings of the exponential parameterization. Defaults: Table II, δ_max of docs/controllers.md.
struct ParameterizationSettings {
  double lambda = 180.0;       //!< λ, decay rate of the exponentials [1/s]
  int q = 1;                   //!< ratio of the second rate; 1 or >= 2
  Vec4 delta_max = Vec4::Constant(0.05);  //!< largest torque change per period, eq. (9) [N m]
  double torque_limit = 8.0;   //!< Γ ∈ [−limit, limit], eq. (7) [N m]

  std::string validation_error() const;
  int dimension() const noexcept { return q == 1 ? 4 : 8; }
};

//! What the period T_e [s] must satisfy for these settings, or empty: positive and finite, and
//! λ T_e <= 50 (beyond it the exponentials vanish within one period).
std::string parameterization_period_error(const ParameterizationSettings& settings, double period);

//! The field list of ParameterizationSettings (field_list.hpp).
template <class S, class V, field_list_for<S, ParameterizationSettings> = 0>
void visit_fields(S& s, V&& v) {
  v("lambda", s.lambda, field_doc("λ, decay rate of the exponential parameterization [1/s] (Table II: 180)"));
  v("q", s.q, field_doc("ratio of the second exponential's rate: 1 (Table II) or >= 2"));
  v("delta_max", s.delta_max,
    field_doc("largest NMPC torque change per period, eq. (9), scalar or (4,) [N m]"));
  v("torque_limit", s.torque_limit,
    field_doc("bound on the NMPC torque sequence, eq. (7) [N m]").flat_name("nmpc_torque_limit"));
}

//! Coefficients of Γ_j(τ) = base_scale(τ) Γ_j(k−1) + a(τ) δ_j p_j + b(τ) Γ_max s_j.
struct ExponentialBasis {
  double base_scale = 1.0;  //!< multiplies Γ(k−1)
  double a = 0.0;           //!< multiplies δ_max p (the first-move fraction)
  double b = 0.0;           //!< multiplies Γ* = Γ_max s (zero for q = 1)
};

//! Evaluates the parameterization at chosen instants τ; the exponentials are computed once.
class ExponentialParameterization {
 public:
  //! T_e is the control period [s] (the owner's one setting of it). Throws InvalidArgument when
  //! the settings or the period are invalid (parameterization_period_error).
  explicit ExponentialParameterization(const ParameterizationSettings& settings = {}, double period = kDefaultPeriod);
  //! Settings and period validated by the owner (error.hpp).
  ExponentialParameterization(const ParameterizationSettings& settings, double period, Prevalidated);

  const ParameterizationSettings& settings() const noexcept { return settings_; }
  //! T_e [s].
  double period() const noexcept { return period_; }
  int dimension() const noexcept { return settings_.dimension(); }

  //! The basis at τ [s] after k−1 (τ = T_e is the torque applied at k).
  ExponentialBasis basis(double tau) const noexcept;

  //! Unsaturated Γ(τ) for a decision and the last torque.
  Vec4 torque(const DecisionVector& decision, const Vec4& last, const ExponentialBasis& basis) const noexcept;

  //! Eq. (7): Sat to [−limit, limit].
  Vec4 saturate(const Vec4& torque) const noexcept {
    return torque.cwiseMax(-settings_.torque_limit).cwiseMin(settings_.torque_limit);
  }

  //! The decision that continues a plan one period later (the shifted warm start): the plan
  //! Γ(τ) of `decision` from Γ(k−1) = `last`, seen from k with Γ(k) = Γ(k−1) + p δ_max, is
  //! again of the form (6) with the same Γ*, its exponentials decayed by one period. Exact for
  //! q = 1 (p' = e^{−λT_e} p) and q ≥ 2 while Γ(k) was not saturated.
  DecisionVector shifted(const DecisionVector& decision, const Vec4& last) const noexcept;

  //! (α₁, α₂, Γ*) of eq. (11) for one joint, for tests and documentation.
  void coefficients(double p, double s, double last, double& alpha1, double& alpha2,
                    double& gamma_star) const noexcept;

 private:
  ParameterizationSettings settings_;
  double period_;
  double e1_ = 0.0;  // e^{−λ T_e} − 1
  double e2_ = 0.0;  // e^{−qλ T_e} − 1
};

}  // namespace veloce
