#pragma once
//! Outcomes of model evaluations. Real-time calls return these instead of throwing.

namespace veloce {

//! Result of a kinematic or dynamic evaluation of the VELOCE model.
enum class ModelStatus {
  kOk = 0,                //!< evaluation succeeded, every output is finite
  kNotFinite,             //!< an input contained NaN or infinity
  kOutOfReach,            //!< a chain cannot close: |G_i| > rho_i in the inverse kinematics
  kSerialSingularity,     //!< an arm is aligned with its forearm (B of J_m = B^-1 A is singular)
  kParallelSingularity,   //!< the forearms lose rank (A of J_m is singular)
  kNotConverged,          //!< forward kinematics Newton did not reach its tolerance
};

//! A short, stable, human readable description of a status.
const char* to_string(ModelStatus status) noexcept;

//! True when the status is kOk.
constexpr bool ok(ModelStatus status) noexcept { return status == ModelStatus::kOk; }

}  // namespace veloce
