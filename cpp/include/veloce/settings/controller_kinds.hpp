#pragma once
//! The one registry of controller kinds: every kind's name, its aliases, what it is, the
//! controller class and settings struct it builds and the settings it fixes (pd_observer:
//! nmpc=false). The harness (--controller KIND) and Python (veloce_rt.config, through
//! _core.controller_kinds()) both read it. To add a kind: a row here (and its case in
//! settings_type_of, the harness's make_run_setup and the Python class it names).

#include <string>
#include <utility>
#include <vector>

#include <veloce/classical_nmpc.hpp>
#include <veloce/ex_fast_nmpc_pd.hpp>
#include <veloce/nlopt_parameterized_nmpc.hpp>
#include <veloce/pd_controller.hpp>
#include <veloce/pd_feedforward.hpp>

namespace veloce::settings {

//! The controller class a kind builds.
enum class ControllerKind {
  kNone,           //!< the harness's baseline: an empty controller and no plant, the OS floor of the loop
  kPd,             //!< the joint-space PD (pd_controller.hpp)
  kExFast,         //!< the Ex-Fast NMPC-PD with the paper's Table II settings
  kNlopt,          //!< the same parameterized NMPC-PD solved by NLopt (default LD_SLSQP)
  kClassical,      //!< the classical NMPC over the torque sequence, N_p = 1, solved by NLopt
  kPdFeedforward,  //!< the PD plus inverse-dynamics feedforward (pd_feedforward.hpp), Table II gains
};

//! One kind.
struct ControllerKindInfo {
  const char* name;            //!< canonical: "exfast", "pd_observer", ...
  ControllerKind kind;         //!< the class it builds
  const char* fixed_settings;  //!< spec assignments "name=value,..." applied before the user's
  const char* description;     //!< for the harness's --help
  const char* label;           //!< for tables and legends ("Ex-Fast NMPC-PD")
  const char* class_name;      //!< the Python class (veloce_rt.ExFastNmpcPd); "" for none
  const char* settings_class;  //!< its settings class (veloce_rt.ExFastSettings); "" for none
};

//! Every kind, "none" first.
const std::vector<ControllerKindInfo>& controller_kinds();
//! The other spellings of the kinds: (alias, canonical name).
const std::vector<std::pair<const char*, const char*>>& controller_kind_aliases();
//! The kind of a name or alias (stripped, case-insensitive); nullptr when unknown.
const ControllerKindInfo* find_controller_kind(const std::string& name);
//! "none, pd, pd_ff, exfast, ...": the canonical names, for messages; without none when
//! with_none is false (Python builds no baseline).
std::string controller_kind_list(bool with_none = true);

//! Calls f(Settings{}) with the default settings struct of a kind (the class's settings), and
//! returns its result; none has no settings: f is not called, fallback is returned.
template <class F, class R>
R with_settings_of(ControllerKind kind, F&& f, R fallback) {
  switch (kind) {
    case ControllerKind::kNone:
      return fallback;
    case ControllerKind::kPd:
      return f(PdSettings{});
    case ControllerKind::kPdFeedforward:
      return f(PdFeedforwardSettings{});
    case ControllerKind::kExFast:
      return f(ExFastNmpcPdSettings{});
    case ControllerKind::kNlopt:
      return f(NloptParameterizedNmpcSettings{});
    case ControllerKind::kClassical:
      return f(ClassicalNmpcSettings{});
  }
  return fallback;
}

}  // namespace veloce::settings
