#include <veloce/parameterization.hpp>

#include <cmath>
#include <sstream>

#include <veloce/error.hpp>

namespace veloce {

std::string ParameterizationSettings::validation_error() const {
  std::ostringstream msg;
  if (!(std::isfinite(lambda) && lambda > 0.0)) {
    msg << "lambda must be positive and finite, got " << lambda;
  } else if (q < 1) {
    msg << "q must be 1 or an integer >= 2, got " << q;
  } else if (!delta_max.allFinite() || (delta_max.array() <= 0.0).any()) {
    msg << "delta_max must be positive and finite for every joint";
  } else if (!(std::isfinite(torque_limit) && torque_limit > 0.0)) {
    msg << "torque_limit must be positive and finite, got " << torque_limit;
  }
  return msg.str();
}

std::string parameterization_period_error(const ParameterizationSettings& settings, double period) {
  std::ostringstream msg;
  if (!(std::isfinite(period) && period > 0.0)) {
    msg << "period must be positive and finite, got " << period;
  } else if (!(period >= 1e-7 && period <= 0.1)) {  // the plant's range (PlantOptions), as the observer's
    msg << "period must lie in [1e-7, 0.1] s, got " << period;
  } else if (settings.lambda * period > 50.0) {
    msg << "parameterization.lambda * period must be <= 50 (the exponentials vanish in one period), got "
        << settings.lambda * period;
  }
  return msg.str();
}

ExponentialParameterization::ExponentialParameterization(const ParameterizationSettings& settings, double period)
    : ExponentialParameterization((require_valid(settings.validation_error().empty()
                                                     ? parameterization_period_error(settings, period)
                                                     : settings.validation_error(),
                                                 "parameterization"),
                                   settings),
                                  period, Prevalidated{}) {}

ExponentialParameterization::ExponentialParameterization(const ParameterizationSettings& settings, double period,
                                                         Prevalidated)
    : settings_(settings), period_(period) {
  e1_ = std::expm1(-settings_.lambda * period_);
  e2_ = std::expm1(-settings_.q * settings_.lambda * period_);
}

ExponentialBasis ExponentialParameterization::basis(double tau) const noexcept {
  ExponentialBasis out;
  const double lam = settings_.lambda;
  if (settings_.q == 1) {
    // Γ = Γ(k−1) + p δ (1 − e^{−λτ}) / (1 − e^{−λT_e})
    out.base_scale = 1.0;
    out.a = std::expm1(-lam * tau) / e1_;
    out.b = 0.0;
  } else {
    // α₁ = (E₂ (Γ(k−1) − Γ*) − pδ) / (E₂ − E₁),  α₂ = (pδ − E₁ (Γ(k−1) − Γ*)) / (E₂ − E₁)
    const double x1 = std::exp(-lam * tau), x2 = std::exp(-settings_.q * lam * tau);
    const double det = e2_ - e1_;
    out.base_scale = (e2_ * x1 - e1_ * x2) / det;
    out.a = (x2 - x1) / det;
    out.b = 1.0 - out.base_scale;
  }
  return out;
}

Vec4 ExponentialParameterization::torque(const DecisionVector& decision, const Vec4& last,
                                         const ExponentialBasis& basis) const noexcept {
  Vec4 out;
  for (int j = 0; j < 4; ++j) {
    out[j] = basis.base_scale * last[j] + basis.a * settings_.delta_max[j] * decision[j];
    if (settings_.q != 1) out[j] += basis.b * settings_.torque_limit * decision[4 + j];
  }
  return out;
}

DecisionVector ExponentialParameterization::shifted(const DecisionVector& decision, const Vec4& last) const noexcept {
  DecisionVector out = decision;
  const double x1 = e1_ + 1.0;  // e^{−λ T_e}
  if (settings_.q == 1) {
    out.head<4>() *= x1;
    return out;
  }
  const double x2 = e2_ + 1.0;  // e^{−qλ T_e}
  const double det = e2_ - e1_;
  for (int j = 0; j < 4; ++j) {
    const double pd = decision[j] * settings_.delta_max[j];
    const double rest = last[j] - decision[4 + j] * settings_.torque_limit;  // Γ(k−1) − Γ*
    const double alpha1 = (e2_ * rest - pd) / det, alpha2 = (pd - e1_ * rest) / det;
    // Γ'(T_e) − Γ(k) = α₁ e^{−λT_e} E₁ + α₂ e^{−qλT_e} E₂, E = e^{−·T_e} − 1
    out[j] = (alpha1 * x1 * e1_ + alpha2 * x2 * e2_) / settings_.delta_max[j];
  }
  return out;
}

void ExponentialParameterization::coefficients(double p, double s, double last, double& alpha1,
                                               double& alpha2, double& gamma_star) const noexcept {
  const double pd = p * settings_.delta_max[0];
  if (settings_.q == 1) {
    gamma_star = last - pd / e1_;
    alpha1 = last - gamma_star;
    alpha2 = 0.0;
  } else {
    gamma_star = s * settings_.torque_limit;
    const double det = e2_ - e1_;
    alpha1 = (e2_ * (last - gamma_star) - pd) / det;
    alpha2 = (pd - e1_ * (last - gamma_star)) / det;
  }
}

}  // namespace veloce
