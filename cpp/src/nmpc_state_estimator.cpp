#include <veloce/nmpc_state_estimator.hpp>

namespace veloce {

NmpcStateEstimator::NmpcStateEstimator(const Model& model, const ForwardKinematicsSettings& forward_kinematics,
                                       const ObserverSettings& observer, double period)
    : model_(model), fk_(forward_kinematics), observer_(observer, period) {
  reset();
}

NmpcStateEstimator::NmpcStateEstimator(const Model& model, const ForwardKinematicsSettings& forward_kinematics,
                                       const ObserverSettings& observer, double period, Prevalidated)
    : model_(model), fk_(forward_kinematics), observer_(observer, period, Prevalidated{}) {
  reset();
}

void NmpcStateEstimator::reset() noexcept {
  X_ = model_.home_pose();
  fk_cache_.valid = false;
  observer_.reset();
}

bool NmpcStateEstimator::update(const Measurement& measurement) noexcept {
  Vec4 X, Xd;
  if (model_.measured_state(measurement.q, measurement.qd, fk_cache_, X, Xd, fk_).status != ModelStatus::kOk) {
    return false;
  }
  observer_.update(X, Xd);
  X_ = X;
  return true;
}

}  // namespace veloce
