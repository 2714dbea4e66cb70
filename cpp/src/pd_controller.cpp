#include <veloce/pd_controller.hpp>

#include <cmath>
#include <sstream>

#include <veloce/clock.hpp>
#include <veloce/error.hpp>

namespace veloce {

const char* to_string(ControllerStatus status) noexcept { return enum_name(status); }

std::string PdSettings::validation_error() const {
  std::ostringstream msg;
  if (!(std::isfinite(kp) && kp >= 0.0)) {
    msg << "kp must be >= 0 and finite, got " << kp;
  } else if (!(std::isfinite(kd) && kd >= 0.0)) {
    msg << "kd must be >= 0 and finite, got " << kd;
  } else if (!(std::isfinite(torque_limit) && torque_limit > 0.0)) {
    msg << "torque_limit must be positive and finite, got " << torque_limit;
  } else if (!(max_joint_angle > 0.0)) {
    msg << "max_joint_angle must be positive, got " << max_joint_angle;
  } else if (!(max_joint_velocity > 0.0)) {
    msg << "max_joint_velocity must be positive, got " << max_joint_velocity;
  }
  return msg.str();
}

bool measurement_plausible(const Measurement& m, double max_angle, double max_velocity) noexcept {
  return m.q.allFinite() && m.qd.allFinite() && m.q.cwiseAbs().maxCoeff() <= max_angle &&
         m.qd.cwiseAbs().maxCoeff() <= max_velocity;
}

PdController::PdController(const PdSettings& settings) : settings_(settings) {
  require_valid(settings_.validation_error(), "pd settings");
}

StepInfo PdController::step(const Measurement& measurement, const Reference& reference, double t,
                            Vec4& torque) noexcept {
  const double start = monotonic_us();
  StepInfo info;
  if (faulted_ || !std::isfinite(t) ||  // a NaN or infinite time is a fault like a NaN measurement
      !measurement_plausible(measurement, settings_.max_joint_angle, settings_.max_joint_velocity)) {
    faulted_ = true;
    torque.setZero();  // safe torque off: see docs/controllers.md
    info.status = ControllerStatus::kFault;
  } else {
    const ReferenceSample ref = reference.sample(t);
    const double lim = settings_.torque_limit;
    torque = pd_law(settings_, measurement.q, measurement.qd, ref.q, ref.qd).cwiseMax(-lim).cwiseMin(lim);
  }
  info.compute_us = monotonic_us() - start;
  return info;
}

}  // namespace veloce
