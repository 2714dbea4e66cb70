// The model-based state observer: convergence, offset-free disturbance estimation, validation.
#include <cmath>

#include <gtest/gtest.h>

#include <veloce/error.hpp>
#include <veloce/state_observer.hpp>

#include "eigen_testing.hpp"

namespace veloce {
namespace {

// A true motion with constant acceleration a, sampled at T_e; the observer's model predicts
// acceleration a − bias (it misses `bias`).
void run(StateObserver& obs, const Vec4& a, const Vec4& bias, int steps, Vec4& X, Vec4& V) {
  const double T = obs.period();
  X = Vec4(0.01, -0.02, -0.6, 0.1);
  V = Vec4(0.1, 0.0, -0.05, 0.2);
  obs.update(X + Vec4::Constant(1e-4), V + Vec4::Constant(0.01));  // initialised off the truth
  for (int k = 0; k < steps; ++k) {
    obs.predict(a - bias);
    X += T * V + 0.5 * T * T * a;
    V += T * a;
    obs.update(X, Vec4::Zero());  // the measured velocity is ignored after initialisation
  }
}

TEST(StateObserver, ConvergesToTheTrueStateWithAnExactModel) {
  StateObserver obs;
  Vec4 X, V;
  const Vec4 a(1.0, -2.0, 0.5, 10.0);
  run(obs, a, Vec4::Zero(), 2000, X, V);
  EXPECT_EIGEN_NEAR(obs.pose(), X, 1e-10);
  EXPECT_EIGEN_NEAR(obs.velocity(), V, 1e-8);
  EXPECT_EIGEN_NEAR(obs.disturbance(), Vec4::Zero(), 1e-5);
}

TEST(StateObserver, EstimatesAConstantModelErrorAndRemovesItsOffset) {
  StateObserver obs;
  Vec4 X, V;
  const Vec4 a(1.0, -2.0, 0.5, 10.0), bias(0.3, -0.2, 1.5, -40.0);
  run(obs, a, bias, 4000, X, V);
  EXPECT_EIGEN_NEAR(obs.disturbance(), bias, 1e-4 * 40.0);
  EXPECT_EIGEN_NEAR(obs.pose(), X, 1e-10);
  EXPECT_EIGEN_NEAR(obs.velocity(), V, 1e-7);
}

TEST(StateObserver, WithoutDisturbanceEstimationAModelErrorLeavesAnOffset) {
  ObserverSettings s;
  s.estimate_disturbance = false;
  StateObserver obs(s);
  Vec4 X, V;
  const Vec4 bias(0.0, 0.0, 1.5, 0.0);
  run(obs, Vec4::Zero(), bias, 4000, X, V);
  // Steady state of the discrete second-order observer: the predicted pose error settles at
  // T² b / l₂ = b / ω², and the correction leaves (1 − l₁) of it.
  const double w = 2 * M_PI * s.bandwidth_hz, l1 = 2 * s.damping * w * obs.period();
  const double expected = (1 - l1) * bias[2] / (w * w);
  EXPECT_NEAR(X[2] - obs.pose()[2], expected, 1e-6 * expected);
}

TEST(StateObserver, DisabledItPassesTheMeasurementThrough) {
  ObserverSettings s;
  s.enabled = false;
  StateObserver obs(s);
  obs.update(Vec4(1, 2, 3, 4), Vec4(5, 6, 7, 8));
  obs.predict(Vec4::Constant(100.0));
  EXPECT_EIGEN_NEAR(obs.pose(), Vec4(1, 2, 3, 4), 0.0);
  obs.update(Vec4(2, 2, 3, 4), Vec4(0, 0, 0, 0));
  EXPECT_EIGEN_NEAR(obs.pose(), Vec4(2, 2, 3, 4), 0.0);
  EXPECT_EIGEN_NEAR(obs.velocity(), Vec4::Zero(), 0.0);
}

TEST(StateObserver, RejectsInvalidSettings) {
  ObserverSettings s;
  s.bandwidth_hz = 0.0;
  EXPECT_THROW(StateObserver{s}, InvalidArgument);
  // The gains against T_e (the owner's one period, given to the constructor).
  s = ObserverSettings{};
  s.bandwidth_hz = 1e4;  // 3 ω T_e > 1 at T_e = 0.1 ms
  EXPECT_TRUE(s.validation_error().empty());
  EXPECT_NE(observer_period_error(s, kDefaultPeriod).find("bandwidth_hz"), std::string::npos);
  EXPECT_THROW(StateObserver(s, kDefaultPeriod), InvalidArgument);
  EXPECT_TRUE(observer_period_error(s, 1e-6).empty());  // fine at 1 MHz
  s = ObserverSettings{};
  EXPECT_NE(observer_period_error(s, -1.0).find("period"), std::string::npos);
  EXPECT_THROW(StateObserver(s, 0.0), InvalidArgument);
  EXPECT_DOUBLE_EQ(StateObserver(s, 2e-4).period(), 2e-4);
}

}  // namespace
}  // namespace veloce
