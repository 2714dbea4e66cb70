#include <veloce/parameterized_nmpc_pd.hpp>

#include <cmath>

#include <veloce/clock.hpp>
#include <veloce/error.hpp>

namespace veloce {

namespace {

const ParameterizedNmpcPdSettings& validated(const ParameterizedNmpcPdSettings& s) {
  require_valid(s.validation_error(), "nmpc settings");
  return s;
}

}  // namespace

ControllerStatus controller_status(SolverStatus s) noexcept {
  switch (s) {
    case SolverStatus::kConverged:
      return ControllerStatus::kOk;
    case SolverStatus::kMaxIterations:
      return ControllerStatus::kMaxIterations;
    case SolverStatus::kTimeLimit:
      return ControllerStatus::kTimeLimit;
    case SolverStatus::kNotFinite:
    case SolverStatus::kFailure:
      return ControllerStatus::kSolverFailure;
  }
  return ControllerStatus::kSolverFailure;
}

std::string ParameterizedNmpcPdSettings::validation_error() const {
  const std::string part_error = first_part_error({
      {"pd", pd.validation_error()},
      {"parameterization", parameterization.validation_error()},
      {"cost", cost.validation_error()},
      {"observer", observer.validation_error()},
      {"forward_kinematics", forward_kinematics.validation_error()},
  });
  if (!part_error.empty()) return part_error;
  if (std::abs(observer.period - parameterization.period) > 1e-12 * parameterization.period) {
    return "observer.period must equal parameterization.period (the control period T_e)";
  }
  return {};
}

ParameterizedNmpcPd::ParameterizedNmpcPd(const Model& model, const ParameterizedNmpcPdSettings& settings,
                                         std::unique_ptr<BoxSolver> solver, std::string name)
    : ParameterizedNmpcPd(model, validated(settings), std::move(solver), std::move(name), Prevalidated{}) {}

ParameterizedNmpcPd::ParameterizedNmpcPd(const Model& model, const ParameterizedNmpcPdSettings& settings,
                                         std::unique_ptr<BoxSolver> solver, std::string name, Prevalidated)
    : settings_(settings),
      model_(model),
      parameterization_(settings_.parameterization, Prevalidated{}),
      problem_(model_, parameterization_, settings_.cost, settings_.pd, Prevalidated{}),
      solver_(std::move(solver)),
      estimator_(model_, settings_.forward_kinematics, settings_.observer, Prevalidated{}),
      name_(std::move(name)) {
  if (!solver_) throw InvalidArgument("solver: must not be null");
  reset();
}

void ParameterizedNmpcPd::reset() noexcept {
  nmpc_torque_.setZero();
  pd_torque_.setZero();
  p_ = DecisionVector::Zero(parameterization_.dimension());
  solve_last_.setZero();
  faulted_ = false;
  estimator_.reset();
}

StepInfo ParameterizedNmpcPd::step(const Measurement& measurement, const Reference& reference, double t,
                            Vec4& torque) noexcept {
  const double start = monotonic_us();
  StepInfo info;
  const PdSettings& pd = settings_.pd;
  bool fault = faulted_ || !std::isfinite(t) || !measurement_plausible(measurement, pd.max_joint_angle, pd.max_joint_velocity);

  // Measured pose and velocity by forward kinematics, fused by the observer.
  if (!fault) fault = !estimator_.update(measurement);
  if (!fault) {
    const StateObserver& observer = estimator_.observer();
    const PdVelocity pd_velocity = settings_.pd_uses_observer ? PdVelocity::kFromState : PdVelocity::kMeasured;
    fault = problem_.prepare(observer.pose(), observer.velocity(), measurement, reference, t, nmpc_torque_,
                             observer.disturbance(), pd_velocity) != ModelStatus::kOk;
  }
  if (fault) {
    // Safe torque off, latched until reset(): see docs/controllers.md.
    faulted_ = true;
    torque.setZero();
    info.status = ControllerStatus::kFault;
    info.compute_us = monotonic_us() - start;
    return info;
  }

  if (settings_.nmpc_enabled) {
    if (settings_.shift_warm_start) p_ = parameterization_.shifted(p_, solve_last_);
    solve_last_ = nmpc_torque_;
    const SolveInfo solution = solver_->solve(problem_, p_);
    info.status = controller_status(solution.status);
    info.iterations = solution.iterations;
    info.iteration_bound = solution.iteration_bound;
    info.cost = solution.cost;
    info.projected_gradient_norm = solution.projected_gradient_norm;
    if (solution.status == SolverStatus::kNotFinite || solution.status == SolverStatus::kFailure) {
      // The prediction left the model's domain: hold the NMPC torque, restart cold next time.
      p_.setZero();
    } else {
      nmpc_torque_ = problem_.first_torque(p_);
    }
  }
  const ReferenceSample& ref = problem_.reference_now();
  pd_torque_ = pd_law(pd, measurement.q, problem_.pd_velocity(), ref.q, ref.qd);
  // problem_.feedforward() is zero unless cost.reference_feedforward is on.
  torque = (nmpc_torque_ + pd_torque_ + problem_.feedforward()).cwiseMax(-pd.torque_limit).cwiseMin(pd.torque_limit);
  estimator_.predict(problem_.acceleration(torque));
  info.compute_us = monotonic_us() - start;
  return info;
}

}  // namespace veloce
