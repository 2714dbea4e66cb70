#include <veloce/parameterized_nmpc_pd.hpp>

#include <cmath>

#include <veloce/error.hpp>

namespace veloce {

std::string ParameterizedNmpcPdSettings::validation_error() const {
  const std::string part_error = law_part_error(
      *this, {{"parameterization", parameterization.validation_error()}, {"cost", cost.validation_error()}});
  if (!part_error.empty()) return part_error;
  if (std::string e = parameterization_period_error(parameterization, period); !e.empty()) return e;
  return observer_period_error(observer, period);
}

ParameterizedNmpcPd::ParameterizedNmpcPd(const Model& model, const ParameterizedNmpcPdSettings& settings,
                                         std::unique_ptr<BoxSolver> solver, std::string name)
    : ParameterizedNmpcPd(model, validated(settings, "nmpc settings"), std::move(solver), std::move(name), Prevalidated{}) {}

ParameterizedNmpcPd::ParameterizedNmpcPd(const Model& model, const ParameterizedNmpcPdSettings& settings,
                                         std::unique_ptr<BoxSolver> solver, std::string name, Prevalidated)
    : settings_(settings),
      model_(model),
      parameterization_(settings_.parameterization, settings_.period, Prevalidated{}),
      problem_(model_, parameterization_, settings_.cost, settings_.pd, Prevalidated{}),
      solver_(std::move(solver)),
      law_(model_, law_settings(settings_), Prevalidated{}),  // always with the PD term (eq. 13)
      name_(std::move(name)) {
  if (!solver_) throw InvalidArgument("solver: must not be null");
  reset();
}

void ParameterizedNmpcPd::reset() noexcept {
  p_ = DecisionVector::Zero(parameterization_.dimension());
  solve_last_.setZero();
  law_.reset();
}

StepInfo ParameterizedNmpcPd::step(const Measurement& measurement, const Reference& reference, double t,
                                   Vec4& torque) noexcept {
  return law_.step(problem_, measurement, reference, t, torque, [this](StepInfo& info, Vec4& nmpc_torque) {
    if (!settings_.nmpc_enabled) return;  // the ablation: Γ_NMPC stays 0
    if (settings_.shift_warm_start) p_ = parameterization_.shifted(p_, solve_last_);
    solve_last_ = nmpc_torque;
    const SolveInfo solution = solver_->solve(problem_, p_);
    info.status = controller_status(solution.status);
    info.iterations = solution.iterations;
    info.iteration_bound = solution.iteration_bound;
    info.cost = solution.cost;
    info.projected_gradient_norm = solution.projected_gradient_norm;
    if (solve_failed(solution.status)) {
      p_.setZero();  // hold Γ_NMPC; p = 0 is "hold" for the next warm start
    } else {
      nmpc_torque = problem_.first_torque(p_);
    }
  });
}

}  // namespace veloce
