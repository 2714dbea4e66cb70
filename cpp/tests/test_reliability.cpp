// Reliability (issue 12): a NaN or infinite time is a fault inside every controller's step(),
// handled like a NaN measurement; the simulation log keeps every N-th period in a log
// preallocated to the kept rows.
#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include <veloce/classical_nmpc.hpp>
#include <veloce/error.hpp>
#include <veloce/ex_fast_nmpc_pd.hpp>
#include <veloce/nlopt_parameterized_nmpc.hpp>
#include <veloce/pd_controller.hpp>
#include <veloce/simulation.hpp>
#include <veloce/trajectory.hpp>

#include "alloc_counter.hpp"
#include "eigen_testing.hpp"
#include "paper_fixtures.hpp"

namespace veloce {
namespace {

using testing::model;
using testing::scenario;

std::unique_ptr<Controller> make(const std::string& kind) {
  if (kind == "pd") return std::make_unique<PdController>();
  if (kind == "exfast") return std::make_unique<ExFastNmpcPd>(model());
  if (kind == "nlopt") return std::make_unique<NloptParameterizedNmpc>(model());
  ClassicalNmpcSettings cs;
  cs.cost.horizon = 1;
  return std::make_unique<ClassicalNmpc>(model(), cs);
}

class NonFiniteTime : public ::testing::TestWithParam<std::string> {};

TEST_P(NonFiniteTime, IsAFaultWithZeroTorqueLatchedUntilReset) {
  for (const double bad_t : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                             -std::numeric_limits<double>::infinity()}) {
    std::unique_ptr<Controller> c = make(GetParam());
    const ReferenceSample r = scenario().sample(0.0);
    const Measurement good{r.q, Vec4::Zero()};
    Vec4 torque = Vec4::Constant(5.0);
    StepInfo info;
    EXPECT_NO_THROW(info = c->step(good, scenario(), bad_t, torque));
    EXPECT_EQ(info.status, ControllerStatus::kFault) << GetParam() << " t = " << bad_t << ": " << to_string(info.status);
    EXPECT_EIGEN_NEAR(torque, Vec4::Zero(), 0.0);
    EXPECT_TRUE(c->faulted());
    // Latched: a finite time afterwards still gets the safe torque off.
    EXPECT_EQ(c->step(good, scenario(), 1e-4, torque).status, ControllerStatus::kFault);
    EXPECT_EIGEN_NEAR(torque, Vec4::Zero(), 0.0);
    c->reset();
    EXPECT_NE(c->step(good, scenario(), 0.0, torque).status, ControllerStatus::kFault) << GetParam();
  }
}

INSTANTIATE_TEST_SUITE_P(Controllers, NonFiniteTime, ::testing::Values("pd", "exfast", "nlopt", "classical"));

TEST(NonFiniteTime, TheFaultPathDoesNotAllocate) {
  ExFastNmpcPd c(model());
  PdController pd;
  const ReferenceSample r = scenario().sample(0.0);
  const Measurement good{r.q, Vec4::Zero()};
  Vec4 torque;
  testing::AllocationCounter counter;
  c.step(good, scenario(), std::numeric_limits<double>::quiet_NaN(), torque);
  pd.step(good, scenario(), std::numeric_limits<double>::quiet_NaN(), torque);
  EXPECT_EQ(counter.count(), 0);
}

TEST(SimulationLogEvery, KeepsEveryNthPeriodOfTheSameRun) {
  SimulationOptions full;
  full.duration = 0.05;  // 500 periods
  SimulationOptions decimated = full;
  decimated.log_every = 7;
  PdController a, b;
  Plant pa, pb;
  const SimulationLog all = simulate(a, scenario(), pa, full);
  const SimulationLog kept = simulate(b, scenario(), pb, decimated);
  ASSERT_EQ(all.steps, 500);
  EXPECT_EQ(kept.log_every, 7);
  EXPECT_EQ(kept.simulated_steps, 500);
  EXPECT_EQ(kept.steps, (500 - 1) / 7 + 1);  // k = 0, 7, ..., 497
  // Preallocated to the kept rows, not to the simulated periods.
  EXPECT_EQ(kept.X_error.rows(), kept.steps);
  EXPECT_EQ(kept.compute_us.size(), kept.steps);
  for (int r = 0; r < kept.steps; ++r) {
    EXPECT_EQ(kept.time(r), all.time(7 * r));
    EXPECT_EQ(kept.time(r), (7 * r) * kept.period);  // bit-identical to the loop's t = k T_e
    EXPECT_EIGEN_NEAR(kept.X_true_error.row(r).transpose(), all.X_true_error.row(7 * r).transpose(), 0.0f);
    EXPECT_EIGEN_NEAR(kept.tau_applied.row(r).transpose(), all.tau_applied.row(7 * r).transpose(), 0.0);
    EXPECT_EQ(kept.status[r], all.status[7 * r]);
  }
}

TEST(SimulationLogEvery, OneIsEveryPeriodAndZeroIsRejected) {
  SimulationOptions o;
  o.duration = 0.01;
  PdController pd;
  Plant plant;
  const SimulationLog log = simulate(pd, scenario(), plant, o);
  EXPECT_EQ(log.steps, 100);
  EXPECT_EQ(log.simulated_steps, 100);
  for (const int bad : {0, -3}) {
    o.log_every = bad;
    EXPECT_THROW(simulate(pd, scenario(), plant, o), InvalidArgument);
  }
}

}  // namespace
}  // namespace veloce
