#pragma once
//! The VELOCE model: kinematics, Jacobians and simplified dynamics (docs/model.md §2–3).
//!
//! Every evaluation is noexcept, allocation-free and returns a ModelStatus; outputs are
//! only written when the status is kOk, so a caller never sees NaN from a failed call.
//! Pose X = (x, y, z, α) [m, m, m, rad]; joints q [rad]; torques [N m].

#include <string>

#include <veloce/detail/closure_kinematics.hpp>
#include <veloce/detail/model_kernels.hpp>
#include <veloce/error.hpp>
#include <veloce/params.hpp>
#include <veloce/status.hpp>
#include <veloce/types.hpp>
#include <veloce/field_list.hpp>

namespace veloce {

//! Outcome of forward kinematics by Newton's method.
struct ForwardKinematicsInfo {
  ModelStatus status = ModelStatus::kNotConverged;
  int iterations = 0;     //!< Newton steps taken
  //! An upper bound on max |IK(X) - q| at the returned X [rad] (+inf when none holds there):
  //! certified from the loop-closure residual (detail::closure_angle_bound).
  double residual = 0.0;
};

//! Settings of the forward kinematics Newton iteration.
struct ForwardKinematicsSettings {
  int max_iterations = 20;     //!< hard cap: bounds the real-time cost
  double tolerance = 1e-12;    //!< on (a bound on) max |IK(X) - q| [rad]

  //! Empty when valid (a cap in [1, 100], a positive tolerance), otherwise why not.
  std::string validation_error() const;
};

//! The field list of ForwardKinematicsSettings (field_list.hpp).
template <class S, class V, field_list_for<S, ForwardKinematicsSettings> = 0>
void visit_fields(S& s, V&& v) {
  v("max_iterations", s.max_iterations,
    field_doc("Newton cap of the forward kinematics").flat_name("fk_max_iterations"));
  v("tolerance", s.tolerance, field_doc("forward kinematics tolerance [rad]").flat_name("fk_tolerance"));
}

//! The last converged forward kinematics of a periodic caller: the next call starts from X
//! with the factors of A there (its first Newton step is a chord step, no factorization),
//! returns X itself when q did not change (the encoders often do not between periods), and
//! takes cos q and sin q from the anchor when q moved little.
struct ForwardKinematicsCache {
  Vec4 X = Vec4::Zero();
  Vec4 q = Vec4::Zero();       //!< the joints X was solved for
  detail::Lu4 lu;              //!< factors of A at (X, q)
  Vec4 b = Vec4::Zero();       //!< diagonal of B at (X, q)
  double residual = 0.0;       //!< the bound on max |IK(X) - q|
  detail::JointTrigAnchor trig;
  bool valid = false;  //!< false: start from home
};

//! Joint-space dynamics M(q) q̈ + N(q, q̇) q̇ + G(q) = Γ at one state.
struct JointDynamics {
  Mat4 M;    //!< joint mass matrix I_tot + J_m^-T M_tot J_m^-1 [kg m^2]
  Vec4 Nqd;  //!< N(q, q̇) q̇ = -J_m^-T M_tot J_m^-1 J̇_m Ẋ [N m]
  Vec4 G;    //!< gravity G_q + J_m^-T G_X [N m]
};

//! The VELOCE robot model. Immutable after construction; cheap to copy.
class Model {
 public:
  //! Throws InvalidArgument when the parameters are invalid.
  explicit Model(const Params& params = Params{});
  //! For an owner that has validated params itself (Plant): no second check.
  Model(const Params& params, Prevalidated);

  const Params& params() const noexcept { return params_; }
  const ModelConstants& constants() const noexcept { return c_; }

  //! The pose at q = 0, (0, 0, -sqrt(L_f^2 - (R + L_a - r)^2), 0) with the defaults.
  Vec4 home_pose() const noexcept;

  //! q = IK(X), elbow-out branch.
  ModelStatus inverse_kinematics(const Vec4& X, Vec4& q) const noexcept;

  //! Inverse Jacobian J_m with q̇ = J_m Ẋ; checks serial and parallel singularity.
  ModelStatus jacobian(const Vec4& X, Mat4& Jm) const noexcept;

  //! J̇_m Ẋ, the velocity product of q̈ = J_m Ẍ + J̇_m Ẋ.
  ModelStatus jdot_xdot(const Vec4& X, const Vec4& Xd, Vec4& out) const noexcept;

  //! X with IK(X) = q by Newton's method warm-started from guess.
  ForwardKinematicsInfo forward_kinematics(const Vec4& q, const Vec4& guess, Vec4& X,
                                           const ForwardKinematicsSettings& settings = {}) const noexcept;

  //! Forward kinematics of q and Ẋ = J_m^-1 q̇ at the result, sharing one geometry evaluation:
  //! the measured state of a controller. X and Xd are written only when the status is kOk.
  ForwardKinematicsInfo measured_state(const Vec4& q, const Vec4& qd, const Vec4& guess, Vec4& X, Vec4& Xd,
                                       const ForwardKinematicsSettings& settings = {}) const noexcept;

  //! The same, warm-started from the cache (home when it is not valid), which it updates on
  //! success: one geometry evaluation fewer per call for a periodic caller.
  ForwardKinematicsInfo measured_state(const Vec4& q, const Vec4& qd, ForwardKinematicsCache& cache, Vec4& X,
                                       Vec4& Xd, const ForwardKinematicsSettings& settings = {}) const noexcept;

  //! q, q̇ = J_m Ẋ and q̈ = J_m Ẍ + J̇_m Ẋ of a Cartesian motion in one pass (trajectories).
  ModelStatus joint_motion(const Vec4& X, const Vec4& Xd, const Vec4& Xdd, Vec4& q, Vec4& qd,
                           Vec4& qdd) const noexcept;
  //! q and q̇ = J_m Ẋ only (no J̇_m Ẋ): a PD term's reference.
  ModelStatus joint_motion(const Vec4& X, const Vec4& Xd, Vec4& q, Vec4& qd) const noexcept;

  //! Ẋ = J_m^-1 q̇ at pose X.
  ModelStatus cartesian_velocity(const Vec4& X, const Vec4& qd, Vec4& Xd) const noexcept;

  //! Ẍ from (M_tot + J_m^T I_tot J_m) Ẍ = J_m^T (Γ - I_tot J̇_m Ẋ - G_q) - G_X.
  ModelStatus forward_dynamics(const Vec4& X, const Vec4& Xd, const Vec4& tau, Vec4& Xdd) const noexcept;

  //! M(q), N(q, q̇) q̇ and G(q) of the joint-space form.
  ModelStatus joint_dynamics(const Vec4& X, const Vec4& Xd, JointDynamics& out) const noexcept;

  //! Γ that produces Ẍ at (X, Ẋ).
  ModelStatus inverse_dynamics(const Vec4& X, const Vec4& Xd, const Vec4& Xdd, Vec4& tau) const noexcept;

  //! Total mechanical energy (kinetic + potential) [J].
  ModelStatus energy(const Vec4& X, const Vec4& Xd, double& E) const noexcept;

 private:
  // Geometry plus singularity checks, shared by every public call.
  ModelStatus geometry(const Vec4& X, detail::ChainGeometry<double>& geo) const noexcept;
  // Newton on the loop-closure equations at q (cos q, sin q given) from x, which it updates.
  // lu_at_x: lu already holds the factors of A at x, or of a nearby pose (a chord step);
  // on return lu and r hold the factors and the residual at the returned x.
  ForwardKinematicsInfo closure_newton(const Vec4& q, const Vec4& cos_q, const Vec4& sin_q, Vec4& x,
                                       detail::Lu4& lu, bool lu_at_x, detail::ClosureResidual& r,
                                       const ForwardKinematicsSettings& settings) const noexcept;

  Params params_;
  ModelConstants c_;
};

}  // namespace veloce
