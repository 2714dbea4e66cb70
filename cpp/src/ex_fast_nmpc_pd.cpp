#include <veloce/ex_fast_nmpc_pd.hpp>

#include <memory>

#include <veloce/error.hpp>

namespace veloce {

namespace {

const ExFastNmpcPdSettings& validated(const ExFastNmpcPdSettings& s) {
  const std::string error = s.validation_error();
  if (!error.empty()) throw InvalidArgument("exfast settings: " + error);
  return s;
}

}  // namespace

std::string ExFastNmpcPdSettings::validation_error() const {
  const std::string base = ParameterizedNmpcPdSettings::validation_error();
  if (!base.empty()) return base;
  const std::string error = solver.validation_error();
  return error.empty() ? error : "solver." + error;
}

ExFastNmpcPd::ExFastNmpcPd(const Model& model, const ExFastNmpcPdSettings& settings)
    : ParameterizedNmpcPd(model, validated(settings), std::make_unique<FastGradientSolver>(settings.solver),
                          "exfast"),
      settings_(settings) {}

}  // namespace veloce
