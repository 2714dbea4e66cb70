#include <veloce/ex_fast_nmpc_pd.hpp>

namespace veloce {

std::string ExFastNmpcPdSettings::validation_error() const { return validation_error_with_solver(*this); }

}  // namespace veloce
