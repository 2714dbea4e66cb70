#include <veloce/ex_fast_nmpc_pd.hpp>

#include <memory>

#include <veloce/error.hpp>

namespace veloce {

namespace {

// The settings validated (once, for the whole controller), then the solver built from them:
// one argument, so that nothing is built from settings not yet checked.
std::unique_ptr<BoxSolver> validated_solver(const ExFastNmpcPdSettings& s) {
  require_valid(s.validation_error(), "exfast settings");
  return std::make_unique<FastGradientSolver>(s.solver, Prevalidated{});
}

}  // namespace

std::string ExFastNmpcPdSettings::validation_error() const {
  const std::string base = ParameterizedNmpcPdSettings::validation_error();
  if (!base.empty()) return base;
  const std::string error = solver.validation_error();
  return error.empty() ? error : "solver." + error;
}

ExFastNmpcPd::ExFastNmpcPd(const Model& model, const ExFastNmpcPdSettings& settings)
    : ParameterizedNmpcPd(model, settings, validated_solver(settings), "exfast", Prevalidated{}),
      settings_(settings) {}

}  // namespace veloce
