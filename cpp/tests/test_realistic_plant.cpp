// The realistic robot of docs/model.md §6: each effect measured from the plant's response,
// the model-error draw, and the following-error trip of simulate().
#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <veloce/error.hpp>
#include <veloce/pd_controller.hpp>
#include <veloce/plant.hpp>
#include <veloce/simulation.hpp>
#include <veloce/trajectory.hpp>

#include "alloc_counter.hpp"
#include "eigen_testing.hpp"

namespace veloce {
namespace {

Params weightless() {
  Params p;
  p.gravity = 0.0;
  return p;
}

// Times at which x(t) crosses zero upwards, linearly interpolated.
std::vector<double> upward_crossings(const std::vector<double>& x, double dt) {
  std::vector<double> t;
  for (std::size_t k = 1; k < x.size(); ++k) {
    if (x[k - 1] < 0.0 && x[k] >= 0.0) t.push_back(dt * (k - 1 + x[k - 1] / (x[k - 1] - x[k])));
  }
  return t;
}

double mean_period(const std::vector<double>& crossings) {
  return (crossings.back() - crossings.front()) / (crossings.size() - 1);
}

// The load-side joint mass matrix at home and the shape of the first mode: d = θ - q obeys
// d̈ = -k (I_act^-1 + M_L^-1) d, so the first mode is M_L's eigenvector of largest eigenvalue.
struct FirstMode {
  double mu_max;
  Vec4 shape;
};

FirstMode first_mode(const Plant& plant) {
  JointDynamics jd;
  EXPECT_EQ(plant.model().joint_dynamics(plant.model().home_pose(), Vec4::Zero(), jd), ModelStatus::kOk);
  Mat4 M_load = jd.M;
  M_load.diagonal().array() -= plant.model().params().actuator_inertia;
  const Eigen::SelfAdjointEigenSolver<Mat4> eig(M_load);
  return {eig.eigenvalues()[3], eig.eigenvectors().col(3)};
}

TEST(RealisticPlant, StructuralModeRingsAtTheSetFrequency) {
  PlantOptions o = PlantOptions::ideal();
  o.structural_mode_hz = 80.0;
  o.structural_damping = 0.0;
  Plant plant(weightless(), o);
  ASSERT_TRUE(plant.compliant());
  // The analytic two-inertia value: ω_1^2 = k (1/I_act + 1/μ_max).
  const FirstMode mode = first_mode(plant);
  const double I_act = plant.model().params().actuator_inertia;
  const double f_analytic = std::sqrt(plant.joint_stiffness() * (1.0 / I_act + 1.0 / mode.mu_max)) / (2 * M_PI);
  EXPECT_NEAR(f_analytic, 80.0, 1e-9);
  // Free response after a short torque pulse along the mode shape.
  plant.step(0.5 * mode.shape);
  std::vector<double> d;
  for (int k = 0; k < 2000; ++k) {
    ASSERT_EQ(plant.step(Vec4::Zero()).status, ModelStatus::kOk);
    d.push_back(mode.shape.dot(plant.motor_position() - plant.joint_position()));
  }
  const std::vector<double> crossings = upward_crossings(d, o.period);
  ASSERT_GE(crossings.size(), 10u);
  EXPECT_NEAR(1.0 / mean_period(crossings), 80.0, 0.08);  // 0.1 %
  // Undamped: the amplitude neither grows nor decays over 16 cycles.
  double early = 0, late = 0;
  for (int k = 0; k < 250; ++k) early = std::max(early, std::abs(d[k]));
  for (int k = 1750; k < 2000; ++k) late = std::max(late, std::abs(d[k]));
  EXPECT_NEAR(late / early, 1.0, 0.01);
}

TEST(RealisticPlant, StructuralModeHasTheSetDampingRatio) {
  PlantOptions o = PlantOptions::ideal();
  o.structural_mode_hz = 80.0;
  o.structural_damping = 0.02;
  Plant plant(weightless(), o);
  const FirstMode mode = first_mode(plant);
  plant.step(0.5 * mode.shape);
  std::vector<double> d;
  for (int k = 0; k < 2000; ++k) {
    plant.step(Vec4::Zero());
    d.push_back(mode.shape.dot(plant.motor_position() - plant.joint_position()));
  }
  // Logarithmic decrement between the peaks of the first and the twelfth cycle.
  const int cycle = static_cast<int>(std::lround(1.0 / (80.0 * o.period)));  // 125 samples
  const auto peak = [&](int c) {
    double m = 0;
    for (int k = c * cycle; k < (c + 1) * cycle; ++k) m = std::max(m, d[k]);
    return m;
  };
  const double delta = std::log(peak(1) / peak(12)) / 11.0;
  EXPECT_NEAR(delta / std::sqrt(4 * M_PI * M_PI + delta * delta), 0.02, 0.001);
}

// Energy of the compliant chain: the true model's energy with the rotor inertia moved from
// the arm (q̇) to the rotor (θ̇), plus the spring's.
double compliant_energy(const Plant& plant) {
  double E = 0;
  EXPECT_EQ(plant.model().energy(plant.pose(), plant.pose_velocity(), E), ModelStatus::kOk);
  const double I_act = plant.model().params().actuator_inertia;
  E += 0.5 * I_act * (plant.motor_velocity().squaredNorm() - plant.joint_velocity().squaredNorm());
  E += 0.5 * plant.joint_stiffness() * (plant.motor_position() - plant.joint_position()).squaredNorm();
  return E;
}

TEST(RealisticPlant, Rk4ConservesEnergyWithTheModeAndConverges) {
  PlantOptions o = PlantOptions::ideal();
  o.structural_mode_hz = 150.0;  // the stiffest the realistic range allows
  Plant plant(Params{}, o);
  o.substeps = 32;
  Plant fine(Params{}, o);
  const Vec4 X0(0.01, 0.02, -0.60, 0.1), Xd0(0.2, -0.1, 0.1, 1.0);
  plant.reset(X0, Xd0);
  fine.reset(X0, Xd0);
  plant.step(Vec4(1, -1, 0.5, 0.2));  // twist the springs, then coast under gravity
  fine.step(Vec4(1, -1, 0.5, 0.2));
  const double E0 = compliant_energy(plant);
  for (int k = 0; k < 1000; ++k) {
    ASSERT_EQ(plant.step(Vec4::Zero()).status, ModelStatus::kOk);
    ASSERT_EQ(fine.step(Vec4::Zero()).status, ModelStatus::kOk);
  }
  EXPECT_NEAR(compliant_energy(plant), E0, 1e-9 * std::abs(E0) + 1e-12);
  EXPECT_EIGEN_NEAR(plant.motor_position(), fine.motor_position(), 1e-10);
  EXPECT_EIGEN_NEAR(plant.pose(), fine.pose(), 1e-10);
}

TEST(RealisticPlant, RigidRobotIsUntouchedByTheNewFields) {
  // Defaults of every new effect are off: the default plant is today's, bit for bit.
  const PlantOptions o;
  EXPECT_EQ(o.torque_bandwidth_hz, 0.0);
  EXPECT_EQ(o.structural_mode_hz, 0.0);
  EXPECT_FALSE(o.trips());
  Plant plant;
  EXPECT_FALSE(plant.compliant());
  EXPECT_EQ(plant.model().params().arm_length, Params{}.arm_length);
  plant.reset(Vec4(0.01, 0.02, -0.60, 0.1));
  for (int k = 0; k < 50; ++k) plant.step(Vec4(0.5, -0.3, 0.2, 0.1));
  EXPECT_EQ(plant.motor_position(), plant.joint_position());
  EXPECT_EQ(plant.motor_torque(), Vec4(0.5, -0.3, 0.2, 0.1));
}

TEST(RealisticPlant, TorqueBandwidthGivesThe63PercentRiseTime) {
  for (const double f : {100.0, 1000.0}) {
    PlantOptions o = PlantOptions::ideal();
    o.torque_bandwidth_hz = f;
    Plant lagged(weightless(), o), direct(weightless(), PlantOptions::ideal());
    const Vec4 u = Vec4::Constant(0.2);
    std::vector<double> y{0.0};
    for (int k = 0; k < 100; ++k) y.push_back(lagged.step(u).motor_torque[0] / u[0]);
    // 63.2 % rise time, linearly interpolated between samples.
    double rise = 0;
    for (std::size_t k = 1; k < y.size(); ++k) {
      if (y[k] >= 1.0 - std::exp(-1.0)) {
        rise = o.period * (k - 1 + (1.0 - std::exp(-1.0) - y[k - 1]) / (y[k] - y[k - 1]));
        break;
      }
    }
    const double tau = 1.0 / (2 * M_PI * f);
    // At 1 kHz the time constant is 1.6 periods: linear interpolation of the exponential is
    // 5 % off; the exact first-order shape at the first sample is checked instead.
    EXPECT_NEAR(rise, tau, f < 500 ? 0.01 * tau : 0.06 * tau) << f;
    EXPECT_NEAR(-o.period / std::log(1.0 - y[1]), tau, 1e-9 * tau) << f;
    // The motion lags too: less velocity after one period than without the current loop.
    direct.step(u);
    lagged.reset(lagged.model().home_pose());
    lagged.step(u);
    EXPECT_LT(lagged.joint_velocity().norm(), 0.7 * direct.joint_velocity().norm()) << f;
  }
}

// Rotor angle and torque while the arms coast slowly through many ripple periods.
void coast_through(Plant& plant, const Vec4& command, std::vector<double>& theta, std::vector<double>& tau) {
  plant.reset(plant.model().home_pose(), Vec4(0.0, 0.0, 0.0, 4.0));  // α̇ turns every arm
  for (int k = 0; k < 4000; ++k) {
    ASSERT_EQ(plant.step(command).status, ModelStatus::kOk);
    theta.push_back(plant.motor_position()[0]);
    tau.push_back(plant.motor_torque()[0]);
  }
}

TEST(RealisticPlant, CoggingAndRippleRepeatAtTheirPeriodsInPosition) {
  PlantOptions o = PlantOptions::ideal();
  o.cogging_torque = 0.1;
  o.cogging_periods_per_rev = 528;
  Plant cogging(weightless(), o);
  std::vector<double> theta, tau;
  coast_through(cogging, Vec4::Zero(), theta, tau);
  ASSERT_GT(std::abs(theta.back() - theta.front()), 5 * 2 * M_PI / 528);
  // Zero crossings of the torque, located in rotor angle: half a period apart.
  std::vector<double> at;
  for (std::size_t k = 1; k < tau.size(); ++k) {
    if ((tau[k - 1] < 0) != (tau[k] < 0)) {
      at.push_back(theta[k - 1] + (theta[k] - theta[k - 1]) * tau[k - 1] / (tau[k - 1] - tau[k]));
    }
  }
  ASSERT_GE(at.size(), 10u);
  EXPECT_NEAR(2.0 * std::abs(at.back() - at.front()) / (at.size() - 1), 2 * M_PI / 528, 1e-3 * 2 * M_PI / 528);
  double peak = 0;
  for (double t : tau) peak = std::max(peak, std::abs(t));
  EXPECT_NEAR(peak, 0.1, 0.002);

  o.cogging_torque = 0.0;
  o.torque_ripple = 0.01;
  o.torque_ripple_periods_per_rev = 264;
  Plant ripple(weightless(), o);
  theta.clear();
  tau.clear();
  coast_through(ripple, Vec4(0.02, 0, 0, 0), theta, tau);  // ±1 % of 0.02 N m
  ASSERT_GT(std::abs(theta.back() - theta.front()), 2 * 2 * M_PI / 264);
  at.clear();
  for (std::size_t k = 1; k < tau.size(); ++k) {
    const double a = tau[k - 1] - 0.02, b = tau[k] - 0.02;
    if ((a < 0) != (b < 0)) at.push_back(theta[k - 1] + (theta[k] - theta[k - 1]) * a / (a - b));
  }
  ASSERT_GE(at.size(), 4u);
  EXPECT_NEAR(2.0 * std::abs(at.back() - at.front()) / (at.size() - 1), 2 * M_PI / 264, 2e-3 * 2 * M_PI / 264);
}

TEST(RealisticPlant, SteadyStateFrictionFollowsTheStribeckCurve) {
  PlantOptions o = PlantOptions::ideal();
  o.coulomb_friction = Vec4::Constant(0.05);
  o.stribeck_friction = Vec4::Constant(0.05);  // static friction 0.1 N m
  o.stribeck_velocity = 0.02;
  o.viscous_friction = Vec4::Constant(5.0);  // monotonic curve: a steady state exists everywhere
  PlantOptions coulomb_only = o;
  coulomb_only.stribeck_friction.setZero();
  const Plant law(weightless(), coulomb_only);
  double largest_stribeck = 0;
  for (const double tau1 : {0.09, 0.12, 0.16, 0.2, 0.3}) {
    Plant plant(weightless(), o);
    for (int k = 0; k < 2000; ++k) ASSERT_EQ(plant.step(Vec4(tau1, 0, 0, 0)).status, ModelStatus::kOk);
    const Vec4 v = plant.joint_velocity();
    EXPECT_LT(v.tail<3>().cwiseAbs().maxCoeff(), 1e-3 * v[0]);  // only joint 1 turns
    // Steady state: the torque is the friction at the reached velocity.
    // (to 1e-4 N m, 1 % of the Stribeck hump: the slowly changing pose keeps some inertia)
    EXPECT_NEAR(plant.friction_torque(v)[0], tau1, 1e-4) << tau1;
    largest_stribeck = std::max(largest_stribeck, tau1 - law.friction_torque(v)[0]);
  }
  EXPECT_GT(largest_stribeck, 0.01);  // the Stribeck hump is there, and measured
  // The curve itself: static level at rest, Coulomb plus viscous far away.
  const Plant plant(weightless(), o);
  EXPECT_NEAR(plant.friction_torque(Vec4::Constant(0.01))[0], 0.05 + 0.05 * std::exp(-0.25) + 5 * 0.01, 1e-9);
  EXPECT_NEAR(plant.friction_torque(Vec4::Constant(-0.2))[0], -(0.05 + 5 * 0.2), 1e-9);
}

TEST(RealisticPlant, ModelErrorIsReproduciblePerSeedAndWithinTolerance) {
  const Params nominal;
  PlantOptions o = PlantOptions::realistic(7);
  const Params a = true_robot_params(nominal, o), b = true_robot_params(nominal, o);
  EXPECT_EQ(a.plate_mass, b.plate_mass);
  EXPECT_EQ(a.forearm_length, b.forearm_length);
  EXPECT_EQ(Plant(nominal, o).model().params().arm_inertia, a.arm_inertia);
  o.seed = 8;
  const Params c = true_robot_params(nominal, o);
  EXPECT_NE(a.plate_mass, c.plate_mass);
  EXPECT_NE(a.arm_length, c.arm_length);
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    o.seed = seed;
    const Params p = true_robot_params(nominal, o);
    for (const auto& [t, n] : {std::pair{p.plate_mass, nominal.plate_mass}, {p.forearm_mass, nominal.forearm_mass}}) {
      EXPECT_LE(std::abs(t / n - 1.0), o.mass_tolerance);
    }
    for (const auto& [t, n] : {std::pair{p.actuator_inertia, nominal.actuator_inertia},
                               {p.arm_inertia, nominal.arm_inertia}, {p.tool_inertia, nominal.tool_inertia}}) {
      EXPECT_LE(std::abs(t / n - 1.0), o.inertia_tolerance);
    }
    for (const auto& [t, n] : {std::pair{p.base_radius, nominal.base_radius}, {p.arm_length, nominal.arm_length},
                               {p.forearm_length, nominal.forearm_length}, {p.plate_radius, nominal.plate_radius}}) {
      EXPECT_LE(std::abs(t - n), o.length_tolerance + 1e-15);
    }
    EXPECT_EQ(p.screw_lead, nominal.screw_lead);
  }
  // Portable: the draw is fixed by the standard's mt19937_64 and our own bit mapping, so these
  // values hold on every platform (regenerate only on purpose, with docs/model.md §6.1).
  o.seed = 0;
  const Params p0 = true_robot_params(nominal, o);
  EXPECT_DOUBLE_EQ(p0.plate_mass, 0.24825668943862086);
  EXPECT_DOUBLE_EQ(p0.actuator_inertia, 0.0372244660119279);
  // Zero tolerances give the nominal robot.
  const Params exact = true_robot_params(nominal, PlantOptions{});
  EXPECT_EQ(exact.plate_mass, nominal.plate_mass);
  EXPECT_EQ(exact.forearm_length, nominal.forearm_length);
}

TEST(RealisticPlant, RealisticPresetSwitchesEveryEffectOn) {
  const PlantOptions o = PlantOptions::realistic(3);
  EXPECT_EQ(o.seed, 3u);
  EXPECT_TRUE(o.one_period_delay);
  EXPECT_GT(o.mass_tolerance, 0);
  EXPECT_GT(o.inertia_tolerance, 0);
  EXPECT_GT(o.length_tolerance, 0);
  EXPECT_GT(o.torque_bandwidth_hz, 0);
  EXPECT_GT(o.cogging_torque, 0);
  EXPECT_GT(o.torque_ripple, 0);
  EXPECT_GT(o.stribeck_friction.minCoeff(), 0);
  EXPECT_GT(o.structural_mode_hz, 0);
  EXPECT_GT(o.structural_damping, 0);
  EXPECT_TRUE(o.trips());
  EXPECT_EQ(o.encoder_counts_per_rev, 20000);
  EXPECT_EQ(o.validation_error(), "");
}

TEST(RealisticPlant, RejectsBadOptionsNamingThem) {
  const auto message = [](auto edit) {
    PlantOptions o = PlantOptions::realistic(0);
    edit(o);
    return o.validation_error();
  };
  EXPECT_NE(message([](PlantOptions& o) { o.mass_tolerance = 1.0; }).find("mass_tolerance"), std::string::npos);
  EXPECT_NE(message([](PlantOptions& o) { o.length_tolerance = -1e-3; }).find("length_tolerance"), std::string::npos);
  EXPECT_NE(message([](PlantOptions& o) { o.torque_bandwidth_hz = NAN; }).find("torque_bandwidth_hz"),
            std::string::npos);
  EXPECT_NE(message([](PlantOptions& o) { o.cogging_periods_per_rev = 0; }).find("cogging_periods_per_rev"),
            std::string::npos);
  EXPECT_NE(message([](PlantOptions& o) { o.stribeck_velocity = 0; }).find("stribeck_velocity"), std::string::npos);
  EXPECT_NE(message([](PlantOptions& o) { o.structural_mode_hz = 5000; }).find("structural_mode_hz"),
            std::string::npos);
  EXPECT_NE(message([](PlantOptions& o) { o.structural_damping = 1.5; }).find("structural_damping"),
            std::string::npos);
  EXPECT_NE(message([](PlantOptions& o) { o.following_error_limit = -1; }).find("following_error_limit"),
            std::string::npos);
  PlantOptions o;
  o.stribeck_friction[2] = -0.1;
  EXPECT_THROW(Plant(Params{}, o), InvalidArgument);
}

TEST(RealisticPlant, StepDoesNotAllocate) {
  Plant plant(Params{}, PlantOptions::realistic(0));
  plant.reset(Vec4(0.01, 0.02, -0.60, 0.1));
  testing::AllocationCounter counter;
  for (int k = 0; k < 100; ++k) plant.step(Vec4(0.1, -0.1, 0.2, 0.0));
  EXPECT_EQ(counter.count(), 0);
}

TEST(RealisticPlant, MeasuredPoseUsesTheNominalKinematics) {
  const Model nominal;
  const PointToPointTrajectory traj = paper_scenario(nominal);
  PdController pd;
  Plant plant(Params{}, PlantOptions::realistic(1));
  EXPECT_EQ(plant.nominal_model().params().arm_length, Params{}.arm_length);
  EXPECT_NE(plant.model().params().arm_length, Params{}.arm_length);
  SimulationOptions s;
  s.duration = 0.05;
  const SimulationLog log = simulate(pd, traj, plant, s);
  // The robot's software turns encoder counts into a pose with the model it knows.
  const int k = log.steps - 1;
  const LogMatrix q = log.q(), X = log.X();
  Vec4 X_nominal, X_true;
  ASSERT_EQ(nominal.forward_kinematics(q.row(k).transpose(), log.X_d.row(k).transpose(), X_nominal).status,
            ModelStatus::kOk);
  ASSERT_EQ(plant.model().forward_kinematics(q.row(k).transpose(), log.X_d.row(k).transpose(), X_true).status,
            ModelStatus::kOk);
  EXPECT_EIGEN_NEAR(X.row(k).transpose(), X_nominal, 1e-9);
  EXPECT_GT((X_true - X_nominal).head<3>().norm(), 1e-6);  // the calibration error is there
}

TEST(FollowingErrorTrip, FiresWhenTheRobotCannotFollow) {
  const Model model;
  const PointToPointTrajectory traj = paper_scenario(model);
  PdController pd;
  PlantOptions o;  // the default plant, with the trip on and a motor far too weak
  o.following_error_limit = 0.02;
  o.torque_limit = 0.3;  // below the 0.68 N m that gravity needs
  Plant plant(Params{}, o);
  const SimulationLog log = simulate(pd, traj, plant);
  ASSERT_TRUE(log.tripped);
  EXPECT_GT(log.trip_time, 0.0);
  EXPECT_LT(log.trip_time, 1.0);
  EXPECT_EQ(log.steps, static_cast<int>(std::lround(log.trip_time / o.period)));
  EXPECT_NE(log.error.find("following-error trip"), std::string::npos);
  // Every logged sample is within the limit; the tripping one is not logged.
  const LogMatrix q = log.q();
  for (int k = 0; k < log.steps; ++k) {
    EXPECT_LE((log.q_d.row(k) - q.row(k)).cwiseAbs().maxCoeff(), o.following_error_limit);
  }
  // Without the trip the same run does not stop: the silent divergence the trip prevents.
  o.following_error_limit = std::numeric_limits<double>::infinity();
  Plant untripped(Params{}, o);
  SimulationOptions s;
  s.duration = 1.0;
  const SimulationLog runaway = simulate(pd, traj, untripped, s);
  EXPECT_FALSE(runaway.tripped);
  EXPECT_TRUE(std::isnan(runaway.trip_time));
  double worst = 0;
  for (int k = 0; k < runaway.steps; ++k) {
    worst = std::max(worst, static_cast<double>(runaway.q_error.row(k).cwiseAbs().maxCoeff()));
  }
  EXPECT_GT(worst, 0.02);
}

TEST(FollowingErrorTrip, DoesNotFireOnANormalRunOfTheRealisticRobot) {
  const Model model;
  const PointToPointTrajectory traj = paper_scenario(model);
  PdController pd;
  Plant plant(Params{}, PlantOptions::realistic(0));
  SimulationOptions s;
  s.duration = 3.0;
  const SimulationLog log = simulate(pd, traj, plant, s);
  EXPECT_FALSE(log.tripped);
  EXPECT_TRUE(log.error.empty()) << log.error;
  EXPECT_EQ(log.steps, 30000);
}

}  // namespace
}  // namespace veloce
