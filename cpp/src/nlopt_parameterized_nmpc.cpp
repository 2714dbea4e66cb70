#include <veloce/nlopt_parameterized_nmpc.hpp>

namespace veloce {

std::string NloptParameterizedNmpcSettings::validation_error() const { return validation_error_with_solver(*this); }

NloptParameterizedNmpc::NloptParameterizedNmpc(const Model& model, const NloptParameterizedNmpcSettings& settings)
    : ParameterizedNmpcPd(model, settings,
                          validated_solver<NloptBoxSolver>(settings, "nlopt nmpc settings",
                                                           settings.parameterization.dimension()),
                          "nlopt_" + settings.solver.algorithm, Prevalidated{}),
      settings_(settings),
      nlopt_solver_(static_cast<const NloptBoxSolver*>(&solver())) {}

}  // namespace veloce
