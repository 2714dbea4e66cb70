// The NMPC-PD law of nmpc_pd_law.hpp on a stub subproblem: the order of one step, the sum and
// saturation of eq. (13), the optional PD term, the fault latch, and no allocation.

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include <veloce/nmpc_pd_law.hpp>

#include "alloc_counter.hpp"
#include "eigen_testing.hpp"
#include "paper_fixtures.hpp"

namespace veloce {
namespace {

using testing::model;
using testing::scenario;

// Records what the law asks of its problem; its answers are set by the test.
struct StubProblem {
  ModelStatus prepare_status = ModelStatus::kOk;
  ReferenceSample now;
  Vec4 feedforward_torque = Vec4::Zero();
  Vec4 qd_for_pd = Vec4::Zero();
  int prepared = 0;
  Vec4 last_torque_seen = Vec4::Constant(std::numeric_limits<double>::quiet_NaN());
  double t_seen = std::numeric_limits<double>::quiet_NaN();
  Vec4 torque_predicted_with = Vec4::Zero();
  Mat4 gain = Mat4::Identity();

  ModelStatus prepare(const Vec4&, const Vec4&, const Measurement& measurement, const Reference&, double t,
                      const Vec4& last_torque, const Vec4&, PdVelocity) noexcept {
    ++prepared;
    last_torque_seen = last_torque;
    t_seen = t;
    qd_for_pd = measurement.qd;
    return prepare_status;
  }
  const ReferenceSample& reference_now() const noexcept { return now; }
  const Vec4& pd_velocity() const noexcept { return qd_for_pd; }
  Vec4 feedforward() const noexcept { return feedforward_torque; }
  const Mat4& input_gain() const noexcept { return gain; }
  Vec4 acceleration(const Vec4& torque) noexcept {
    torque_predicted_with = torque;
    return Vec4::Zero();
  }
};

class NmpcPdLawTest : public ::testing::Test {
 protected:
  NmpcPdLawTest() {
    measurement.q = scenario().sample(0.0).q;
    problem.now = scenario().sample(0.0);
    problem.now.q += Vec4(1e-3, -2e-3, 0.5e-3, 1e-3);  // a joint error the PD term answers
    problem.now.qd = Vec4(0.1, 0.0, -0.1, 0.2);
  }
  Measurement measurement;
  StubProblem problem;
};

TEST_F(NmpcPdLawTest, SumsNmpcPdAndFeedforwardThenSaturates) {
  NmpcPdLawSettings s;
  NmpcPdLaw<StubProblem> law(model(), s);
  problem.feedforward_torque = Vec4(0.5, -0.25, 0.0, 7.9);
  const Vec4 nmpc(1.0, 2.0, -3.0, 1.0);
  Vec4 torque;
  const StepInfo info = law.step(problem, measurement, scenario(), 0.0, torque, [&](StepInfo& i, Vec4& g) {
    i.iterations = 3;
    g = nmpc;
  });
  const Vec4 pd = pd_law(s.pd, measurement.q, measurement.qd, problem.now.q, problem.now.qd);
  EXPECT_GT(pd.cwiseAbs().minCoeff(), 0.1);  // the PD term is really in the sum
  const Vec4 expected = (nmpc + pd + problem.feedforward_torque).cwiseMax(-s.pd.torque_limit).cwiseMin(s.pd.torque_limit);
  EXPECT_EIGEN_NEAR(torque, expected, 0.0);
  EXPECT_DOUBLE_EQ(torque[3], s.pd.torque_limit);  // joint 4 is past the limit: Sat (eq. 13)
  EXPECT_EIGEN_NEAR(law.pd_torque(), pd, 0.0);
  EXPECT_EIGEN_NEAR(law.nmpc_torque(), nmpc, 0.0);
  EXPECT_EIGEN_NEAR(problem.torque_predicted_with, torque, 0.0);  // the observer predicts with Γ applied
  EXPECT_EQ(info.status, ControllerStatus::kOk);
  EXPECT_EQ(info.iterations, 3);
  EXPECT_GE(info.compute_us, 0.0);
}

TEST_F(NmpcPdLawTest, WithoutThePdTermTheTorqueIsTheNmpcTorque) {
  NmpcPdLawSettings s;
  s.pd_term = false;
  NmpcPdLaw<StubProblem> law(model(), s);
  Vec4 torque;
  law.step(problem, measurement, scenario(), 0.0, torque, [](StepInfo&, Vec4& g) { g = Vec4(1, -2, 3, -4); });
  EXPECT_EIGEN_NEAR(torque, Vec4(1, -2, 3, -4), 0.0);
  EXPECT_EIGEN_NEAR(law.pd_torque(), Vec4::Zero(), 0.0);
}

TEST_F(NmpcPdLawTest, ThePreparedProblemStartsFromTheLastNmpcTorque) {
  NmpcPdLaw<StubProblem> law(model(), NmpcPdLawSettings{});
  Vec4 torque;
  law.step(problem, measurement, scenario(), 0.0, torque, [](StepInfo&, Vec4& g) { g = Vec4(0.5, 0.5, 0.5, 0.5); });
  EXPECT_EIGEN_NEAR(problem.last_torque_seen, Vec4::Zero(), 0.0);
  // A solve that holds (leaves Γ_NMPC alone) keeps Γ(k−1) for the next step.
  law.step(problem, measurement, scenario(), 1e-4, torque, [](StepInfo&, Vec4&) {});
  EXPECT_EIGEN_NEAR(problem.last_torque_seen, Vec4::Constant(0.5), 0.0);
  EXPECT_EIGEN_NEAR(law.nmpc_torque(), Vec4::Constant(0.5), 0.0);
  EXPECT_DOUBLE_EQ(problem.t_seen, 1e-4);
}

TEST_F(NmpcPdLawTest, AFaultIsZeroTorqueLatchedUntilResetAndNeverSolves) {
  NmpcPdLaw<StubProblem> law(model(), NmpcPdLawSettings{});
  int solves = 0;
  auto solve = [&](StepInfo&, Vec4& g) {
    ++solves;
    g = Vec4::Constant(1.0);
  };
  Vec4 torque = Vec4::Constant(3.0);
  StepInfo info = law.step(problem, measurement, scenario(), std::numeric_limits<double>::quiet_NaN(), torque, solve);
  EXPECT_EQ(info.status, ControllerStatus::kFault);
  EXPECT_EIGEN_NEAR(torque, Vec4::Zero(), 0.0);
  EXPECT_TRUE(law.faulted());
  EXPECT_EQ(problem.prepared, 0);  // faulted before the problem was touched
  info = law.step(problem, measurement, scenario(), 0.0, torque, solve);  // a valid step: still latched
  EXPECT_EQ(info.status, ControllerStatus::kFault);
  EXPECT_EQ(solves, 0);
  law.reset();
  info = law.step(problem, measurement, scenario(), 0.0, torque, solve);
  EXPECT_EQ(info.status, ControllerStatus::kOk);
  EXPECT_EQ(solves, 1);
}

TEST_F(NmpcPdLawTest, AProblemThatCannotBePreparedFaults) {
  NmpcPdLaw<StubProblem> law(model(), NmpcPdLawSettings{});
  problem.prepare_status = ModelStatus::kParallelSingularity;
  Vec4 torque = Vec4::Constant(3.0);
  bool solved = false;
  const StepInfo info = law.step(problem, measurement, scenario(), 0.0, torque, [&](StepInfo&, Vec4&) { solved = true; });
  EXPECT_EQ(info.status, ControllerStatus::kFault);
  EXPECT_FALSE(solved);
  EXPECT_EIGEN_NEAR(torque, Vec4::Zero(), 0.0);
}

TEST_F(NmpcPdLawTest, AnImplausibleMeasurementFaults) {
  NmpcPdLaw<StubProblem> law(model(), NmpcPdLawSettings{});
  measurement.qd[2] = std::numeric_limits<double>::infinity();
  Vec4 torque;
  EXPECT_EQ(law.step(problem, measurement, scenario(), 0.0, torque, [](StepInfo&, Vec4&) {}).status,
            ControllerStatus::kFault);
}

TEST_F(NmpcPdLawTest, AStepAllocatesNothing) {
  NmpcPdLaw<StubProblem> law(model(), NmpcPdLawSettings{});
  Vec4 torque;
  law.step(problem, measurement, scenario(), 0.0, torque, [](StepInfo&, Vec4& g) { g.setConstant(0.1); });
  testing::AllocationCounter counter;
  for (int k = 1; k < 100; ++k) {
    law.step(problem, measurement, scenario(), k * 1e-4, torque, [](StepInfo&, Vec4& g) { g.setConstant(0.1); });
  }
  EXPECT_EQ(counter.count(), 0);
}

}  // namespace
}  // namespace veloce
