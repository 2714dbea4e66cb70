// The exponential parameterization of seed eq. (6)–(12): conditions (8) and (9), the 2×2
// system (11) for q >= 2, the consistent q = 1 reading, saturation (7), validation.
#include <cmath>

#include <gtest/gtest.h>

#include <veloce/error.hpp>
#include <veloce/parameterization.hpp>

#include "eigen_testing.hpp"

namespace veloce {
namespace {

ParameterizationSettings settings_with_q(int q) {
  ParameterizationSettings s;
  s.q = q;
  s.delta_max = Vec4(0.05, 0.04, 0.03, 0.02);
  return s;
}

DecisionVector decision(int dim, double p, double s) {
  DecisionVector d(dim);
  for (int j = 0; j < 4; ++j) d[j] = p * (1.0 - 0.3 * j);
  for (int j = 4; j < dim; ++j) d[j] = s + 0.1 * (j - 4);
  return d;
}

class ParameterizationConditions : public ::testing::TestWithParam<int> {};

TEST_P(ParameterizationConditions, ContinuityAndFirstMoveHold) {
  const int q = GetParam();
  const ExponentialParameterization param(settings_with_q(q));
  EXPECT_EQ(param.dimension(), q == 1 ? 4 : 8);
  const Vec4 last(1.5, -2.0, 0.3, 7.9);
  const DecisionVector d = decision(param.dimension(), 0.7, -0.4);
  // (8): Γ(0) = Γ(k−1)
  EXPECT_EIGEN_NEAR(param.torque(d, last, param.basis(0.0)), last, 1e-12);
  // (9): Γ(T_e) − Γ(k−1) = p δ_max
  const Vec4 first = param.torque(d, last, param.basis(param.period()));
  const Vec4 expected = last + d.head<4>().cwiseProduct(param.settings().delta_max);
  EXPECT_EIGEN_NEAR(first, expected, 1e-12);
}

TEST_P(ParameterizationConditions, SequenceIsTheExponentialFormOfEq6) {
  const int q = GetParam();
  const ExponentialParameterization param(settings_with_q(q));
  const ParameterizationSettings& s = param.settings();
  const double last = 2.5, p = -0.6, sp = 0.3;
  double a1 = 0, a2 = 0, gs = 0;
  param.coefficients(p, sp, last, a1, a2, gs);
  // Eq. (11) as written: α₁ + α₂ = Γ(k−1) − Γ*, α₁(e^{−λT_e} − 1) + α₂(e^{−qλT_e} − 1) = p δ
  EXPECT_NEAR(a1 + a2, last - gs, 1e-12);
  const double lhs = a1 * std::expm1(-s.lambda * param.period()) + a2 * std::expm1(-q * s.lambda * param.period());
  EXPECT_NEAR(lhs, p * s.delta_max[0], 1e-12);
  DecisionVector d = DecisionVector::Zero(param.dimension());
  d[0] = p;
  if (q != 1) d[4] = sp;
  for (double tau : {0.0, 1e-4, 5e-4, 3e-3, 0.02}) {
    const double direct = gs + a1 * std::exp(-s.lambda * tau) + a2 * std::exp(-q * s.lambda * tau);
    const Vec4 gamma = param.torque(d, Vec4::Constant(last), param.basis(tau));
    EXPECT_NEAR(gamma[0], direct, 1e-9) << "tau = " << tau;
  }
}

INSTANTIATE_TEST_SUITE_P(Q, ParameterizationConditions, ::testing::Values(1, 2, 3, 5));

TEST(Parameterization, QEqualsOneFixesTheStationaryTorqueByP) {
  const ExponentialParameterization param(settings_with_q(1));
  const ParameterizationSettings& s = param.settings();
  double a1 = 0, a2 = 0, gs = 0;
  param.coefficients(0.5, 0.0, 1.0, a1, a2, gs);
  EXPECT_NEAR(gs, 1.0 + 0.5 * s.delta_max[0] / (1.0 - std::exp(-s.lambda * param.period())), 1e-12);
  EXPECT_EQ(a2, 0.0);
  // The sequence approaches Γ* with rate λ.
  DecisionVector d = DecisionVector::Zero(4);
  d[0] = 0.5;
  const Vec4 far = param.torque(d, Vec4::Constant(1.0), param.basis(1.0));
  EXPECT_NEAR(far[0], gs, 1e-9);
}

TEST(Parameterization, SaturationIsEq7) {
  const ExponentialParameterization param;
  EXPECT_EIGEN_NEAR(param.saturate(Vec4(9, -9, 7.9, -8.1)), Vec4(8, -8, 7.9, -8), 0.0);
}

TEST(Parameterization, RejectsInvalidSettings) {
  ParameterizationSettings s;
  s.lambda = -1;
  EXPECT_NE(s.validation_error().find("lambda"), std::string::npos);
  EXPECT_THROW(ExponentialParameterization{s}, InvalidArgument);
  s = ParameterizationSettings{};
  s.q = 0;
  EXPECT_NE(s.validation_error().find("q"), std::string::npos);
  s = ParameterizationSettings{};
  s.delta_max[2] = 0.0;
  EXPECT_NE(s.validation_error().find("delta_max"), std::string::npos);
  s = ParameterizationSettings{};
  s.torque_limit = NAN;
  EXPECT_NE(s.validation_error().find("torque_limit"), std::string::npos);
  // T_e is the owner's one setting, given to the constructor and checked against λ there.
  s = ParameterizationSettings{};
  EXPECT_EQ(ExponentialParameterization(s).period(), kDefaultPeriod);
  EXPECT_NE(parameterization_period_error(s, 0.0).find("period"), std::string::npos);
  EXPECT_NE(parameterization_period_error(s, 1.0).find("period must lie in"), std::string::npos);  // the plant's range
  {
    ParameterizationSettings fast = s;
    fast.lambda = 1000.0;
    EXPECT_NE(parameterization_period_error(fast, 0.1).find("lambda * period"), std::string::npos);  // λ T_e = 100
  }
  EXPECT_TRUE(parameterization_period_error(s, 2e-4).empty());
  EXPECT_THROW(ExponentialParameterization(s, -1e-4), InvalidArgument);
  EXPECT_DOUBLE_EQ(ExponentialParameterization(s, 2e-4).period(), 2e-4);
}

}  // namespace
}  // namespace veloce
