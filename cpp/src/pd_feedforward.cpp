#include <veloce/pd_feedforward.hpp>

#include <cmath>
#include <sstream>

#include <veloce/clock.hpp>
#include <veloce/error.hpp>

namespace veloce {

std::string PdFeedforwardSettings::validation_error() const {
  if (!(std::isfinite(feedforward_scale) && feedforward_scale >= 0.0)) {
    std::ostringstream msg;
    msg << "feedforward_scale must be >= 0 and finite, got " << feedforward_scale;
    return msg.str();
  }
  if (std::string e = first_part_error({{"pd", pd.validation_error()}}); !e.empty()) return e;
  return structural_mode_error(structural_mode_hz);
}

PdFeedforwardController::PdFeedforwardController(const Model& model, const PdFeedforwardSettings& settings)
    : model_(model),
      settings_(validated(settings, "pd_ff settings")),
      compensation_(model_.params(), settings_.structural_mode_hz, Prevalidated{}) {}

StepInfo PdFeedforwardController::step(const Measurement& measurement, const Reference& reference, double t,
                                       Vec4& torque) noexcept {
  const double start = monotonic_us();
  StepInfo info;
  const PdSettings& pd = settings_.pd;
  bool ok = !faulted_ && std::isfinite(t) &&  // a NaN or infinite time is a fault like a NaN measurement
            measurement_plausible(measurement, pd.max_joint_angle, pd.max_joint_velocity);
  ReferenceSample ref;
  Vec4 tau_id = Vec4::Zero();
  if (ok) {
    ref = reference.sample(t);
    ok = model_.inverse_dynamics(ref.X, ref.Xd, ref.Xdd, tau_id) == ModelStatus::kOk;  // the arm's motion
    ref = compensation_.shifted(reference, t, ref);  // what the motors' encoders must read
  }
  if (!ok) {
    faulted_ = true;
    feedforward_.setZero();
    torque.setZero();  // safe torque off, as the PD: see docs/controllers.md
    info.status = ControllerStatus::kFault;
  } else {
    feedforward_ = settings_.feedforward_scale * tau_id;
    const double lim = pd.torque_limit;
    torque = (feedforward_ + pd_law(pd, measurement.q, measurement.qd, ref.q, ref.qd)).cwiseMax(-lim).cwiseMin(lim);
  }
  info.compute_us = monotonic_us() - start;
  return info;
}

}  // namespace veloce
