#include <veloce/nlopt_parameterized_nmpc.hpp>

#include <memory>

#include <veloce/error.hpp>

namespace veloce {

namespace {

const NloptParameterizedNmpcSettings& validated(const NloptParameterizedNmpcSettings& s) {
  const std::string error = s.validation_error();
  if (!error.empty()) throw InvalidArgument("nlopt nmpc settings: " + error);
  return s;
}

}  // namespace

std::string NloptParameterizedNmpcSettings::validation_error() const {
  const std::string base = ParameterizedNmpcPdSettings::validation_error();
  if (!base.empty()) return base;
  const std::string error = solver.validation_error();
  return error.empty() ? error : "solver." + error;
}

NloptParameterizedNmpc::NloptParameterizedNmpc(const Model& model, const NloptParameterizedNmpcSettings& settings)
    : ParameterizedNmpcPd(model, validated(settings),
                          std::make_unique<NloptBoxSolver>(settings.solver, settings.parameterization.dimension()),
                          "nlopt_" + settings.solver.algorithm),
      settings_(settings),
      nlopt_solver_(static_cast<const NloptBoxSolver*>(&solver())) {}

}  // namespace veloce
