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

bool NmpcStateEstimator::update(const Measurement& measurement, bool pd_uses_observer,
                                Measurement& estimate) noexcept {
  Vec4 X, Xd;
  const ForwardKinematicsInfo fk =
      model_.forward_kinematics(measurement.q, pose_known_ ? X_ : model_.home_pose(), X, fk_);
  if (fk.status != ModelStatus::kOk || model_.cartesian_velocity(X, measurement.qd, Xd) != ModelStatus::kOk) {
    return false;
  }
  StateObserver next = observer_;
  next.update(X, Xd);
  Mat4 Jm;
  if (model_.jacobian(next.pose(), Jm) != ModelStatus::kOk) return false;
  observer_ = next;
  X_ = X;
  Xd_ = Xd;
  pose_known_ = true;
  estimate = measurement;
  if (pd_uses_observer) estimate.qd.noalias() = Jm * observer_.velocity();
  return true;
}

}  // namespace veloce
