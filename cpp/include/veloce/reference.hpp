#pragma once
//! The desired motion a controller tracks, sampled at any time without allocation.

#include <veloce/types.hpp>

namespace veloce {

//! Desired state at one instant, in Cartesian and joint space.
struct ReferenceSample {
  Vec4 X = Vec4::Zero();    //!< pose [m, m, m, rad]
  Vec4 Xd = Vec4::Zero();   //!< pose velocity
  Vec4 Xdd = Vec4::Zero();  //!< pose acceleration
  Vec4 q = Vec4::Zero();    //!< joint angles [rad]
  Vec4 qd = Vec4::Zero();   //!< joint velocities [rad/s]
  Vec4 qdd = Vec4::Zero();  //!< joint accelerations [rad/s^2]
};

//! A reference a controller can preview over its horizon. sample() is on the real-time
//! path: noexcept, allocation-free; times beyond the end hold the final sample.
class Reference {
 public:
  virtual ~Reference() = default;
  virtual ReferenceSample sample(double t) const noexcept = 0;
  //! Only the Cartesian part (X, Ẋ, Ẍ); the joint part may be left zero. Cheaper where
  //! the joint part needs inverse kinematics, so predictors call this where they can.
  virtual ReferenceSample sample_cartesian(double t) const noexcept { return sample(t); }
  //! X, Ẋ, Ẍ, q and q̇; q̈ may be left zero. What a PD term on the reference needs (the NMPC
  //! controllers): cheaper where q̈ = J_m Ẍ + J̇_m Ẋ would need J̇_m Ẋ.
  virtual ReferenceSample sample_without_qdd(double t) const noexcept { return sample(t); }
  virtual double duration() const noexcept = 0;  //!< [s]
};

}  // namespace veloce
