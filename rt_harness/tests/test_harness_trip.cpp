// The drives' following-error trip in the real-time loop: the harness trips where simulate()
// trips (both run the library's one closed loop, veloce/closed_loop.hpp), sends no torque from
// then on, allocates nothing on the way, and reports and exits as docs/harness.md says.

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <veloce/closed_loop.hpp>
#include <veloce/model.hpp>
#include <veloce/pd_controller.hpp>
#include <veloce/plant.hpp>
#include <veloce/simulation.hpp>

#include <veloce/harness/cycle_record.hpp>
#include <veloce/harness/errors.hpp>
#include <veloce/harness/harness.hpp>
#include <veloce/harness/loop.hpp>
#include <veloce/harness/report.hpp>
#include <veloce/harness/scenario.hpp>

#include "alloc_counter.hpp"

namespace vh = veloce::harness;
using veloce::Vec4;

namespace {

constexpr double kPeriod = 1e-4;  // the harness's default 100 µs
constexpr long kCycles = 5000;    // 0.5 s: the weak PD trips long before

// The realistic robot (3° following-error limit) driven by a PD whose drives give far too
// little torque to hold the plate, let alone follow the scenario: the error grows past the limit.
struct TripScenario {
  veloce::Model model;
  veloce::PointToPointTrajectory reference = vh::harness_scenario(model, static_cast<double>(kCycles) * kPeriod);
  veloce::Plant plant{veloce::Params{}, options()};
  veloce::PdController controller{weak()};

  TripScenario() {
    plant.reset(reference.sample(0.0).X, Vec4::Zero());
    controller.reset();
  }
  static veloce::PlantOptions options() {
    veloce::PlantOptions o = veloce::PlantOptions::realistic();
    o.period = kPeriod;
    return o;
  }
  static veloce::PdSettings weak() {
    veloce::PdSettings s;
    s.torque_limit = 0.2;  // N m, against the default 8
    return s;
  }
};

}  // namespace

TEST(FollowingErrorTrip, TheHarnessLoopTripsAtTheCycleSimulateTripsAt) {
  TripScenario sim;
  veloce::SimulationOptions so;
  so.duration = static_cast<double>(kCycles) * kPeriod;
  const veloce::SimulationLog log = veloce::simulate(sim.controller, sim.reference, sim.plant, so);
  ASSERT_TRUE(log.tripped) << log.error;
  const long trip_cycle = std::lround(log.trip_time / kPeriod);
  ASSERT_GT(trip_cycle, 0);
  ASSERT_LT(trip_cycle, kCycles);
  EXPECT_EQ(log.simulated_steps, trip_cycle);  // the tripping sample is not torqued

  TripScenario rt;
  vh::LoopConfig config;
  config.period_ns = 100'000;
  config.cycles = kCycles;
  config.start_delay_ns = 0;
  vh::LoopParts parts;
  parts.controller = &rt.controller;
  parts.plant = &rt.plant;
  parts.reference = &rt.reference;
  std::vector<vh::CycleRecord> records(static_cast<std::size_t>(kCycles));
  vh::LoopResult result;
  long allocations = -1;
  {
    veloce::testing::AllocationCounter counter;  // the trip path allocates nothing either
    result = vh::run_loop(config, parts, records.data());
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(result.halt_reason, vh::HaltReason::kFollowingErrorTrip);
  EXPECT_EQ(result.halt_cycle, trip_cycle);
  ASSERT_TRUE(result.trip.tripped());
  EXPECT_EQ(result.trip.period, trip_cycle);
  EXPECT_NEAR(result.trip.time, log.trip_time, 1e-9);  // the plant's summed clock against k T_e
  EXPECT_DOUBLE_EQ(result.trip.limit, 3.0 * M_PI / 180.0);
  EXPECT_DOUBLE_EQ(result.trip_limit, result.trip.limit);
  EXPECT_GT(result.trip.following_error, result.trip.limit);
  EXPECT_NE(log.error.find("joint " + std::to_string(result.trip.joint + 1) + " "), std::string::npos) << log.error;
  // The tripping cycle is recorded, with no torque sent; the loop stopped after it.
  EXPECT_EQ(result.executed, trip_cycle + 1);
  const vh::CycleRecord& last = records[static_cast<std::size_t>(trip_cycle)];
  EXPECT_TRUE(last.flags & vh::kFollowingErrorTrip);
  for (float tau : last.torque) EXPECT_EQ(tau, 0.0f);
  for (long k = 0; k < trip_cycle; ++k) {
    EXPECT_FALSE(records[static_cast<std::size_t>(k)].flags & vh::kFollowingErrorTrip) << k;
  }
  // The plant stood still after the trip: it was stepped once per cycle before it, never after.
  EXPECT_NEAR(rt.plant.time(), static_cast<double>(trip_cycle) * kPeriod, 1e-9);
}

TEST(FollowingErrorTrip, WithoutALimitTheLoopRunsOn) {
  TripScenario rt;
  veloce::PlantOptions o = TripScenario::options();
  o.following_error_limit = std::numeric_limits<double>::infinity();
  veloce::Plant plant(veloce::Params{}, o);
  plant.reset(rt.reference.sample(0.0).X, Vec4::Zero());
  vh::LoopConfig config;
  config.cycles = 300;
  config.start_delay_ns = 0;
  vh::LoopParts parts{&rt.controller, &plant, &rt.reference};
  std::vector<vh::CycleRecord> records(300);
  const vh::LoopResult result = vh::run_loop(config, parts, records.data());
  EXPECT_EQ(result.halt_reason, vh::HaltReason::kNone);
  EXPECT_EQ(result.executed, 300);
  EXPECT_FALSE(result.trip.tripped());
  EXPECT_TRUE(std::isnan(result.trip_limit));
}

TEST(FollowingErrorTrip, TheBinaryReportsTheTripAndExitsFive) {
  const std::string dir = ::testing::TempDir();
  const std::string config = dir + "veloce_harness_trip.toml", json = dir + "veloce_harness_trip.json";
  {
    std::ofstream f(config);
    f << "[controller]\nkind = 'pd'\ntorque_limit = 0.2\n[plant]\nrealistic = true\n";
  }
  const std::vector<std::string> args = {"veloce-rt-harness", "--config", config, "--cycles", "5000", "--priority",
                                         "0", "--cpu-dma-latency", "-1", "--json", json};
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  std::ostringstream out, err;
  ASSERT_EQ(vh::harness_main(static_cast<int>(argv.size()), argv.data(), out, err),
            static_cast<int>(vh::ExitCode::kTripped))
      << err.str();
  EXPECT_NE(out.str().find("The drives tripped on the following error at cycle"), std::string::npos) << out.str();
  std::ifstream j(json);
  ASSERT_TRUE(j);
  std::stringstream js;
  js << j.rdbuf();
  const std::string report = js.str();
  EXPECT_NE(report.find("\"halt_reason\": \"following_error_trip\""), std::string::npos) << report;
  EXPECT_NE(report.find("\"tripped\": true"), std::string::npos);
  EXPECT_NE(report.find("\"following_error_rad\": "), std::string::npos);
  std::remove(config.c_str());
  std::remove(json.c_str());
}
