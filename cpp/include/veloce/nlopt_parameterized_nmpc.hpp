#pragma once
//! The parameterized NMPC-PD of eq. (13) with NLopt as its solver: the same problem, cost and
//! exact gradients as the Ex-Fast NMPC-PD (nmpc_problem.hpp), the same warm start (the last plan
//! shifted by one period, or the last decision with shift_warm_start off), solved by a
//! general-purpose algorithm chosen by name (nlopt_solver.hpp). The paper's slower alternative;
//! docs/nlopt.md has the measured comparison.

#include <memory>
#include <string>

#include <veloce/nlopt_solver.hpp>
#include <veloce/parameterized_nmpc_pd.hpp>
#include <veloce/field_list.hpp>

namespace veloce {

//! Every setting of the NLopt-solved parameterized NMPC-PD.
struct NloptParameterizedNmpcSettings : ParameterizedNmpcPdSettings {
  NloptSettings solver;  //!< algorithm, tolerances, maxeval, maxtime

  //! Empty when valid, otherwise a message naming the field.
  std::string validation_error() const;
};

//! The field list of NloptParameterizedNmpcSettings: the base's, then the solver (field_list.hpp).
template <class S, class V, field_list_for<S, NloptParameterizedNmpcSettings> = 0>
void visit_fields(S& s, V&& v) {
  visit_fields(static_cast<like_t<S, ParameterizedNmpcPdSettings>&>(s), v);
  v("solver", s.solver, field_doc("the NLopt solve"));
}

template <>
struct ParameterizedSolverTraits<NloptBoxSolver> {
  static constexpr const char* kWhat = "nlopt nmpc settings";
  static std::string name(const NloptParameterizedNmpcSettings& s) { return "nlopt_" + s.solver.algorithm; }
  static std::unique_ptr<BoxSolver> make(const NloptParameterizedNmpcSettings& s) {
    return std::make_unique<NloptBoxSolver>(s.solver, s.parameterization.dimension(), Prevalidated{});
  }
};

//! ParameterizedNmpcPd with an NloptBoxSolver. step() is noexcept; it allocates inside NLopt.
//! Construction throws InvalidArgument when the settings are invalid (an unknown algorithm
//! lists the valid ones).
class NloptParameterizedNmpc final : public ParameterizedNmpcWith<NloptBoxSolver, NloptParameterizedNmpcSettings> {
 public:
  using ParameterizedNmpcWith::ParameterizedNmpcWith;

  //! NLopt's result code of the last step's solve (diagnostics).
  int last_nlopt_code() const noexcept { return typed_solver().last_nlopt_code(); }
};

}  // namespace veloce
