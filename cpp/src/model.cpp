#include <veloce/model.hpp>

#include <cmath>

#include <Eigen/LU>

namespace veloce {
namespace {

// Ẋ = A⁻¹ B q̇ from the factors of A at a converged pose (docs/model.md §2). A non-finite solve
// is a parallel singularity: info says so, and false is returned.
inline bool closure_velocity(const detail::Lu4& lu, const Vec4& b, const Vec4& qd, Vec4& xd,
                      ForwardKinematicsInfo& info) noexcept {
  xd = detail::lu4_solve(lu, b.cwiseProduct(qd));
  if (xd.allFinite()) return true;
  info.status = ModelStatus::kParallelSingularity;
  return false;
}

}  // namespace

ModelConstants ModelConstants::from(const Params& p) {
  ModelConstants c;
  for (int i = 0; i < 4; ++i) {
    c.cos_theta[i] = std::cos(p.actuator_azimuths[i]);
    c.sin_theta[i] = std::sin(p.actuator_azimuths[i]);
    c.delta[i] = p.drives_upper[i] ? 1.0 : 0.0;
  }
  c.R = p.base_radius;
  c.La = p.arm_length;
  c.Lf = p.forearm_length;
  c.r = p.plate_radius;
  c.k = p.screw_lead / (2.0 * M_PI);
  c.h0 = p.upper_offset;
  const double half_forearm = 0.5 * p.forearm_mass;
  // Seed eq. (1): M = M_tp + 4 M_forearm / 2, shared by the two plate parts.
  const double plate = p.plate_mass + 4.0 * half_forearm;
  c.m_up = p.upper_mass_share * plate;
  c.m_sum = plate + p.payload_mass;
  c.I_tot = p.actuator_inertia + p.arm_inertia + p.arm_length * p.arm_length * half_forearm;
  c.I_tool = p.tool_inertia;
  c.g = p.gravity;
  // Arm as a uniform rod about the motor axis: I_arm = m L^2 / 3, centre of mass at L/2.
  const double m_arm = 3.0 * p.arm_inertia / (p.arm_length * p.arm_length);
  c.gq = (p.arm_length * half_forearm + m_arm * 0.5 * p.arm_length) * p.gravity;
  c.M_tot.setZero();
  c.M_tot(0, 0) = c.M_tot(1, 1) = c.M_tot(2, 2) = c.m_sum;
  c.M_tot(2, 3) = c.M_tot(3, 2) = c.m_up * c.k;
  c.M_tot(3, 3) = c.m_up * c.k * c.k + c.I_tool;
  c.G_X << 0.0, 0.0, c.m_sum * c.g, c.m_up * c.k * c.g;
  return c;
}

std::string ForwardKinematicsSettings::validation_error() const {
  if (max_iterations < 1 || max_iterations > 100) {
    return "max_iterations must lie in [1, 100], got " + std::to_string(max_iterations);
  }
  if (!(std::isfinite(tolerance) && tolerance > 0.0)) return "tolerance must be positive and finite";
  return {};
}

Model::Model(const Params& params) : params_(params) {
  params_.validate();
  c_ = ModelConstants::from(params_);
}

Model::Model(const Params& params, Prevalidated) : params_(params) { c_ = ModelConstants::from(params_); }

Vec4 Model::home_pose() const noexcept {
  const double reach = c_.R + c_.La - c_.r;
  return Vec4(0.0, 0.0, -std::sqrt(c_.Lf * c_.Lf - reach * reach), 0.0);
}

ModelStatus Model::geometry(const Vec4& X, detail::ChainGeometry<double>& geo) const noexcept {
  return detail::regular_chain_geometry(c_, X, geo);
}

ModelStatus Model::inverse_kinematics(const Vec4& X, Vec4& q) const noexcept {
  detail::ChainGeometry<double> geo;
  const ModelStatus s = detail::chain_geometry(c_, X, geo);
  // IK alone exists at singular poses too; only reachability matters here.
  if (s == ModelStatus::kNotFinite || s == ModelStatus::kOutOfReach) return s;
  q = geo.q;
  return ModelStatus::kOk;
}

ModelStatus Model::jacobian(const Vec4& X, Mat4& Jm) const noexcept {
  detail::ChainGeometry<double> geo;
  const ModelStatus s = geometry(X, geo);
  if (s != ModelStatus::kOk) return s;
  detail::jacobian_from(geo, Jm);
  return ModelStatus::kOk;
}

ModelStatus Model::jdot_xdot(const Vec4& X, const Vec4& Xd, Vec4& out) const noexcept {
  detail::VelocityKinematics k;
  const ModelStatus s = detail::velocity_kinematics(c_, X, Xd, k);
  if (s != ModelStatus::kOk) return s;
  out = k.jdot_xd;
  return ModelStatus::kOk;
}

ForwardKinematicsInfo Model::forward_kinematics(const Vec4& q, const Vec4& guess, Vec4& X,
                                                const ForwardKinematicsSettings& settings) const noexcept {
  Vec4 Xd;
  return measured_state(q, Vec4::Zero(), guess, X, Xd, settings);
}

ForwardKinematicsInfo Model::measured_state(const Vec4& q, const Vec4& qd, const Vec4& guess, Vec4& X, Vec4& Xd,
                                            const ForwardKinematicsSettings& settings) const noexcept {
  ForwardKinematicsInfo info;
  if (!q.allFinite() || !qd.allFinite() || !guess.allFinite()) {
    info.status = ModelStatus::kNotFinite;
    return info;
  }
  Vec4 x = guess, cos_q, sin_q;
  for (int i = 0; i < 4; ++i) {
    cos_q[i] = std::cos(q[i]);
    sin_q[i] = std::sin(q[i]);
  }
  detail::Lu4 lu;
  detail::ClosureResidual r;
  info = closure_newton(q, cos_q, sin_q, x, lu, false, r, settings);
  if (info.status != ModelStatus::kOk) return info;
  // A Ẋ = B q̇ at the converged pose, with the factors Newton left there.
  Vec4 xd;
  if (!closure_velocity(lu, r.b, qd, xd, info)) return info;
  X = x;
  Xd = xd;
  return info;
}

ForwardKinematicsInfo Model::measured_state(const Vec4& q, const Vec4& qd, ForwardKinematicsCache& cache, Vec4& X,
                                            Vec4& Xd, const ForwardKinematicsSettings& settings) const noexcept {
  ForwardKinematicsInfo info;
  if (!q.allFinite() || !qd.allFinite()) {
    info.status = ModelStatus::kNotFinite;
    return info;
  }
  if (cache.valid && (q.array() == cache.q.array()).all()) {
    // The same joints as last time: the same pose (it passed the test for exactly this q).
    Vec4 xd;
    if (!closure_velocity(cache.lu, cache.b, qd, xd, info)) return info;
    info.status = ModelStatus::kOk;
    info.residual = cache.residual;
    X = cache.X;
    Xd = xd;
    return info;
  }
  Vec4 cos_q, sin_q;
  detail::joint_trig(q, cache.trig, cos_q, sin_q);
  Vec4 x = cache.valid ? cache.X : home_pose();
  detail::Lu4 lu = cache.lu;
  detail::ClosureResidual r;
  info = closure_newton(q, cos_q, sin_q, x, lu, cache.valid, r, settings);
  if (info.status != ModelStatus::kOk) return info;
  Vec4 xd;
  if (!closure_velocity(lu, r.b, qd, xd, info)) return info;
  X = x;
  Xd = xd;
  cache.X = x;
  cache.q = q;
  cache.lu = lu;
  cache.b = r.b;
  cache.residual = info.residual;
  cache.valid = true;
  return info;
}

ForwardKinematicsInfo Model::closure_newton(const Vec4& q, const Vec4& cos_q, const Vec4& sin_q, Vec4& x,
                                            detail::Lu4& lu, bool lu_at_x, detail::ClosureResidual& r,
                                            const ForwardKinematicsSettings& settings) const noexcept {
  ForwardKinematicsInfo info;
  detail::ClosureChains chains;
  detail::closure_chains(c_, cos_q, sin_q, chains);
  detail::closure_residual(c_, chains, x, r);
  double bound = detail::closure_angle_bound(c_, chains, q, r);
  // fresh: lu holds the factors at x itself, not at an earlier pose (a chord step). The
  // caller's factors of the last period's pose serve as chord steps while they contract
  // fast; once refactored, every step is a Newton step.
  bool fresh = false, chord = lu_at_x;
  if (!lu_at_x) {
    detail::lu4_factor(r.A, lu);
    fresh = true;
  }
  int it = 0;
  detail::ClosureResidual trial_r;
  while (!(bound <= settings.tolerance) && it < settings.max_iterations) {
    // ½ ∂f/∂X = A: the Newton step solves A dX = −f / 2.
    const Vec4 step = detail::lu4_solve(lu, -0.5 * r.f);
    ++it;
    bool accepted = false;
    double previous = r.merit;
    if (step.allFinite()) {
      // Backtrack while the step does not reduce the residual.
      double scale = 1.0;
      for (int halving = 0; halving < 30 && !accepted; ++halving, scale *= 0.5) {
        const Vec4 trial = x + scale * step;
        detail::closure_residual(c_, chains, trial, trial_r);
        if (trial_r.merit < r.merit) {
          x = trial;
          r = trial_r;
          accepted = true;
        }
      }
    }
    if (!accepted) {
      if (fresh) {
        if (!step.allFinite()) info.status = ModelStatus::kParallelSingularity;
        break;
      }
      // The chord step of an earlier pose's matrix failed: a Newton step from here.
      detail::lu4_factor(r.A, lu);
      fresh = true;
      chord = false;
      continue;
    }
    bound = detail::closure_angle_bound(c_, chains, q, r);
    // Keep the earlier matrix while it contracts fast (a chord step costs one solve);
    // refactor at the new point otherwise.
    fresh = false;
    if (!(chord && r.merit <= previous / 16.0) && !(bound <= settings.tolerance)) {
      detail::lu4_factor(r.A, lu);
      fresh = true;
      chord = false;
    }
  }
  info.iterations = it;
  info.residual = bound;
  if (!(bound <= settings.tolerance)) {
    if (info.status != ModelStatus::kParallelSingularity) info.status = ModelStatus::kNotConverged;
    return info;
  }
  if (!fresh) detail::lu4_factor(r.A, lu);  // the factors at the returned pose
  // The singularity tests of Model::geometry at the converged pose, the determinant from the
  // factors just made.
  for (int i = 0; i < 4; ++i) {
    if (!detail::serial_regular(c_, r.b[i])) {
      info.status = ModelStatus::kSerialSingularity;
      return info;
    }
  }
  if (!detail::parallel_regular(r.A, detail::lu4_determinant(lu))) {
    info.status = ModelStatus::kParallelSingularity;
    return info;
  }
  info.status = ModelStatus::kOk;
  return info;
}

ModelStatus Model::joint_motion(const Vec4& X, const Vec4& Xd, Vec4& q, Vec4& qd) const noexcept {
  if (!Xd.allFinite()) return ModelStatus::kNotFinite;
  detail::ChainGeometry<double> geo;
  const ModelStatus s = geometry(X, geo);
  if (s != ModelStatus::kOk) return s;
  for (int i = 0; i < 4; ++i) qd[i] = geo.A.row(i).dot(Xd) / geo.b[i];
  q = geo.q;
  return ModelStatus::kOk;
}

ModelStatus Model::joint_motion(const Vec4& X, const Vec4& Xd, const Vec4& Xdd, Vec4& q, Vec4& qd,
                                Vec4& qdd) const noexcept {
  if (!Xdd.allFinite()) return ModelStatus::kNotFinite;
  detail::VelocityKinematics k;
  const ModelStatus s = detail::velocity_kinematics(c_, X, Xd, k);
  if (s != ModelStatus::kOk) return s;
  q = k.geo.q;
  qd = k.qd;
  qdd.noalias() = k.Jm * Xdd;
  qdd += k.jdot_xd;
  return ModelStatus::kOk;
}

ModelStatus Model::cartesian_velocity(const Vec4& X, const Vec4& qd, Vec4& Xd) const noexcept {
  if (!qd.allFinite()) return ModelStatus::kNotFinite;
  detail::ChainGeometry<double> geo;
  const ModelStatus s = geometry(X, geo);
  if (s != ModelStatus::kOk) return s;
  // A Ẋ = B q̇
  Xd = detail::solve4(geo.A, geo.b.cwiseProduct(qd));
  return Xd.allFinite() ? ModelStatus::kOk : ModelStatus::kParallelSingularity;
}

ModelStatus Model::forward_dynamics(const Vec4& X, const Vec4& Xd, const Vec4& tau,
                                    Vec4& Xdd) const noexcept {
  if (!Xd.allFinite() || !tau.allFinite()) return ModelStatus::kNotFinite;
  detail::ChainGeometry<double> geo;
  ModelStatus s = geometry(X, geo);
  if (s != ModelStatus::kOk) return s;
  detail::CartesianTerms<double> terms;
  s = detail::cartesian_terms(c_, geo, Xd, terms);
  if (s != ModelStatus::kOk) return s;
  detail::cartesian_acceleration(terms, tau, Xdd);
  return ModelStatus::kOk;
}

ModelStatus Model::joint_dynamics(const Vec4& X, const Vec4& Xd, JointDynamics& out) const noexcept {
  detail::VelocityKinematics k;
  const ModelStatus s = detail::velocity_kinematics(c_, X, Xd, k);
  if (s != ModelStatus::kOk) return s;
  const detail::ChainGeometry<double>& geo = k.geo;
  const Vec4& jdx = k.jdot_xd;
  const Eigen::PartialPivLU<Mat4> lu(k.Jm);
  const Mat4 Jinv = lu.inverse();
  out.M.noalias() = Jinv.transpose() * c_.M_tot * Jinv;
  out.M.diagonal().array() += c_.I_tot;
  out.Nqd.noalias() = -(Jinv.transpose() * (c_.M_tot * (Jinv * jdx)));
  out.G.noalias() = Jinv.transpose() * c_.G_X;
  for (int i = 0; i < 4; ++i) out.G[i] -= c_.gq * geo.cos_q[i];
  if (!out.M.allFinite() || !out.Nqd.allFinite() || !out.G.allFinite()) {
    return ModelStatus::kParallelSingularity;
  }
  return ModelStatus::kOk;
}

ModelStatus Model::inverse_dynamics(const Vec4& X, const Vec4& Xd, const Vec4& Xdd,
                                    Vec4& tau) const noexcept {
  if (!Xdd.allFinite()) return ModelStatus::kNotFinite;
  detail::VelocityKinematics k;
  const ModelStatus s = detail::velocity_kinematics(c_, X, Xd, k);
  if (s != ModelStatus::kOk) return s;
  const Mat4& Jm = k.Jm;
  const Vec4& jdx = k.jdot_xd;
  // Γ = I_tot q̈ + G_q + J_m^-T (M_tot Ẍ + G_X), q̈ = J_m Ẍ + J̇_m Ẋ
  const Vec4 plate_force = c_.M_tot * Xdd + c_.G_X;
  const Vec4 reflected = Jm.transpose().partialPivLu().solve(plate_force);
  const Vec4 qdd = Jm * Xdd + jdx;
  for (int i = 0; i < 4; ++i) {
    tau[i] = c_.I_tot * qdd[i] - c_.gq * k.geo.cos_q[i] + reflected[i];
  }
  return tau.allFinite() ? ModelStatus::kOk : ModelStatus::kParallelSingularity;
}

ModelStatus Model::energy(const Vec4& X, const Vec4& Xd, double& E) const noexcept {
  if (!Xd.allFinite()) return ModelStatus::kNotFinite;
  detail::ChainGeometry<double> geo;
  const ModelStatus s = geometry(X, geo);
  if (s != ModelStatus::kOk) return s;
  Mat4 Jm;
  detail::jacobian_from(geo, Jm);
  const Vec4 qd = Jm * Xd;
  const double kinetic = 0.5 * Xd.dot(c_.M_tot * Xd) + 0.5 * c_.I_tot * qd.squaredNorm();
  double potential = c_.g * (c_.m_sum * X[2] + c_.m_up * (c_.h0 + c_.k * X[3]));
  // Elbow masses and arm centres of mass sit at height -L_a sin q_i (resp. -r_G sin q_i).
  for (int i = 0; i < 4; ++i) potential -= c_.gq * geo.sin_q[i];
  E = kinetic + potential;
  return ModelStatus::kOk;
}

}  // namespace veloce
