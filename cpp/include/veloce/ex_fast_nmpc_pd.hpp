#pragma once
//! The Ex-Fast NMPC-PD of the seed (eq. 13): Γ = Sat(Γ_FastNMPC + Γ_PD), where Γ_FastNMPC is
//! the first move of the exponentially parameterized NMPC solved by the fast gradient solver.

#include <string>

#include <veloce/controller.hpp>
#include <veloce/fast_gradient_solver.hpp>
#include <veloce/model.hpp>
#include <veloce/nmpc_problem.hpp>
#include <veloce/parameterization.hpp>
#include <veloce/pd_controller.hpp>
#include <veloce/state_observer.hpp>

namespace veloce {

//! Every setting of the Ex-Fast NMPC-PD. Defaults: Table II and docs/controllers.md.
struct ExFastNmpcPdSettings {
  PdSettings pd;                              //!< the PD term (Kp 4000, Kd 110) and output limit
  ParameterizationSettings parameterization;  //!< λ 180, q 1, T_e 0.1 ms, δ_max, Γ ∈ [−8, 8]
  NmpcCostSettings cost;                      //!< N_p 1, t_r 0.054 s, weights
  FastGradientSettings solver;                //!< iteration cap, tolerance, momentum
  ForwardKinematicsSettings forward_kinematics{10, 1e-12};  //!< measured pose from q
  ObserverSettings observer;                  //!< model-based state estimate for the prediction
  bool pd_uses_observer = true;               //!< the PD term's q̇ from the observer, not the drive

  //! Empty when valid, otherwise a message naming the field.
  std::string validation_error() const;
};

//! The combined law. Model and settings are copied at construction (which validates and may
//! throw); step() is noexcept and allocation-free.
class ExFastNmpcPd final : public Controller {
 public:
  explicit ExFastNmpcPd(const Model& model = Model{}, const ExFastNmpcPdSettings& settings = {});

  StepInfo step(const Measurement& measurement, const Reference& reference, double t,
                Vec4& torque) noexcept override;
  void reset() noexcept override;
  const char* name() const noexcept override { return "exfast"; }
  bool faulted() const noexcept override { return faulted_; }

  const ExFastNmpcPdSettings& settings() const noexcept { return settings_; }

  //! Γ_FastNMPC applied at the last step (Γ(k−1) of the next one).
  const Vec4& nmpc_torque() const noexcept { return nmpc_torque_; }
  //! Γ_PD of the last step.
  const Vec4& pd_torque() const noexcept { return pd_torque_; }
  //! The measured pose from forward kinematics at the last step.
  const Vec4& measured_pose() const noexcept { return X_; }
  //! The state estimate the last prediction started from.
  const StateObserver& observer() const noexcept { return observer_; }
  //! The decision of the last step (the next warm start).
  const DecisionVector& decision() const noexcept { return p_; }
  //! The subproblem of the last step, prepared: for comparing solvers on the same problem.
  ParameterizedNmpcProblem& problem() noexcept { return problem_; }

 private:
  ExFastNmpcPdSettings settings_;
  Model model_;
  ExponentialParameterization parameterization_;
  ParameterizedNmpcProblem problem_;
  FastGradientSolver solver_;
  StateObserver observer_;
  Vec4 X_, Xd_;
  Vec4 nmpc_torque_ = Vec4::Zero(), pd_torque_ = Vec4::Zero();
  DecisionVector p_;
  bool pose_known_ = false;
  bool faulted_ = false;
};

}  // namespace veloce
