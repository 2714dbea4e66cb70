#include <veloce/ex_fast_nmpc_pd.hpp>

namespace veloce {

std::string ExFastNmpcPdSettings::validation_error() const { return validation_error_with_solver(*this); }

ExFastNmpcPd::ExFastNmpcPd(const Model& model, const ExFastNmpcPdSettings& settings)
    : ParameterizedNmpcPd(model, settings, validated_solver<FastGradientSolver>(settings, "exfast settings"), "exfast",
                          Prevalidated{}),
      settings_(settings) {}

}  // namespace veloce
