#include <veloce/nlopt_parameterized_nmpc.hpp>

namespace veloce {

std::string NloptParameterizedNmpcSettings::validation_error() const { return validation_error_with_solver(*this); }

}  // namespace veloce
