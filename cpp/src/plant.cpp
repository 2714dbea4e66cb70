#include <veloce/plant.hpp>

#include <cmath>
#include <limits>
#include <random>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <veloce/error.hpp>
#include <veloce/structural_compliance.hpp>

namespace veloce {

namespace {

void validate_options(const PlantOptions& options) {
  require_valid(options.validation_error(), "plant options");
}

// Uniform in [0, 1) from the top 53 bits: the same on every platform (mt19937_64 is fully
// specified by the standard; std::uniform_real_distribution is not).
double unit_uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// Uniform in [-1, 1).
double symmetric_uniform(std::mt19937_64& rng) { return 2.0 * unit_uniform(rng) - 1.0; }

// The draws in their fixed order (docs/model.md §6.1): every number is drawn whether its
// tolerance is zero or not, so switching one tolerance off leaves the others' draws alone.
struct RobotDraw {
  Params params;
  Vec4 cogging_phase = Vec4::Zero(), ripple_phase = Vec4::Zero();
};

RobotDraw draw_robot(const Params& nominal, const PlantOptions& o) {
  std::mt19937_64 rng(o.seed);
  RobotDraw d;
  d.params = nominal;
  Params& p = d.params;
  for (double* m : {&p.plate_mass, &p.forearm_mass}) *m *= 1.0 + o.mass_tolerance * symmetric_uniform(rng);
  for (double* i : {&p.actuator_inertia, &p.arm_inertia, &p.tool_inertia}) {
    *i *= 1.0 + o.inertia_tolerance * symmetric_uniform(rng);
  }
  for (double* l : {&p.base_radius, &p.arm_length, &p.forearm_length, &p.plate_radius}) {
    *l += o.length_tolerance * symmetric_uniform(rng);
  }
  for (int i = 0; i < 4; ++i) d.cogging_phase[i] = 2.0 * M_PI * unit_uniform(rng);
  for (int i = 0; i < 4; ++i) d.ripple_phase[i] = 2.0 * M_PI * unit_uniform(rng);
  return d;
}

Params with_payload(Params p, const PlantOptions& options) {
  p.payload_mass += options.payload_mass;
  return p;
}

}  // namespace

PlantOptions PlantOptions::ideal() {
  PlantOptions o;
  o.substeps = 4;
  o.torque_limit = std::numeric_limits<double>::infinity();
  o.encoder_counts_per_rev = 0;
  o.velocity = VelocityMeasurement::kExact;
  o.velocity_filter_hz = 0.0;
  o.coulomb_friction.setZero();
  o.viscous_friction.setZero();
  o.payload_mass = 0.0;
  o.one_period_delay = false;
  return o;
}

PlantOptions PlantOptions::realistic(std::uint64_t seed) {
  // Values and their reasons: docs/model.md §6.
  PlantOptions o;
  o.seed = seed;
  o.one_period_delay = true;
  o.mass_tolerance = 0.05;
  o.inertia_tolerance = 0.10;
  o.length_tolerance = 5e-5;
  o.torque_bandwidth_hz = 1000.0;
  o.cogging_torque = 0.1;
  o.torque_ripple = 0.01;
  o.stribeck_friction = Vec4::Constant(0.01);
  o.stribeck_velocity = 0.01;
  o.structural_mode_hz = 80.0;
  o.structural_damping = 0.02;
  o.following_error_limit = 3.0 * M_PI / 180.0;
  return o;
}

std::string PlantOptions::validation_error() const {
  std::ostringstream msg;
  const auto fraction = [](double v) { return std::isfinite(v) && v >= 0.0 && v < 1.0; };
  // Upper bounds that the arithmetic survives (docs/model.md §5): a first-order filter needs
  // ω T finite and small (Nyquist: f T <= 0.5), a torque or a mass a physical size.
  constexpr double kMaxTorque = 1e4;  // N m, N m s/rad: a hundred times the drives' torque_limit
  constexpr double kMaxMass = 1000.0;  // kg, as Params
  if (!(std::isfinite(period) && period > 0.0)) {
    msg << "period must be positive and finite, got " << period;
  } else if (!(period >= 1e-7 && period <= 0.1)) {
    msg << "period must lie in [1e-7, 0.1] s, got " << period;
  } else if (substeps < 1 || substeps > 1000) {
    msg << "substeps must lie in [1, 1000], got " << substeps;
  } else if (!(torque_limit > 0.0)) {
    msg << "torque_limit must be positive (inf for none), got " << torque_limit;
  } else if (encoder_counts_per_rev < 0) {
    msg << "encoder_counts_per_rev must be >= 0 (0 for an exact position), got "
        << encoder_counts_per_rev;
  } else if (!(std::isfinite(velocity_filter_hz) && velocity_filter_hz >= 0.0)) {
    msg << "velocity_filter_hz must be >= 0 and finite, got " << velocity_filter_hz;
  } else if (velocity_filter_hz * period > 0.5) {
    msg << "velocity_filter_hz must be <= the Nyquist rate 0.5/period (" << 0.5 / period << " Hz), got "
        << velocity_filter_hz;
  } else if (!coulomb_friction.allFinite() || (coulomb_friction.array() < 0.0).any() ||
             (coulomb_friction.array() > kMaxTorque).any()) {
    msg << "coulomb_friction must be finite and in [0, " << kMaxTorque << "] N m";
  } else if (!viscous_friction.allFinite() || (viscous_friction.array() < 0.0).any() ||
             (viscous_friction.array() > kMaxTorque).any()) {
    msg << "viscous_friction must be finite and in [0, " << kMaxTorque << "] N m s/rad";
  } else if (!(std::isfinite(friction_smoothing) && friction_smoothing > 0.0)) {
    msg << "friction_smoothing must be positive and finite, got " << friction_smoothing;
  } else if (!(std::isfinite(payload_mass) && payload_mass >= 0.0 && payload_mass <= kMaxMass)) {
    msg << "payload_mass must lie in [0, " << kMaxMass << "] kg, got " << payload_mass;
  } else if (!fraction(mass_tolerance)) {
    msg << "mass_tolerance must lie in [0, 1), got " << mass_tolerance;
  } else if (!fraction(inertia_tolerance)) {
    msg << "inertia_tolerance must lie in [0, 1), got " << inertia_tolerance;
  } else if (!(std::isfinite(length_tolerance) && length_tolerance >= 0.0 && length_tolerance <= 0.01)) {
    msg << "length_tolerance must lie in [0, 0.01] m, got " << length_tolerance;
  } else if (!(std::isfinite(torque_bandwidth_hz) && torque_bandwidth_hz >= 0.0)) {
    msg << "torque_bandwidth_hz must be >= 0 and finite, got " << torque_bandwidth_hz;
  } else if (torque_bandwidth_hz * period > 0.5 * substeps) {
    msg << "torque_bandwidth_hz must be <= the Nyquist rate of the substeps 0.5 substeps/period ("
        << 0.5 * substeps / period << " Hz), got " << torque_bandwidth_hz;
  } else if (!(std::isfinite(cogging_torque) && cogging_torque >= 0.0 && cogging_torque <= kMaxTorque)) {
    msg << "cogging_torque must lie in [0, " << kMaxTorque << "] N m, got " << cogging_torque;
  } else if (cogging_periods_per_rev < 1) {
    msg << "cogging_periods_per_rev must be >= 1, got " << cogging_periods_per_rev;
  } else if (!fraction(torque_ripple)) {
    msg << "torque_ripple must lie in [0, 1), got " << torque_ripple;
  } else if (torque_ripple_periods_per_rev < 1) {
    msg << "torque_ripple_periods_per_rev must be >= 1, got " << torque_ripple_periods_per_rev;
  } else if (!stribeck_friction.allFinite() || (stribeck_friction.array() < 0.0).any() ||
             (stribeck_friction.array() > kMaxTorque).any()) {
    msg << "stribeck_friction must be finite and in [0, " << kMaxTorque << "] N m";
  } else if (!(std::isfinite(stribeck_velocity) && stribeck_velocity > 0.0)) {
    msg << "stribeck_velocity must be positive and finite, got " << stribeck_velocity;
  } else if (!(std::isfinite(structural_mode_hz) && structural_mode_hz >= 0.0)) {
    msg << "structural_mode_hz must be >= 0 and finite (0: rigid), got " << structural_mode_hz;
  } else if (structural_mode_hz > 0.0 && structural_mode_hz * period > 0.25) {
    msg << "structural_mode_hz must stay below a quarter of the control rate 1/period, got "
        << structural_mode_hz;
  } else if (!(std::isfinite(structural_damping) && structural_damping >= 0.0 && structural_damping < 1.0)) {
    msg << "structural_damping must lie in [0, 1), got " << structural_damping;
  } else if (!(following_error_limit >= 0.0)) {
    msg << "following_error_limit must be >= 0 (0 or inf: off), got " << following_error_limit;
  }
  return msg.str();
}

Params true_robot_params(const Params& nominal, const PlantOptions& options) {
  validate_options(options);
  nominal.validate();
  const Params p = draw_robot(nominal, options).params;
  const std::string error = p.validation_error();
  if (!error.empty()) throw InvalidArgument("the drawn true robot: " + error);
  return p;
}

Plant::Plant(const Params& params, const PlantOptions& options)
    // true_robot_params validates the options and the nominal params once; the drawn robot
    // and the payload (>= 0, checked with the options) keep them valid.
    : model_(with_payload(true_robot_params(params, options), options), Prevalidated{}),
      nominal_(with_payload(params, options), Prevalidated{}),
      options_(options) {
  load_ = model_.constants();
  const RobotDraw draw = draw_robot(params, options_);
  cogging_phase_ = draw.cogging_phase;
  ripple_phase_ = draw.ripple_phase;
  if (options_.encoder_counts_per_rev > 0) {
    encoder_step_ = 2.0 * M_PI / options_.encoder_counts_per_rev;
  }
  if (options_.velocity_filter_hz > 0.0) {
    // Discretized first-order low pass (backward Euler): y += a (u - y).
    const double wc_T = 2.0 * M_PI * options_.velocity_filter_hz * options_.period;
    filter_alpha_ = wc_T / (1.0 + wc_T);
  }
  if (options_.torque_bandwidth_hz > 0.0) {
    // Exact solution of the lag under the held command over a half and a whole substep.
    const double wb_h = 2.0 * M_PI * options_.torque_bandwidth_hz * options_.period / options_.substeps;
    lag_half_ = std::exp(-0.5 * wb_h);
    lag_full_ = std::exp(-wb_h);
  }
  rotor_inertia_ = model_.params().actuator_inertia;
  if (options_.structural_mode_hz > 0.0) {
    // The stiffness is the nominal structure's; the true robot's mode moves with its draw.
    stiffness_ = joint_stiffness_for_mode(params, options_.structural_mode_hz);
    // c = 2 ζ k / ω_1: modal damping ζ on the first mode (stiffness-proportional).
    damping_ = 2.0 * options_.structural_damping * stiffness_ / (2.0 * M_PI * options_.structural_mode_hz);
    load_.I_tot -= rotor_inertia_;  // the rotor is its own body now
  }
  has_friction_ = (options_.coulomb_friction.array() != 0.0).any() ||
                  (options_.viscous_friction.array() != 0.0).any() ||
                  (options_.stribeck_friction.array() != 0.0).any();
  has_ripple_ = options_.cogging_torque > 0.0 || options_.torque_ripple > 0.0;
  try {  // "X: ..." would blame an argument the constructor does not have
    reset(model_.home_pose(), Vec4::Zero());
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(std::string("params: the robot's home pose is not a regular pose with these parameters: ") +
                          e.what());
  }
}

void Plant::reset(const Vec4& X, const Vec4& Xd) {
  if (!X.allFinite()) throw InvalidArgument("X: not finite (NaN or infinity)");
  if (!Xd.allFinite()) throw InvalidArgument("Xd: not finite (NaN or infinity)");
  Mat4 Jm;
  throw_if_error(model_.jacobian(X, Jm), "X");
  X_ = X;
  Xd_ = Xd;
  time_ = 0.0;
  pending_torque_.setZero();
  current_torque_.setZero();
  throw_if_error(update_joint_state(), "X");
  // The spring starts relaxed, the rotor moving with its arm.
  theta_ = q_;
  thetad_ = qd_;
  motor_torque_ = electromagnetic_torque(current_torque_, theta_);
  q_meas_ = theta_;
  if (encoder_step_ > 0.0) q_meas_ = (theta_.array() / encoder_step_).round() * encoder_step_;
  // No velocity history yet: the drive starts from the true velocity.
  qd_meas_ = thetad_;
}

Vec4 Plant::friction_torque(const Vec4& v) const noexcept {
  Vec4 f;
  for (int i = 0; i < 4; ++i) {
    double level = options_.coulomb_friction[i];
    if (options_.stribeck_friction[i] != 0.0) {
      const double r = v[i] / options_.stribeck_velocity;
      level += options_.stribeck_friction[i] * std::exp(-r * r);
    }
    f[i] = level * std::tanh(v[i] / options_.friction_smoothing) + options_.viscous_friction[i] * v[i];
  }
  return f;
}

Vec4 Plant::electromagnetic_torque(const Vec4& current_torque, const Vec4& theta) const noexcept {
  if (!has_ripple_) return current_torque;
  Vec4 tau;
  const double n_cog = options_.cogging_periods_per_rev, n_rip = options_.torque_ripple_periods_per_rev;
  for (int i = 0; i < 4; ++i) {
    tau[i] = current_torque[i] * (1.0 + options_.torque_ripple * std::sin(n_rip * theta[i] + ripple_phase_[i])) +
             options_.cogging_torque * std::sin(n_cog * theta[i] + cogging_phase_[i]);
  }
  return tau;
}

ModelStatus Plant::derivative(const State& s, const Vec4& current_torque, Rate& r) const noexcept {
  if (!s.Xd.allFinite() || !s.theta.allFinite() || !s.thetad.allFinite()) return ModelStatus::kNotFinite;
  // One geometry evaluation serves the joint velocity, the friction and the dynamics.
  detail::ChainGeometry<double> geo;
  ModelStatus st = detail::regular_chain_geometry(load_, s.X, geo);
  if (st != ModelStatus::kOk) return st;
  detail::CartesianTerms<double> terms;
  st = detail::cartesian_terms(load_, geo, s.Xd, terms);
  if (st != ModelStatus::kOk) return st;
  r.Xd = s.Xd;
  if (stiffness_ > 0.0) {
    // Two-inertia chain: the rotor drives its arm through the spring-damper.
    const Vec4 spring = stiffness_ * (s.theta - geo.q) + damping_ * (s.thetad - terms.qd);
    detail::cartesian_acceleration(terms, spring, r.Xdd);
    Vec4 rotor = electromagnetic_torque(current_torque, s.theta) - spring;
    if (has_friction_) rotor -= friction_torque(s.thetad);
    r.thetad = s.thetad;
    r.thetadd = rotor / rotor_inertia_;
  } else {
    Vec4 joint_torque = electromagnetic_torque(current_torque, geo.q);
    if (has_friction_) joint_torque -= friction_torque(terms.qd);
    detail::cartesian_acceleration(terms, joint_torque, r.Xdd);
    r.thetad.setZero();
    r.thetadd.setZero();
  }
  if (!r.Xdd.allFinite() || !r.thetadd.allFinite()) return ModelStatus::kParallelSingularity;
  return ModelStatus::kOk;
}

ModelStatus Plant::update_joint_state() noexcept {
  Mat4 Jm;
  const ModelStatus s = model_.jacobian(X_, Jm);
  if (s != ModelStatus::kOk) return s;
  const ModelStatus s_ik = model_.inverse_kinematics(X_, q_);
  if (s_ik != ModelStatus::kOk) return s_ik;
  qd_.noalias() = Jm * Xd_;
  return ModelStatus::kOk;
}

void Plant::measure() noexcept {
  // The encoder sits on the rotor: θ, which is q when the chain is rigid.
  const Vec4 previous = q_meas_;
  if (encoder_step_ > 0.0) {
    q_meas_ = (theta_.array() / encoder_step_).round() * encoder_step_;
  } else {
    q_meas_ = theta_;
  }
  Vec4 raw = thetad_;
  if (options_.velocity == VelocityMeasurement::kBackwardDifference) {
    raw = (q_meas_ - previous) / options_.period;
  }
  qd_meas_ += filter_alpha_ * (raw - qd_meas_);
}

namespace {

// s + h r, the RK4 stage state.
template <class State, class Rate>
State advanced(const State& s, double h, const Rate& r) {
  return {s.X + h * r.Xd, s.Xd + h * r.Xdd, s.theta + h * r.thetad, s.thetad + h * r.thetadd};
}

}  // namespace

PlantStepInfo Plant::step(const Vec4& torque_command) noexcept {
  PlantStepInfo info;
  if (!torque_command.allFinite()) {
    info.status = ModelStatus::kNotFinite;
    return info;
  }
  Vec4 torque = torque_command;
  if (options_.one_period_delay) {
    torque = pending_torque_;
    pending_torque_ = torque_command;
  }
  torque = torque.cwiseMax(-options_.torque_limit).cwiseMin(options_.torque_limit);
  info.applied_torque = torque;

  const double h = options_.period / options_.substeps;
  State s{X_, Xd_, theta_, thetad_};
  // The current loop's output: exactly u + (i_0 - u) e^{-ω_b t} under the held command u,
  // evaluated at the RK4 stage times (without the lag: u throughout).
  Vec4 current = lag_full_ > 0.0 ? current_torque_ : torque;
  for (int k = 0; k < options_.substeps; ++k) {
    // Classical RK4 with the command held over the period (zero-order hold).
    const Vec4 current_mid = torque + lag_half_ * (current - torque);
    const Vec4 current_end = torque + lag_full_ * (current - torque);
    Rate r1, r2, r3, r4;
    ModelStatus st = derivative(s, current, r1);
    if (st == ModelStatus::kOk) st = derivative(advanced(s, 0.5 * h, r1), current_mid, r2);
    if (st == ModelStatus::kOk) st = derivative(advanced(s, 0.5 * h, r2), current_mid, r3);
    if (st == ModelStatus::kOk) st = derivative(advanced(s, h, r3), current_end, r4);
    if (st != ModelStatus::kOk) {
      info.status = st;
      return info;
    }
    s.X += (h / 6.0) * (r1.Xd + 2.0 * r2.Xd + 2.0 * r3.Xd + r4.Xd);
    s.Xd += (h / 6.0) * (r1.Xdd + 2.0 * r2.Xdd + 2.0 * r3.Xdd + r4.Xdd);
    s.theta += (h / 6.0) * (r1.thetad + 2.0 * r2.thetad + 2.0 * r3.thetad + r4.thetad);
    s.thetad += (h / 6.0) * (r1.thetadd + 2.0 * r2.thetadd + 2.0 * r3.thetadd + r4.thetadd);
    current = current_end;
  }
  const Vec4 X_prev = X_, Xd_prev = Xd_;
  X_ = s.X;
  Xd_ = s.Xd;
  const ModelStatus st = update_joint_state();
  if (st != ModelStatus::kOk || !s.theta.allFinite() || !s.thetad.allFinite()) {
    X_ = X_prev;
    Xd_ = Xd_prev;
    update_joint_state();
    info.status = st != ModelStatus::kOk ? st : ModelStatus::kNotFinite;
    return info;
  }
  if (stiffness_ > 0.0) {
    theta_ = s.theta;
    thetad_ = s.thetad;
  } else {
    theta_ = q_;
    thetad_ = qd_;
  }
  current_torque_ = current;
  motor_torque_ = electromagnetic_torque(current_torque_, theta_);
  info.motor_torque = motor_torque_;
  time_ += options_.period;
  measure();
  return info;
}

}  // namespace veloce
