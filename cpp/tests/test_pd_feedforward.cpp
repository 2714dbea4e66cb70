// The PD + inverse-dynamics feedforward baseline: its law, exact tracking of a plant that is
// its model, faults, settings validation and the real-time promise (no allocation).
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include <veloce/error.hpp>
#include <veloce/pd_controller.hpp>
#include <veloce/pd_feedforward.hpp>
#include <veloce/plant.hpp>
#include <veloce/simulation.hpp>
#include <veloce/trajectory.hpp>

#include "alloc_counter.hpp"
#include "eigen_testing.hpp"
#include "paper_fixtures.hpp"

namespace veloce {
namespace {

using testing::model;
using testing::scenario;

TEST(PdFeedforward, IsTheSaturatedSumOfInverseDynamicsAndPd) {
  PdFeedforwardController c(model());
  const double t = 0.1;  // accelerating in the first motion
  const ReferenceSample r = scenario().sample(t);
  const Measurement m{r.q + Vec4(1e-4, -2e-4, 0.0, 5e-5), r.qd + Vec4(0.01, 0.0, -0.02, 0.0)};
  Vec4 torque;
  EXPECT_EQ(c.step(m, scenario(), t, torque).status, ControllerStatus::kOk);
  Vec4 tau_id;
  ASSERT_EQ(model().inverse_dynamics(r.X, r.Xd, r.Xdd, tau_id), ModelStatus::kOk);
  // The same torque from the joint-space form M q̈ + N q̇ + G.
  JointDynamics jd;
  ASSERT_EQ(model().joint_dynamics(r.X, r.Xd, jd), ModelStatus::kOk);
  EXPECT_EIGEN_NEAR(tau_id, jd.M * r.qdd + jd.Nqd + jd.G, 1e-9);
  EXPECT_GT((tau_id - jd.G).cwiseAbs().maxCoeff(), 0.1);  // the motion matters, not only gravity
  const Vec4 expected = (tau_id + 4000.0 * (r.q - m.q) + 110.0 * (r.qd - m.qd)).cwiseMax(-8.0).cwiseMin(8.0);
  EXPECT_EIGEN_NEAR(torque, expected, 1e-12);
  EXPECT_EIGEN_NEAR(c.feedforward_torque(), tau_id, 1e-12);
}

TEST(PdFeedforward, ScaleZeroIsThePd) {
  PdFeedforwardSettings s;
  s.feedforward_scale = 0.0;
  PdFeedforwardController c(model(), s);
  PdController pd;
  const ReferenceSample r = scenario().sample(2.3);
  const Measurement m{r.q + Vec4::Constant(1e-4), r.qd};
  Vec4 a, b;
  c.step(m, scenario(), 2.3, a);
  pd.step(m, scenario(), 2.3, b);
  EXPECT_EIGEN_NEAR(a, b, 1e-15);
}

TEST(PdFeedforward, TracksAPlantThatIsItsModelAtIntegrationAccuracy) {
  PdFeedforwardController ff(model());
  PdController pd;
  Plant p1(Params{}, PlantOptions::ideal()), p2(Params{}, PlantOptions::ideal());
  const SimulationLog a = simulate(ff, scenario(), p1);
  const SimulationLog b = simulate(pd, scenario(), p2);
  ASSERT_TRUE(a.error.empty() && b.error.empty());
  const RunMetrics& mf = a.metrics;
  const RunMetrics& mp = b.metrics;
  std::printf("ideal plant, true RMSE tra: PD+FF %.3g mm, PD %.3g mm; max |tau| PD+FF %.3g N m\n",
              mf.true_rmse_tra_mm, mp.true_rmse_tra_mm, mf.max_abs_torque_nm);
  EXPECT_LT(mf.max_abs_torque_nm, 8.0);  // never saturated: the feedforward is exact
  EXPECT_LT(mf.true_rmse_tra_mm, 1e-4);
  EXPECT_LT(mf.max_err_tra_mm, 1e-3);
  EXPECT_LT(mf.true_rmse_q_deg, 1e-5);
  EXPECT_LT(mf.true_rmse_tra_mm, 1e-3 * mp.true_rmse_tra_mm);  // orders of magnitude below the PD
  EXPECT_LT(mf.true_rmse_rot_deg, 1e-3 * mp.true_rmse_rot_deg);
}

TEST(PdFeedforward, ABadMeasurementLatchesAFault) {
  PdFeedforwardController c(model());
  Vec4 torque = Vec4::Constant(1.0);
  const Measurement bad{Vec4(NAN, 0, 0, 0), Vec4::Zero()};
  EXPECT_EQ(c.step(bad, scenario(), 0.1, torque).status, ControllerStatus::kFault);
  EXPECT_TRUE(c.faulted());
  EXPECT_EIGEN_NEAR(torque, Vec4::Zero(), 0.0);
  const ReferenceSample r = scenario().sample(0.1);
  EXPECT_EQ(c.step({r.q, r.qd}, scenario(), 0.1, torque).status, ControllerStatus::kFault);  // latched
  c.reset();
  EXPECT_EQ(c.step({r.q, r.qd}, scenario(), 0.1, torque).status, ControllerStatus::kOk);
}

TEST(PdFeedforward, ANonFiniteTimeLatchesAFault) {
  const ReferenceSample r = scenario().sample(0.1);
  for (const double t : {static_cast<double>(NAN), static_cast<double>(INFINITY), -static_cast<double>(INFINITY)}) {
    PdFeedforwardController c(model());
    Vec4 torque = Vec4::Constant(1.0);
    EXPECT_EQ(c.step({r.q, r.qd}, scenario(), t, torque).status, ControllerStatus::kFault) << t;
    EXPECT_TRUE(c.faulted());
    EXPECT_EIGEN_NEAR(torque, Vec4::Zero(), 0.0);
    EXPECT_EIGEN_NEAR(c.feedforward_torque(), Vec4::Zero(), 0.0);
    EXPECT_EQ(c.step({r.q, r.qd}, scenario(), 0.1, torque).status, ControllerStatus::kFault);  // latched
    c.reset();
    EXPECT_EQ(c.step({r.q, r.qd}, scenario(), 0.1, torque).status, ControllerStatus::kOk);
  }
}

TEST(PdFeedforward, RejectsInvalidSettings) {
  PdFeedforwardSettings s;
  s.feedforward_scale = -1.0;
  EXPECT_NE(s.validation_error().find("feedforward_scale"), std::string::npos);
  EXPECT_THROW(PdFeedforwardController(model(), s), InvalidArgument);
  s = PdFeedforwardSettings{};
  s.feedforward_scale = NAN;
  EXPECT_THROW(PdFeedforwardController(model(), s), InvalidArgument);
  s = PdFeedforwardSettings{};
  s.pd.kd = -2.0;
  EXPECT_NE(s.validation_error().find("pd.kd"), std::string::npos) << s.validation_error();
  EXPECT_TRUE(PdFeedforwardSettings{}.validation_error().empty());
}

TEST(PdFeedforward, StepDoesNotAllocate) {
  PdFeedforwardController c(model());
  Plant plant;
  plant.reset(scenario().sample(0.0).X);
  long allocations = 0;
  for (int k = 0; k < 2000; ++k) {
    const Measurement m{plant.measured_position(), plant.measured_velocity()};
    Vec4 torque;
    {
      testing::AllocationCounter counter;
      c.step(m, scenario(), k * 1e-4, torque);
      allocations += counter.count();
    }
    ASSERT_EQ(plant.step(torque).status, ModelStatus::kOk);
  }
  EXPECT_EQ(allocations, 0);
}

}  // namespace
}  // namespace veloce
