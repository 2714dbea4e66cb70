#pragma once
//! The Ex-Fast NMPC-PD of the seed (eq. 13): Γ = Sat(Γ_FastNMPC + Γ_PD), where Γ_FastNMPC is
//! the first move of the exponentially parameterized NMPC solved by the fast gradient solver
//! (Algorithm 1). Everything but the solver lives in parameterized_nmpc_pd.hpp.

#include <memory>
#include <string>

#include <veloce/fast_gradient_solver.hpp>
#include <veloce/parameterized_nmpc_pd.hpp>
#include <veloce/field_list.hpp>

namespace veloce {

//! Every setting of the Ex-Fast NMPC-PD. Defaults: Table II and docs/controllers.md.
struct ExFastNmpcPdSettings : ParameterizedNmpcPdSettings {
  FastGradientSettings solver;  //!< iteration cap, tolerance, momentum

  //! Empty when valid, otherwise a message naming the field.
  std::string validation_error() const;
};

//! The field list of ExFastNmpcPdSettings: the base's, then the solver (field_list.hpp).
template <class S, class V, field_list_for<S, ExFastNmpcPdSettings> = 0>
void visit_fields(S& s, V&& v) {
  visit_fields(static_cast<like_t<S, ParameterizedNmpcPdSettings>&>(s), v);
  v("solver", s.solver, field_doc("the fast gradient solver"));
}

template <>
struct ParameterizedSolverTraits<FastGradientSolver> {
  static constexpr const char* kWhat = "exfast settings";
  static std::string name(const ExFastNmpcPdSettings&) { return "exfast"; }
  static std::unique_ptr<BoxSolver> make(const ExFastNmpcPdSettings& s) {
    return std::make_unique<FastGradientSolver>(s.solver, Prevalidated{});
  }
};

//! The paper's controller. step() is noexcept and allocation-free (a test proves it).
class ExFastNmpcPd final : public ParameterizedNmpcWith<FastGradientSolver, ExFastNmpcPdSettings> {
 public:
  using ParameterizedNmpcWith::ParameterizedNmpcWith;
};

}  // namespace veloce
