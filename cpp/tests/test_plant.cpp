// The plant simulator of docs/model.md §4: each effect does what it says, all off is the model.
#include <vector>

#include <gtest/gtest.h>

#include <veloce/error.hpp>
#include <veloce/plant.hpp>

#include "alloc_counter.hpp"
#include "eigen_testing.hpp"

namespace veloce {
namespace {

const Vec4 kStart(0.01, 0.02, -0.60, 0.1);

TEST(Plant, IdealPlantIsTheModelIntegratedByRk4) {
  PlantOptions o = PlantOptions::ideal();
  o.substeps = 1;
  Plant plant(Params{}, o);
  plant.reset(kStart);
  const Model model;
  const Vec4 tau(0.5, -0.3, 0.2, 0.1);
  Vec4 X = kStart, Xd = Vec4::Zero();
  const double h = o.period;
  for (int k = 0; k < 50; ++k) {
    Vec4 a1, a2, a3, a4;
    ASSERT_EQ(model.forward_dynamics(X, Xd, tau, a1), ModelStatus::kOk);
    ASSERT_EQ(model.forward_dynamics(X + 0.5 * h * Xd, Xd + 0.5 * h * a1, tau, a2), ModelStatus::kOk);
    ASSERT_EQ(model.forward_dynamics(X + 0.5 * h * (Xd + 0.5 * h * a1), Xd + 0.5 * h * a2, tau, a3),
              ModelStatus::kOk);
    ASSERT_EQ(model.forward_dynamics(X + h * (Xd + 0.5 * h * a2), Xd + h * a3, tau, a4), ModelStatus::kOk);
    const Vec4 Xn = X + h / 6 * (Xd + 2 * (Xd + 0.5 * h * a1) + 2 * (Xd + 0.5 * h * a2) + (Xd + h * a3));
    Xd += h / 6 * (a1 + 2 * a2 + 2 * a3 + a4);
    X = Xn;
    const PlantStepInfo info = plant.step(tau);
    ASSERT_EQ(info.status, ModelStatus::kOk);
    EXPECT_EIGEN_NEAR(info.applied_torque, tau, 0.0);
  }
  EXPECT_EIGEN_NEAR(plant.pose(), X, 1e-15);
  EXPECT_EIGEN_NEAR(plant.pose_velocity(), Xd, 1e-13);
  // Ideal sensors report the true joint state exactly.
  EXPECT_EIGEN_NEAR(plant.measured_position(), plant.joint_position(), 0.0);
  EXPECT_EIGEN_NEAR(plant.measured_velocity(), plant.joint_velocity(), 0.0);
  EXPECT_NEAR(plant.time(), 50 * h, 1e-15);
}

TEST(Plant, SaturatesAtTheTorqueLimit) {
  PlantOptions o = PlantOptions::ideal();
  o.torque_limit = 8.0;
  Plant plant(Params{}, o);
  const PlantStepInfo info = plant.step(Vec4(100, -100, 3, -9));
  EXPECT_EIGEN_NEAR(info.applied_torque, Vec4(8, -8, 3, -8), 0.0);
}

TEST(Plant, EncoderQuantizesPosition) {
  PlantOptions o = PlantOptions::ideal();
  o.encoder_counts_per_rev = 20000;
  Plant plant(Params{}, o);
  plant.reset(kStart);
  const double step = 2 * M_PI / 20000;
  for (int k = 0; k < 100; ++k) {
    ASSERT_EQ(plant.step(Vec4(1, 1, -1, 0.5)).status, ModelStatus::kOk);
    const Vec4 counts = plant.measured_position() / step;
    EXPECT_EIGEN_NEAR(counts, counts.array().round().matrix(), 1e-6);
    EXPECT_LE((plant.measured_position() - plant.joint_position()).cwiseAbs().maxCoeff(),
              0.5 * step + 1e-12);
  }
}

TEST(Plant, BackwardDifferenceVelocityAndFilter) {
  PlantOptions o = PlantOptions::ideal();
  o.encoder_counts_per_rev = 20000;
  o.velocity = VelocityMeasurement::kBackwardDifference;
  Plant raw(Params{}, o);
  o.velocity_filter_hz = 200.0;
  Plant filtered(Params{}, o);
  raw.reset(kStart);
  filtered.reset(kStart);
  double raw_spread = 0, filtered_spread = 0;
  for (int k = 0; k < 2000; ++k) {
    const Vec4 previous = raw.measured_position();
    raw.step(Vec4(0.3, 0.3, -0.3, 0.1));
    filtered.step(Vec4(0.3, 0.3, -0.3, 0.1));
    EXPECT_EIGEN_NEAR(raw.measured_velocity(), (raw.measured_position() - previous) / o.period, 1e-9);
    if (k > 1000) {
      raw_spread = std::max(raw_spread, (raw.measured_velocity() - raw.joint_velocity()).cwiseAbs().maxCoeff());
      filtered_spread = std::max(filtered_spread,
                                 (filtered.measured_velocity() - filtered.joint_velocity()).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_GT(raw_spread, 0.5);  // one count per period is 3.1 rad/s
  EXPECT_LT(filtered_spread, 0.5 * raw_spread);
}

TEST(Plant, OnePeriodDelay) {
  PlantOptions o = PlantOptions::ideal();
  o.one_period_delay = true;
  Plant plant(Params{}, o);
  EXPECT_EIGEN_NEAR(plant.step(Vec4(1, 2, 3, 4)).applied_torque, Vec4::Zero(), 0.0);
  EXPECT_EIGEN_NEAR(plant.step(Vec4(5, 6, 7, 8)).applied_torque, Vec4(1, 2, 3, 4), 0.0);
  EXPECT_EIGEN_NEAR(plant.step(Vec4::Zero()).applied_torque, Vec4(5, 6, 7, 8), 0.0);
}

// Kinetic energy of the plant: total minus the potential at the same pose.
double kinetic_energy(const Plant& plant) {
  double E = 0, U = 0;
  EXPECT_EQ(plant.model().energy(plant.pose(), plant.pose_velocity(), E), ModelStatus::kOk);
  EXPECT_EQ(plant.model().energy(plant.pose(), Vec4::Zero(), U), ModelStatus::kOk);
  return E - U;
}

// Runs n periods under the holding torque G(q), which cancels gravity: without friction the
// motion is free and keeps its kinetic energy; friction can only take energy out.
std::vector<double> coast(Plant& plant, int n) {
  std::vector<double> kinetic;
  for (int k = 0; k < n; ++k) {
    JointDynamics jd;
    EXPECT_EQ(plant.model().joint_dynamics(plant.pose(), Vec4::Zero(), jd), ModelStatus::kOk);
    EXPECT_EQ(plant.step(jd.G).status, ModelStatus::kOk);
    kinetic.push_back(kinetic_energy(plant));
  }
  return kinetic;
}

TEST(Plant, FrictionDissipatesEnergy) {
  PlantOptions o = PlantOptions::ideal();
  o.coulomb_friction = Vec4::Constant(0.05);
  o.viscous_friction = Vec4::Constant(0.01);
  const Vec4 Xd0(0.3, -0.2, 0.1, 2.0);
  Plant rough(Params{}, o), smooth(Params{}, PlantOptions::ideal());
  rough.reset(kStart, Xd0);
  smooth.reset(kStart, Xd0);
  const std::vector<double> rough_ke = coast(rough, 200), smooth_ke = coast(smooth, 200);
  for (std::size_t k = 1; k < rough_ke.size(); ++k) EXPECT_LT(rough_ke[k], rough_ke[k - 1]);
  EXPECT_NEAR(smooth_ke.back(), smooth_ke.front(), 1e-4 * smooth_ke.front());
  EXPECT_LT(rough_ke.back(), 0.99 * smooth_ke.back());  // about 2 % lost in 20 ms
}

TEST(Plant, PayloadMakesTheRobotHeavier) {
  PlantOptions o = PlantOptions::ideal();
  o.payload_mass = 0.1;
  Plant loaded(Params{}, o);
  Plant bare(Params{}, PlantOptions::ideal());
  EXPECT_NEAR(loaded.model().constants().m_sum - bare.model().constants().m_sum, 0.1, 1e-15);
  JointDynamics a, b;
  ASSERT_EQ(loaded.model().joint_dynamics(loaded.pose(), Vec4::Zero(), a), ModelStatus::kOk);
  ASSERT_EQ(bare.model().joint_dynamics(bare.pose(), Vec4::Zero(), b), ModelStatus::kOk);
  // The payload rides the lower part, which chains 2 and 4 carry (δ = 0).
  EXPECT_LT(a.G[1], b.G[1] - 0.1);
  EXPECT_LT(a.G[3], b.G[3] - 0.1);
}

TEST(Plant, IsDeterministic) {
  Plant a, b;
  a.reset(kStart);
  b.reset(kStart);
  for (int k = 0; k < 500; ++k) {
    const Vec4 tau = Vec4(std::sin(k * 0.01), std::cos(k * 0.02), 0.5, -0.5);
    a.step(tau);
    b.step(tau);
  }
  EXPECT_EQ(a.pose(), b.pose());
  EXPECT_EQ(a.measured_velocity(), b.measured_velocity());
}

TEST(Plant, RejectsBadStatesAndOptions) {
  Plant plant;
  EXPECT_THROW(plant.reset(Vec4(0, 0, -3, 0)), InvalidArgument);
  EXPECT_THROW(plant.reset(Vec4(NAN, 0, -0.6, 0)), InvalidArgument);
  EXPECT_EQ(plant.step(Vec4(NAN, 0, 0, 0)).status, ModelStatus::kNotFinite);
  PlantOptions o;
  o.substeps = 0;
  EXPECT_THROW(Plant(Params{}, o), InvalidArgument);
  o = PlantOptions{};
  o.payload_mass = -1;
  try {
    Plant p(Params{}, o);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("payload_mass"), std::string::npos);
  }
}

// A filter frequency of 1e308 Hz made ω_c T infinite and q̇ NaN after a step: each numeric
// option has a range the arithmetic survives, refused by name when set.
TEST(Plant, RejectsFiniteOptionsTheArithmeticDoesNotSurvive) {
  const auto rejects = [](const char* name, void (*set)(PlantOptions&)) {
    PlantOptions o;
    set(o);
    const std::string error = o.validation_error();
    EXPECT_NE(error.find(name), std::string::npos) << name << ": " << error;
  };
  rejects("velocity_filter_hz", [](PlantOptions& o) { o.velocity_filter_hz = 1e308; });
  rejects("velocity_filter_hz", [](PlantOptions& o) { o.velocity_filter_hz = 5001.0; });
  rejects("torque_bandwidth_hz", [](PlantOptions& o) { o.torque_bandwidth_hz = 1e30; });
  rejects("period", [](PlantOptions& o) { o.period = 1e150; });
  rejects("payload_mass", [](PlantOptions& o) { o.payload_mass = 1e308; });
  rejects("coulomb_friction", [](PlantOptions& o) { o.coulomb_friction.setConstant(1e308); });
  PlantOptions nyquist;
  nyquist.velocity_filter_hz = 5000.0;  // the highest accepted at 10 kHz: q̇ stays finite
  Plant plant(Params{}, nyquist);
  plant.reset(kStart);
  for (int k = 0; k < 200; ++k) plant.step(Vec4::Constant(1.0));
  EXPECT_TRUE(plant.measured_velocity().allFinite());
}

TEST(Plant, RunawayStateStopsWithAStatusAndKeepsTheLastGoodState) {
  Plant plant(Params{}, PlantOptions::ideal());
  ModelStatus status = ModelStatus::kOk;
  int k = 0;
  for (; k < 200000 && status == ModelStatus::kOk; ++k) status = plant.step(Vec4::Constant(-50.0)).status;
  EXPECT_NE(status, ModelStatus::kOk);
  EXPECT_TRUE(plant.pose().allFinite());
  EXPECT_TRUE(plant.measured_velocity().allFinite());
}

TEST(Plant, StepDoesNotAllocate) {
  Plant plant;  // every default effect on
  Plant realistic(Params{}, PlantOptions::realistic(0));  // and every effect of docs/model.md §6
  plant.reset(kStart);
  realistic.reset(kStart);
  testing::AllocationCounter counter;
  for (int k = 0; k < 100; ++k) {
    plant.step(Vec4(0.1, -0.1, 0.2, 0.0));
    realistic.step(Vec4(0.1, -0.1, 0.2, 0.0));
  }
  EXPECT_EQ(counter.count(), 0);
}

}  // namespace
}  // namespace veloce
