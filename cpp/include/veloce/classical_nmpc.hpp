#pragma once
//! The classical NMPC (docs/controllers.md, docs/nlopt.md): at every step the whole torque sequence over
//! the horizon (4·N_p variables in units of Γ_max, box Γ ∈ [−8, 8] N m, optional rate bounds) is
//! optimized to convergence by NLopt, on the cost of eq. (4)–(5) with the same prediction model
//! as the parameterized NMPC (classical_nmpc_problem.hpp). The paper's reference point for "a
//! general NMPC is orders of magnitude too slow for 10 kHz".
//!
//! The step is the NMPC-PD law of nmpc_pd_law.hpp (the same as ParameterizedNmpcPd's, with the
//! PD term optional); its solve: the warm start (the last solution shifted by one interval, its
//! last entry repeated), NLopt, Γ_NMPC(k) = Γ_max u(0). When the solve fails (kFailure,
//! kNotFinite) the NMPC torque is held and the warm start restarts from "hold".

#include <string>

#include <veloce/classical_nmpc_problem.hpp>
#include <veloce/controller.hpp>
#include <veloce/model.hpp>
#include <veloce/nlopt_solver.hpp>
#include <veloce/nmpc_pd_law.hpp>
#include <veloce/nmpc_problem.hpp>
#include <veloce/pd_controller.hpp>
#include <veloce/state_observer.hpp>
#include <veloce/field_list.hpp>

namespace veloce {

//! Every setting of the classical NMPC. Defaults: those of the Ex-Fast NMPC-PD where shared.
struct ClassicalNmpcSettings {
  double period = kDefaultPeriod;  //!< T_e [s]: the one control period, of the sequence, the prediction and the observer
  PdSettings pd;                   //!< the PD term and the output limit of eq. (13)
  bool pd_term = true;             //!< add Γ_PD (eq. 13); false: Γ = Sat(Γ_NMPC) (then cost.pd_in_prediction must be off)
  NmpcCostSettings cost;           //!< N_p, t_r, weights: the cost of the parameterized NMPC
  TorqueSequenceSettings sequence; //!< Γ_max, rate limit, δ of the move suppression
  ForwardKinematicsSettings forward_kinematics{10, 1e-12};  //!< measured pose from q
  ObserverSettings observer;       //!< model-based state estimate for the prediction
  bool pd_uses_observer = true;    //!< the PD term's q̇ from the observer, not the drive
  double structural_mode_hz = 0.0;  //!< first structural mode [Hz]: deflection compensation; 0: rigid
  NloptSettings solver;            //!< algorithm and tolerances ("to convergence")

  //! Empty when valid, otherwise a message naming the field.
  std::string validation_error() const;
};

//! The field list of ClassicalNmpcSettings (field_list.hpp).
template <class S, class V, field_list_for<S, ClassicalNmpcSettings> = 0>
void visit_fields(S& s, V&& v) {
  v("period", s.period, field_doc("control period T_e [s]: of the torque sequence, the prediction and the observer"));
  v("pd", s.pd, field_doc("the PD term and the output limit"));
  v("pd_term", s.pd_term, field_doc("add the PD term (eq. 13); False needs pd_in_prediction=False"));
  v("cost", s.cost, field_doc("cost and prediction"));
  v("sequence", s.sequence, field_doc("the torque sequence: Γ_max, rate limit, move scale"));
  v("forward_kinematics", s.forward_kinematics, field_doc("measured pose from q"));
  v("observer", s.observer, field_doc("model-based state estimate for the prediction"));
  v("pd_uses_observer", s.pd_uses_observer,
    field_doc("the PD term's velocity from the observer (True) or the drive"));
  v("structural_mode_hz", s.structural_mode_hz,
    field_doc("the arm chains' first structural mode [Hz] (datasheet or tap test): the motors track the reference shifted by the deflection it needs; 0: rigid"));
  v("solver", s.solver, field_doc("the NLopt solve"));
}

//! The classical NMPC controller. step() is noexcept; NLopt allocates inside it.
class ClassicalNmpc final : public Controller {
 public:
  //! Throws InvalidArgument when the settings are invalid (an unknown algorithm lists the valid
  //! ones; a rate limit with N_p > 1 needs an algorithm with inequality constraints).
  explicit ClassicalNmpc(const Model& model = Model{}, const ClassicalNmpcSettings& settings = {});

  StepInfo step(const Measurement& measurement, const Reference& reference, double t,
                Vec4& torque) noexcept override;
  void reset() noexcept override;
  const char* name() const noexcept override { return name_.c_str(); }
  bool faulted() const noexcept override { return law_.faulted(); }
  PlausibilityLimits plausibility_limits() const noexcept override { return law_.plausibility_limits(); }
  double period() const noexcept override { return settings_.period; }

  const ClassicalNmpcSettings& settings() const noexcept { return settings_; }
  //! Γ_NMPC applied at the last step (Γ(k−1) of the next one) [N m].
  const Vec4& nmpc_torque() const noexcept { return law_.nmpc_torque(); }
  //! Γ_PD of the last step [N m].
  const Vec4& pd_torque() const noexcept { return law_.pd_torque(); }
  const StateObserver& observer() const noexcept { return law_.estimator().observer(); }
  //! The solution of the last step, u in units of Γ_max (the next warm start, before the shift).
  const SequenceVector& decision() const noexcept { return u_; }
  //! The subproblem of the last step, as prepared.
  ClassicalNmpcProblem& problem() noexcept { return problem_; }
  //! NLopt's result code of the last solve (diagnostics).
  int last_nlopt_code() const noexcept { return last_code_; }

 private:
  ClassicalNmpcSettings settings_;
  Model model_;
  ClassicalNmpcProblem problem_;
  NloptOptimizer optimizer_;
  NmpcPdLaw<ClassicalNmpcProblem> law_;
  std::string name_;
  SequenceVector u_, lower_, upper_;
  int last_code_ = 0;
};

}  // namespace veloce
