#pragma once
//! The measurement front end of an NMPC controller (docs/controllers.md): the measured state by
//! forward kinematics of the encoders, warm-started from the last pose, with Ẋ = J_m⁻¹ q̇
//! (Model::measured_state), fused by the model-based observer (state_observer.hpp).
//! Shared by ParameterizedNmpcPd and the classical NMPC.

#include <veloce/controller.hpp>
#include <veloce/model.hpp>
#include <veloce/state_observer.hpp>

namespace veloce {

//! FK + observer. update() and predict() are noexcept and allocation-free.
class NmpcStateEstimator {
 public:
  //! Throws InvalidArgument on invalid observer settings or period T_e [s].
  NmpcStateEstimator(const Model& model, const ForwardKinematicsSettings& forward_kinematics,
                     const ObserverSettings& observer, double period);
  //! Settings validated by the owner (error.hpp).
  NmpcStateEstimator(const Model& model, const ForwardKinematicsSettings& forward_kinematics,
                     const ObserverSettings& observer, double period, Prevalidated);

  //! Fuses a (plausible) measurement. False when the forward kinematics fails (the caller
  //! faults); then nothing is updated.
  bool update(const Measurement& measurement) noexcept;

  //! Propagates the observer over one period under the model acceleration of the applied torque.
  void predict(const Vec4& Xdd) noexcept { observer_.predict(Xdd); }

  //! Forgets the pose warm start and the observer state.
  void reset() noexcept;

  const StateObserver& observer() const noexcept { return observer_; }
  //! The measured pose (forward kinematics) of the last successful update.
  const Vec4& measured_pose() const noexcept { return X_; }

 private:
  Model model_;
  ForwardKinematicsSettings fk_;
  StateObserver observer_;
  ForwardKinematicsCache fk_cache_;  // warm start of the next forward kinematics
  Vec4 X_;
};

}  // namespace veloce
