#include <veloce/nlopt_parameterized_nmpc.hpp>

#include <memory>

#include <veloce/error.hpp>

namespace veloce {

namespace {

// The settings validated (once, for the whole controller), then the solver built from them:
// one argument, so that nothing is built from settings not yet checked.
std::unique_ptr<BoxSolver> validated_solver(const NloptParameterizedNmpcSettings& s) {
  require_valid(s.validation_error(), "nlopt nmpc settings");
  return std::make_unique<NloptBoxSolver>(s.solver, s.parameterization.dimension(), Prevalidated{});
}

}  // namespace

std::string NloptParameterizedNmpcSettings::validation_error() const {
  const std::string base = ParameterizedNmpcPdSettings::validation_error();
  if (!base.empty()) return base;
  const std::string error = solver.validation_error();
  return error.empty() ? error : "solver." + error;
}

NloptParameterizedNmpc::NloptParameterizedNmpc(const Model& model, const NloptParameterizedNmpcSettings& settings)
    : ParameterizedNmpcPd(model, settings, validated_solver(settings), "nlopt_" + settings.solver.algorithm,
                          Prevalidated{}),
      settings_(settings),
      nlopt_solver_(static_cast<const NloptBoxSolver*>(&solver())) {}

}  // namespace veloce
