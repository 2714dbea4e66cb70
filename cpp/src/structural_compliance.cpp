#include <veloce/structural_compliance.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <veloce/error.hpp>

namespace veloce {

namespace {

// Half-width of the central difference that gives δ̇ [s]: short against the reference's
// fastest features (a 0.1 s move), long enough that the difference of two inverse dynamics
// keeps 10 digits.
constexpr double kRateStep = 2.5e-4;

Params without_rotors(Params p) {
  // The inverse dynamics of this robot is the torque the springs pass to the arms: the rotor's
  // J_r q̈ stays on the motor side of the deflection. A zero rotor inertia is outside what
  // Params::validate accepts for a robot, so the model is built Prevalidated from params that
  // were validated with their rotors (by the constructors below, or by their owner).
  p.actuator_inertia = 0.0;
  return p;
}

}  // namespace

double joint_stiffness_for_mode(const Params& nominal, double f_hz) {
  if (!(std::isfinite(f_hz) && f_hz > 0.0)) {
    std::ostringstream msg;
    msg << "structural_mode_hz must be positive and finite, got " << f_hz;
    throw InvalidArgument(msg.str());
  }
  const Model model(nominal, Prevalidated{});  // validated by the caller (the header)
  JointDynamics jd;
  throw_if_error(model.joint_dynamics(model.home_pose(), Vec4::Zero(), jd), "structural_mode_hz");
  Mat4 M_load = jd.M;
  M_load.diagonal().array() -= nominal.actuator_inertia;
  const Eigen::SelfAdjointEigenSolver<Mat4> eig(M_load, Eigen::EigenvaluesOnly);
  const double mu_max = eig.eigenvalues().maxCoeff();
  const double w1 = 2.0 * M_PI * f_hz;
  return w1 * w1 / (1.0 / nominal.actuator_inertia + 1.0 / mu_max);
}

std::string structural_mode_error(double structural_mode_hz) {
  if (structural_mode_hz == 0.0 || (structural_mode_hz >= 1.0 && structural_mode_hz <= kMaxStructuralModeHz)) {
    return {};
  }
  std::ostringstream msg;
  msg << "structural_mode_hz must be 0 (off) or in [1, " << kMaxStructuralModeHz << "] Hz, got " << structural_mode_hz;
  return msg.str();
}

DeflectionCompensation::DeflectionCompensation() : load_(without_rotors(Params{}), Prevalidated{}) {}

DeflectionCompensation::DeflectionCompensation(const Params& params, double structural_mode_hz)
    : DeflectionCompensation((require_valid(structural_mode_error(structural_mode_hz), "structural_mode_hz"),
                              require_valid(params.validation_error(), "model"), params),
                             structural_mode_hz, Prevalidated{}) {}

DeflectionCompensation::DeflectionCompensation(const Params& params, double structural_mode_hz, Prevalidated)
    : load_(without_rotors(params), Prevalidated{}),
      stiffness_(structural_mode_hz > 0.0 ? joint_stiffness_for_mode(params, structural_mode_hz) : 0.0) {}

bool DeflectionCompensation::deflection(const ReferenceSample& sample, Vec4& delta) const noexcept {
  Vec4 load_torque;
  if (load_.inverse_dynamics(sample.X, sample.Xd, sample.Xdd, load_torque) != ModelStatus::kOk) {
    delta.setZero();
    return false;
  }
  delta = load_torque / stiffness_;
  return true;
}

ReferenceSample DeflectionCompensation::shifted(const Reference& reference, double t,
                                                ReferenceSample sample) const noexcept {
  if (!enabled()) return sample;
  Vec4 delta, before, after;
  Mat4 Jm;
  // Before the reference's start it holds its first sample: the difference is one-sided there.
  const double t0 = std::max(t - kRateStep, 0.0), t1 = t + kRateStep;
  if (!deflection(sample, delta) || !deflection(reference.sample_cartesian(t0), before) ||
      !deflection(reference.sample_cartesian(t1), after) ||
      load_.jacobian(sample.X, Jm) != ModelStatus::kOk) {
    return sample;
  }
  const Vec4 delta_rate = (after - before) / (t1 - t0);
  const Eigen::PartialPivLU<Mat4> lu(Jm);
  sample.q += delta;
  sample.qd += delta_rate;
  sample.X += lu.solve(delta);
  sample.Xd += lu.solve(delta_rate);
  return sample;
}

}  // namespace veloce
