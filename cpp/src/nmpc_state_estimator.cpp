#include <veloce/nmpc_state_estimator.hpp>

namespace veloce {

NmpcStateEstimator::NmpcStateEstimator(const Model& model, const ForwardKinematicsSettings& forward_kinematics,
                                       const ObserverSettings& observer)
    : model_(model), fk_(forward_kinematics), observer_(observer) {
  reset();
}

void NmpcStateEstimator::reset() noexcept {
  X_ = model_.home_pose();
  Xd_.setZero();
  pose_known_ = false;
  observer_.reset();
}

bool NmpcStateEstimator::update(const Measurement& measurement) noexcept {
  Vec4 X, Xd;
  if (model_.measured_state(measurement.q, measurement.qd, pose_known_ ? X_ : model_.home_pose(), X, Xd, fk_)
          .status != ModelStatus::kOk) {
    return false;
  }
  observer_.update(X, Xd);
  X_ = X;
  Xd_ = Xd;
  pose_known_ = true;
  return true;
}

}  // namespace veloce
