#include <veloce/classical_nmpc.hpp>

#include <cmath>

#include <veloce/error.hpp>

namespace veloce {

std::string ClassicalNmpcSettings::validation_error() const {
  const std::string part_error = law_part_error(*this, {{"cost", cost.validation_error()},
                                                         {"sequence", sequence.validation_error()},
                                                         {"solver", solver.validation_error()}});
  if (!part_error.empty()) return part_error;
  if (std::string e = observer_period_error(observer, period); !e.empty()) return e;
  if (cost.reference_feedforward) {
    return "cost.reference_feedforward is a setting of the parameterized NMPC-PD only; the classical NMPC "
           "optimizes the whole torque sequence, the feedforward included";
  }
  if (!pd_term && cost.pd_in_prediction) {
    return "cost.pd_in_prediction must be off without the PD term (pd_term = false): the prediction "
           "would assume a PD torque that is never applied";
  }
  if (std::isfinite(sequence.rate_limit) && cost.horizon > 1 && !nlopt_algorithm_supports_constraints(solver.algorithm)) {
    return "sequence.rate_limit with horizon > 1 needs inequality constraints, which " + solver.algorithm +
           " does not support; use LD_SLSQP, LD_MMA, LD_CCSAQ or LN_COBYLA, or rate_limit = inf";
  }
  return {};
}

ClassicalNmpc::ClassicalNmpc(const Model& model, const ClassicalNmpcSettings& settings)
    : settings_(validated(settings, "classical nmpc settings")),
      model_(model),
      problem_(model_, settings_.cost, settings_.sequence, settings_.pd, settings_.period, Prevalidated{}),
      optimizer_(settings_.solver, problem_.dimension(), problem_.constraint_count(), Prevalidated{}),
      law_(model_, law_settings(settings_, settings_.pd_term), Prevalidated{}),
      name_("classical_" + settings_.solver.algorithm) {
  u_ = SequenceVector::Zero(problem_.dimension());
  lower_ = SequenceVector::Constant(problem_.dimension(), -1.0);
  upper_ = SequenceVector::Constant(problem_.dimension(), 1.0);
  reset();
}

void ClassicalNmpc::reset() noexcept {
  u_.setZero();
  last_code_ = 0;
  law_.reset();
}

StepInfo ClassicalNmpc::step(const Measurement& measurement, const Reference& reference, double t,
                             Vec4& torque) noexcept {
  return law_.step(problem_, measurement, reference, t, torque, [this](StepInfo& info, Vec4& nmpc_torque) {
    // Warm start: the last solution shifted by one interval, its last torque repeated.
    const int n = problem_.horizon();
    for (int i = 0; i + 1 < n; ++i) u_.segment<4>(4 * i) = u_.segment<4>(4 * (i + 1));
    problem_.bounds(lower_, upper_);
    const NloptResult r = optimizer_.minimize(problem_, u_.data(), lower_.data(), upper_.data(),
                                              settings_.solver.scale_cost ? problem_.cost_scale() : 1.0);
    last_code_ = r.nlopt_code;
    info.status = controller_status(r.status);
    info.iterations = r.evaluations;
    info.cost = r.cost;
    info.projected_gradient_norm = r.projected_gradient_norm;
    if (solve_failed(r.status)) {
      // Hold Γ_NMPC; restart the warm start from "hold".
      for (int i = 0; i < n; ++i) u_.segment<4>(4 * i) = nmpc_torque / settings_.sequence.torque_limit;
    } else {
      nmpc_torque = problem_.first_torque(u_);
    }
  });
}

}  // namespace veloce
