#pragma once
//! The NMPC-PD law (nmpc_pd_law.hpp) on the parameterized problem of seed eq. (6)–(9), with its
//! solver left open: the fast gradient solver makes it the Ex-Fast NMPC-PD (ex_fast_nmpc_pd.hpp);
//! NLopt makes it the paper's slower alternative (nlopt_parameterized_nmpc.hpp).
//!
//! The solve of one step: the decision warm-started from the last plan shifted by one period,
//! the solver on the prepared problem, Γ_NMPC(k) = Sat(Γ(k−1) + p δ_max) (eq. 7, 9). The rest of
//! the step (measurement, observer, PD term, Sat, prediction) is the law's.

#include <memory>
#include <string>
#include <utility>

#include <veloce/box_solver.hpp>
#include <veloce/controller.hpp>
#include <veloce/error.hpp>
#include <veloce/model.hpp>
#include <veloce/nmpc_pd_law.hpp>
#include <veloce/nmpc_problem.hpp>
#include <veloce/parameterization.hpp>
#include <veloce/pd_controller.hpp>
#include <veloce/state_observer.hpp>
#include <veloce/field_list.hpp>

namespace veloce {

//! Settings shared by every parameterized NMPC-PD. Defaults: Table II and docs/controllers.md.
struct ParameterizedNmpcPdSettings {
  //! T_e [s]: the one control period, of the parameterization, the prediction grid
  //! (h = cost.prediction_step_periods T_e) and the observer alike.
  double period = kDefaultPeriod;
  PdSettings pd;                              //!< the PD term (Kp 4000, Kd 110) and output limit
  ParameterizationSettings parameterization;  //!< λ 180, q 1, δ_max, Γ ∈ [−8, 8]
  NmpcCostSettings cost;                      //!< N_p 1, t_r 0.054 s, weights
  //! Measured pose from q; 1e-9 rad is 5 orders below one encoder count (3.1e-4 rad).
  ForwardKinematicsSettings forward_kinematics{10, 1e-9};
  ObserverSettings observer;                  //!< model-based state estimate for the prediction
  bool pd_uses_observer = true;               //!< the PD term's q̇ from the observer, not the drive
  //! The arm chains' first structural mode [Hz] (structural_compliance.hpp): the NMPC and the PD
  //! term track the reference shifted by the deflection it needs; 0: a rigid robot (Table II).
  double structural_mode_hz = 0.0;
  bool nmpc_enabled = true;                   //!< false: Γ_NMPC = 0, the ablation "PD on the observer"
  //! Warm start from the last plan shifted by one period (ExponentialParameterization::shifted),
  //! not the last decision itself.
  bool shift_warm_start = true;

  //! Empty when valid, otherwise a message naming the field.
  std::string validation_error() const;
};

//! validation_error() of settings that add a `solver` to ParameterizedNmpcPdSettings
//! (ExFastNmpcPdSettings, NloptParameterizedNmpcSettings): the base's first error, else the
//! solver's as "solver.<error>".
template <class Settings>
std::string validation_error_with_solver(const Settings& s) {
  const std::string base = s.ParameterizedNmpcPdSettings::validation_error();
  if (!base.empty()) return base;
  return first_part_error({{"solver", s.solver.validation_error()}});
}

//! The field list of ParameterizedNmpcPdSettings (field_list.hpp).
template <class S, class V, field_list_for<S, ParameterizedNmpcPdSettings> = 0>
void visit_fields(S& s, V&& v) {
  v("period", s.period, field_doc("control period T_e [s]: of the parameterization, the prediction and the observer"));
  v("pd", s.pd, field_doc("the PD term and the output limit"));
  v("parameterization", s.parameterization, field_doc("exponential parameterization of the NMPC torque"));
  v("cost", s.cost, field_doc("cost and prediction"));
  v("forward_kinematics", s.forward_kinematics, field_doc("measured pose from q"));
  v("observer", s.observer, field_doc("model-based state estimate for the prediction"));
  v("pd_uses_observer", s.pd_uses_observer,
    field_doc("the PD term's velocity from the observer (True) or the drive"));
  v("structural_mode_hz", s.structural_mode_hz,
    field_doc("the arm chains' first structural mode [Hz] (datasheet or tap test): the motors track the reference shifted by the deflection it needs; 0: rigid"));
  v("nmpc_enabled", s.nmpc_enabled,
    field_doc("False: no NMPC term (the ablation 'PD on the observer's velocity')").flat_name("nmpc"));
  v("shift_warm_start", s.shift_warm_start,
    field_doc("warm start from the last plan shifted by one period (True) or the last decision"));
}

//! The combined law with a pluggable solver. Model and settings are copied at construction
//! (which validates and may throw); step() is noexcept, and allocation-free when the solver is.
class ParameterizedNmpcPd : public Controller {
 public:
  ParameterizedNmpcPd(const Model& model, const ParameterizedNmpcPdSettings& settings,
                      std::unique_ptr<BoxSolver> solver, std::string name);
  //! Settings validated by the owner (a derived controller whose settings contain these).
  ParameterizedNmpcPd(const Model& model, const ParameterizedNmpcPdSettings& settings,
                      std::unique_ptr<BoxSolver> solver, std::string name, Prevalidated);

  StepInfo step(const Measurement& measurement, const Reference& reference, double t,
                Vec4& torque) noexcept override;
  void reset() noexcept override;
  const char* name() const noexcept override { return name_.c_str(); }
  bool faulted() const noexcept override { return law_.faulted(); }
  PlausibilityLimits plausibility_limits() const noexcept override { return law_.plausibility_limits(); }
  double period() const noexcept override { return settings_.period; }

  const ParameterizedNmpcPdSettings& nmpc_settings() const noexcept { return settings_; }
  const Model& model() const noexcept { return model_; }
  BoxSolver& solver() noexcept { return *solver_; }
  const BoxSolver& solver() const noexcept { return *solver_; }

  //! Γ_NMPC applied at the last step (Γ(k−1) of the next one).
  const Vec4& nmpc_torque() const noexcept { return law_.nmpc_torque(); }
  //! Γ_PD of the last step.
  const Vec4& pd_torque() const noexcept { return law_.pd_torque(); }
  //! The measured pose from forward kinematics at the last step.
  const Vec4& measured_pose() const noexcept { return law_.estimator().measured_pose(); }
  //! The state estimate of the last step.
  const StateObserver& observer() const noexcept { return law_.estimator().observer(); }
  //! The rotor-inertia estimate (rotor_inertia_estimate.hpp; disabled unless observer.inertia_adaptation_hz > 0).
  const RotorInertiaEstimate& inertia_estimate() const noexcept { return law_.inertia_estimate(); }
  //! The decision of the last step (the next warm start).
  const DecisionVector& decision() const noexcept { return p_; }
  //! The subproblem of the last step, as prepared: to compare solvers on the same problem.
  ParameterizedNmpcProblem& problem() noexcept { return problem_; }

 private:
  ParameterizedNmpcPdSettings settings_;
  Model model_;
  ExponentialParameterization parameterization_;
  ParameterizedNmpcProblem problem_;
  std::unique_ptr<BoxSolver> solver_;
  NmpcPdLaw<ParameterizedNmpcProblem> law_;
  std::string name_;
  DecisionVector p_;
  Vec4 solve_last_ = Vec4::Zero();  // Γ(k−1) of the last solve: the plan p_ starts from it
};

//! How ParameterizedNmpcWith<Solver, ...> builds its solver and names itself: specialized
//! beside each solver's controller (ex_fast_nmpc_pd.hpp, nlopt_parameterized_nmpc.hpp) with
//!   static constexpr const char* kWhat;                 // the settings' name in messages
//!   static std::string name(const Settings&);           // Controller::name()
//!   static std::unique_ptr<BoxSolver> make(const Settings&);  // from validated settings
template <class Solver>
struct ParameterizedSolverTraits;

//! ParameterizedNmpcPd with its solver's type fixed: Settings add a `solver` (the Solver's
//! settings) to ParameterizedNmpcPdSettings; they are validated once, for the whole controller,
//! before the solver is built from them. ExFastNmpcPd and NloptParameterizedNmpc are this
//! template over their solvers.
template <class Solver, class Settings>
class ParameterizedNmpcWith : public ParameterizedNmpcPd {
 public:
  using Traits = ParameterizedSolverTraits<Solver>;

  //! Throws InvalidArgument when the settings are invalid.
  explicit ParameterizedNmpcWith(const Model& model = Model{}, const Settings& settings = {})
      : ParameterizedNmpcPd(model, settings, validated_solver(settings), Traits::name(settings), Prevalidated{}),
        settings_(settings) {}

  const Settings& settings() const noexcept { return settings_; }
  //! The solver as its own type (its diagnostics).
  const Solver& typed_solver() const noexcept { return static_cast<const Solver&>(solver()); }

 private:
  // One argument of the Prevalidated constructor, so that nothing is built from settings not
  // yet checked.
  static std::unique_ptr<BoxSolver> validated_solver(const Settings& settings) {
    require_valid(settings.validation_error(), Traits::kWhat);
    return Traits::make(settings);
  }

  Settings settings_;
};

}  // namespace veloce
