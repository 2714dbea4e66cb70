#include <veloce/plant.hpp>

#include <cmath>
#include <limits>
#include <sstream>

#include <veloce/error.hpp>

namespace veloce {

namespace {

Params with_payload(Params p, const PlantOptions& options) {
  const std::string error = options.validation_error();
  if (!error.empty()) throw InvalidArgument("plant options: " + error);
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

std::string PlantOptions::validation_error() const {
  std::ostringstream msg;
  if (!(std::isfinite(period) && period > 0.0)) {
    msg << "period must be positive and finite, got " << period;
  } else if (substeps < 1 || substeps > 1000) {
    msg << "substeps must lie in [1, 1000], got " << substeps;
  } else if (!(torque_limit > 0.0)) {
    msg << "torque_limit must be positive (inf for none), got " << torque_limit;
  } else if (encoder_counts_per_rev < 0) {
    msg << "encoder_counts_per_rev must be >= 0 (0 for an exact position), got "
        << encoder_counts_per_rev;
  } else if (!(std::isfinite(velocity_filter_hz) && velocity_filter_hz >= 0.0)) {
    msg << "velocity_filter_hz must be >= 0 and finite, got " << velocity_filter_hz;
  } else if (!coulomb_friction.allFinite() || (coulomb_friction.array() < 0.0).any()) {
    msg << "coulomb_friction must be finite and >= 0";
  } else if (!viscous_friction.allFinite() || (viscous_friction.array() < 0.0).any()) {
    msg << "viscous_friction must be finite and >= 0";
  } else if (!(std::isfinite(friction_smoothing) && friction_smoothing > 0.0)) {
    msg << "friction_smoothing must be positive and finite, got " << friction_smoothing;
  } else if (!(std::isfinite(payload_mass) && payload_mass >= 0.0)) {
    msg << "payload_mass must be >= 0 and finite, got " << payload_mass;
  }
  return msg.str();
}

Plant::Plant(const Params& params, const PlantOptions& options)
    : model_(with_payload(params, options)), options_(options) {
  if (options_.encoder_counts_per_rev > 0) {
    encoder_step_ = 2.0 * M_PI / options_.encoder_counts_per_rev;
  }
  if (options_.velocity_filter_hz > 0.0) {
    // Discretized first-order low pass (backward Euler): y += a (u - y).
    const double wc_T = 2.0 * M_PI * options_.velocity_filter_hz * options_.period;
    filter_alpha_ = wc_T / (1.0 + wc_T);
  }
  reset(model_.home_pose(), Vec4::Zero());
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
  throw_if_error(update_joint_state(), "X");
  q_meas_ = q_;
  if (encoder_step_ > 0.0) q_meas_ = (q_.array() / encoder_step_).round() * encoder_step_;
  // No velocity history yet: the drive starts from the true velocity.
  qd_meas_ = qd_;
}

ModelStatus Plant::derivative(const Vec4& X, const Vec4& Xd, const Vec4& torque,
                              Vec4& Xdd) const noexcept {
  Vec4 joint_torque = torque;
  if ((options_.coulomb_friction.array() != 0.0).any() ||
      (options_.viscous_friction.array() != 0.0).any()) {
    Mat4 Jm;
    const ModelStatus s = model_.jacobian(X, Jm);
    if (s != ModelStatus::kOk) return s;
    const Vec4 qd = Jm * Xd;
    for (int i = 0; i < 4; ++i) {
      joint_torque[i] -= options_.coulomb_friction[i] * std::tanh(qd[i] / options_.friction_smoothing) +
                         options_.viscous_friction[i] * qd[i];
    }
  }
  return model_.forward_dynamics(X, Xd, joint_torque, Xdd);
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
  const Vec4 previous = q_meas_;
  if (encoder_step_ > 0.0) {
    q_meas_ = (q_.array() / encoder_step_).round() * encoder_step_;
  } else {
    q_meas_ = q_;
  }
  Vec4 raw = qd_;
  if (options_.velocity == VelocityMeasurement::kBackwardDifference) {
    raw = (q_meas_ - previous) / options_.period;
  }
  qd_meas_ += filter_alpha_ * (raw - qd_meas_);
}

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
  Vec4 X = X_, Xd = Xd_;
  for (int s = 0; s < options_.substeps; ++s) {
    // Classical RK4 on (X, Ẋ) with the torque held over the period (zero-order hold).
    Vec4 a1, a2, a3, a4;
    ModelStatus st = derivative(X, Xd, torque, a1);
    const Vec4 v1 = Xd;
    const Vec4 v2 = Xd + 0.5 * h * a1;
    if (st == ModelStatus::kOk) st = derivative(X + 0.5 * h * v1, v2, torque, a2);
    const Vec4 v3 = Xd + 0.5 * h * a2;
    if (st == ModelStatus::kOk) st = derivative(X + 0.5 * h * v2, v3, torque, a3);
    const Vec4 v4 = Xd + h * a3;
    if (st == ModelStatus::kOk) st = derivative(X + h * v3, v4, torque, a4);
    if (st != ModelStatus::kOk) {
      info.status = st;
      return info;
    }
    X += (h / 6.0) * (v1 + 2.0 * v2 + 2.0 * v3 + v4);
    Xd += (h / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
  }
  const Vec4 X_prev = X_, Xd_prev = Xd_;
  X_ = X;
  Xd_ = Xd;
  const ModelStatus st = update_joint_state();
  if (st != ModelStatus::kOk) {
    X_ = X_prev;
    Xd_ = Xd_prev;
    update_joint_state();
    info.status = st;
    return info;
  }
  time_ += options_.period;
  measure();
  return info;
}

}  // namespace veloce
