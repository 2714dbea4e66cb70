#pragma once
//! Outcomes of the Delta robot's kinematic and dynamic kernels (docs/delta.md §2).
//!
//! Its own enum, not veloce::ModelStatus: the Delta kernel is header-only and links to
//! nothing, and its forward kinematics fails in ways VELOCE's Newton iteration does not
//! (no intersection, collinear sphere centres) and never fails to converge.

namespace veloce::delta {

enum class DeltaStatus {
  kOk = 0,               //!< every output is written and finite
  kNotFinite,            //!< an input contained NaN or infinity (or a huge one overflowed)
  kOutOfReach,           //!< inverse kinematics: a chain cannot close (|G_i| >= rho_i)
  kNoIntersection,       //!< forward kinematics: the three spheres have no common point
  kCollinearCentres,     //!< forward kinematics: the sphere centres are (nearly) collinear
  kSerialSingularity,    //!< an upper arm is aligned with its forearm (B of J_m = B^-1 A)
  kParallelSingularity,  //!< the forearms lose rank (A of J_m), or a mass matrix is not PD
};

constexpr const char* to_string(DeltaStatus s) noexcept {
  switch (s) {
    case DeltaStatus::kOk: return "ok";
    case DeltaStatus::kNotFinite: return "input not finite";
    case DeltaStatus::kOutOfReach: return "pose out of reach";
    case DeltaStatus::kNoIntersection: return "joint angles admit no pose";
    case DeltaStatus::kCollinearCentres: return "forward kinematics degenerate (collinear elbows)";
    case DeltaStatus::kSerialSingularity: return "serial singularity";
    case DeltaStatus::kParallelSingularity: return "parallel singularity";
  }
  return "unknown status";
}

constexpr bool ok(DeltaStatus s) noexcept { return s == DeltaStatus::kOk; }

}  // namespace veloce::delta
